"""The Nao H25 V4 upper body with the CTU/iCub artificial skin: every robot-specific figure.

Sources: the Nao H25 V4 kinematics (Aldebaran documentation, naoV40 model), the original Gazebo
simulator of Gama et al. (2020) and the CAD of the real CTU skin covers. Units: m, rad, kg. Frames: x
forward, y left, z up; all joint frames aligned at q = 0 (both arms then point straight forward).
"""

from __future__ import annotations

import math
from typing import Any

from selftouch.robot.description import (
    Geom,
    Joint,
    Link,
    RobotDescription,
    SkinPartSpec,
)
from selftouch.robot.nao_skin import skin_modules

__all__ = [
    "NAO",
    "build_nao",
    "HOME_POSTURES",
    "ARM_JOINTS",
    "HEAD_JOINTS",
    "SCRIPT_JOINT_ORDER",
    "TORSO_TEST_GRID",
    "PROJECTIONS",
    "PART_HAND",
    "DEFAULT_PROJECTION",
    "DEFAULT_MOTOR_NOISE",
    "CAMERA_VIEWS",
    "camera_view",
    "mirror_part",
    "home_angles",
]

_LIMIT = 2.08567
# (name, parent, child, origin, axis, low, high, kp, kv): position-servo gains follow the original PID
# proportional and derivative gains (head p1000 d1; ShoulderPitch p80 d2; ShoulderRoll p50 d0.7;
# ElbowYaw p110; ElbowRoll p30 d0.3; WristYaw p1 d0.01); integral terms are not modelled.
_JOINTS: tuple[tuple, ...] = (
    ("HeadYaw", "torso", "Neck", (0.0, 0.0, 0.1265), (0, 0, 1), -_LIMIT, _LIMIT, 1000.0, 1.0),
    ("HeadPitch", "Neck", "Head", (0.0, 0.0, 0.0), (0, 1, 0), -0.671952, 0.514872, 1000.0, 1.0),
    (
        "RShoulderPitch",
        "torso",
        "RShoulder",
        (0.0, -0.098, 0.100),
        (0, 1, 0),
        -_LIMIT,
        _LIMIT,
        80.0,
        2.0,
    ),
    (
        "RShoulderRoll",
        "RShoulder",
        "RBicep",
        (0.0, 0.0, 0.0),
        (0, 0, 1),
        -1.32645,
        0.314159,
        50.0,
        0.7,
    ),
    ("RElbowYaw", "RBicep", "RElbow", (0.105, -0.015, 0.0), (1, 0, 0), -_LIMIT, _LIMIT, 110.0, 0.5),
    ("RElbowRoll", "RElbow", "RForeArm", (0.0, 0.0, 0.0), (0, 0, 1), 0.0349066, 1.54462, 30.0, 0.3),
    (
        "RWristYaw",
        "RForeArm",
        "r_wrist",
        (0.05595, 0.0, 0.0),
        (1, 0, 0),
        -1.82387,
        1.82387,
        1.0,
        0.01,
    ),
    (
        "LShoulderPitch",
        "torso",
        "LShoulder",
        (0.0, 0.098, 0.100),
        (0, 1, 0),
        -_LIMIT,
        _LIMIT,
        80.0,
        2.0,
    ),
    (
        "LShoulderRoll",
        "LShoulder",
        "LBicep",
        (0.0, 0.0, 0.0),
        (0, 0, 1),
        -0.314159,
        1.32645,
        50.0,
        0.7,
    ),
    ("LElbowYaw", "LBicep", "LElbow", (0.105, 0.015, 0.0), (1, 0, 0), -_LIMIT, _LIMIT, 110.0, 0.5),
    (
        "LElbowRoll",
        "LElbow",
        "LForeArm",
        (0.0, 0.0, 0.0),
        (0, 0, 1),
        -1.54462,
        -0.0349066,
        30.0,
        0.3,
    ),
    (
        "LWristYaw",
        "LForeArm",
        "l_wrist",
        (0.05595, 0.0, 0.0),
        (1, 0, 0),
        -1.82387,
        1.82387,
        1.0,
        0.01,
    ),
)

#: Default execution noise of a joint (rad): the standard deviation of the Gaussian error between
#: the commanded and the executed joint target, drawn per joint and per movement.
#:
#: Justification, from the real Nao's joints: each joint angle is read by a 12-bit magnetic rotary
#: encoder (4096 steps per turn: 0.088 deg = 1.5 mrad resolution, a quantisation error of std
#: 1.5 / sqrt(12) = 0.44 mrad), but where the joint ends up is set by the gear train: a backlash of
#: about 1 deg leaves the output anywhere within +-0.5 deg of the motor's position (std
#: 1 deg / sqrt(12) = 0.29 deg = 5 mrad), plus the position servo's steady-state error under load
#: (the original's controllers had integral terms, this simulation has none). 0.01 rad (0.57 deg)
#: is twice the backlash std: about one degree of spread between repeated movements, an
#: order-of-magnitude figure, not a measurement. At the pen tip (0.2-0.3 m from the shoulder) it
#: is a 2-3 mm error per joint, below the taxel spacing of the high-res skin (6.5 mm).
DEFAULT_MOTOR_NOISE: float = 0.01

ARM_JOINTS: dict[str, tuple[str, ...]] = {
    "right": ("RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw"),
    "left": ("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"),
}
HEAD_JOINTS: tuple[str, ...] = ("HeadYaw", "HeadPitch")


def _arm_links(side: str) -> tuple[Link, ...]:
    """The links of one arm, ``side`` = ``"R"`` or ``"L"``."""
    low = side.lower()
    hand = f"{low}_wrist"
    group = f"{low}_arm"
    return (
        Link(f"{side}Shoulder", 0.07504, (), group),
        Link(
            f"{side}Bicep",
            0.15777,
            (
                Geom(
                    f"{side}_upper_arm",
                    "capsule",
                    (0.03,),
                    fromto=(0, 0, 0, 0.105, 0, 0),
                    role="upper_arm",
                ),
            ),
            group,
        ),
        Link(f"{side}Elbow", 0.06483, (), group),
        Link(
            f"{side}ForeArm",
            0.07761,
            (
                Geom(
                    f"{side}_forearm",
                    "capsule",
                    (0.022,),
                    fromto=(0, 0, 0, 0.056, 0, 0),
                    role="forearm",
                ),
            ),
            group,
        ),
        Link(
            hand,
            0.18533,
            (
                Geom(
                    f"{side}_hand", "capsule", (0.027,), fromto=(0, 0, 0, 0.07, 0, 0), role="hand"
                ),
                Geom(
                    f"{side}_pen",
                    "cylinder",
                    (0.010, 0.035),
                    pos=(0.055, 0, -0.020),
                    zaxis=(0, 0, 1),
                    role="pen",
                ),
                Geom(f"{side}_pen_tip", "sphere", (0.010,), pos=(0.055, 0, -0.055), role="tip"),
            ),
            group,
        ),
    )


def build_nao() -> RobotDescription:
    """The Nao H25 V4 upper body: torso fixed to the world, head, two 5-joint arms, skin and pens."""
    joints = tuple(
        Joint(n, p, c, origin, axis, lo, hi, kp, kv)
        for (n, p, c, origin, axis, lo, hi, kp, kv) in _JOINTS
    )
    torso = Link(
        "torso",
        1.04956,
        (
            # Kept BEHIND the skin (a full bounding box would hide the side taxels).
            Geom(
                "torso_body", "cylinder", (0.085, 0.0425), pos=(-0.028, 0, 0.0425), zaxis=(0, 0, 1)
            ),
            Geom("torso_shoulders", "box", (0.045, 0.075, 0.02), pos=(-0.005, 0, 0.10)),
            Geom("torso_hips", "box", (0.04, 0.045, 0.035), pos=(0, 0, -0.04)),
        ),
    )
    head = Link(
        "Head", 0.60533, (Geom("head_body", "sphere", (0.058,), pos=(0, 0, 0.057)),), "head"
    )
    links = (torso, Link("Neck", 0.06442, (), "head"), head, *_arm_links("R"), *_arm_links("L"))
    wrist_backing = {
        side: (
            Geom(
                f"{side}_wrist_casing",
                "cylinder",
                (0.033, 0.04),
                pos=(0.035, 0, 0),
                zaxis=(1, 0, 0),
                role="casing",
            ),
        )
        for side in ("r", "l")
    }
    skin = (
        SkinPartSpec("torso", "torso", (0.0, 0.0, 0.010), skin_modules("torso")),
        SkinPartSpec("head", "Head", (0.0, 0.0, 0.010), skin_modules("head"), group="head"),
        SkinPartSpec(
            "r_wrist",
            "r_wrist",
            (-0.025, 0.0, 0.0),
            skin_modules("r_wrist"),
            wrist_backing["r"],
            "r_arm",
        ),
        SkinPartSpec(
            "l_wrist",
            "l_wrist",
            (-0.025, 0.0, 0.0),
            skin_modules("r_wrist", mirror=True),
            wrist_backing["l"],
            "l_arm",
        ),
    )
    return RobotDescription(
        name="nao_h25_v4",
        root="torso",
        links=links,
        joints=joints,
        skin=skin,
        arm_groups={"r_arm": "r_wrist", "l_arm": "l_wrist"},
        limbs={"right": ARM_JOINTS["right"], "left": ARM_JOINTS["left"], "head": HEAD_JOINTS},
        # The upper arm's root always lies inside the shoulder: it collides with the torso skin,
        # never with the torso's own primitives.
        contact_excludes=(("torso", "RBicep"), ("torso", "LBicep")),
    )


NAO: RobotDescription = build_nao()

# The original scripts' order of the right-arm command vector.
SCRIPT_JOINT_ORDER: tuple[str, ...] = (
    "RElbowRoll",
    "RElbowYaw",
    "RShoulderPitch",
    "RShoulderRoll",
    "RWristYaw",
)

# Home postures at which the right pen tip rests on the target skin (script order, then head).
# Postures for the left hand are these mirrored (:func:`home_angles`).
HOME_POSTURES: dict[str, dict[str, float]] = {
    "torso": dict(zip(SCRIPT_JOINT_ORDER, (1.48, -0.45, 0.0, -0.1, math.pi / 2), strict=True)),
    "head": {
        **dict(zip(SCRIPT_JOINT_ORDER, (1.117, 0.083, -0.87, -0.02, 1.638), strict=True)),
        "HeadYaw": -0.21,
        "HeadPitch": -0.12,
    },
    # Beyond the paper: the right hand touching the left wrist. The left arm is held still with the
    # forearm across the front (the L* values); the R* values were found by inverse kinematics of the
    # pen tip onto the sleeve (about 8 % of babbling moves of +-0.5 rad around it touch the sleeve).
    "l_wrist": {
        "RShoulderPitch": 0.308,
        "RShoulderRoll": 0.276,
        "RElbowYaw": 0.442,
        "RElbowRoll": 0.945,
        "RWristYaw": 1.576,
        "LShoulderPitch": 0.3,
        "LShoulderRoll": -0.2,
        "LElbowYaw": -1.2,
        "LElbowRoll": -1.2,
        "LWristYaw": 0.0,
    },
}

# Which hand touches a part by default.
PART_HAND: dict[str, str] = {
    "torso": "right",
    "head": "right",
    "l_wrist": "right",
    "r_wrist": "left",
}

# The 25 test taxels of the high-res torso (0-based high-res taxel indices).
TORSO_TEST_GRID: tuple[int, ...] = (
    5,
    13,
    18,
    23,
    28,
    31,
    56,
    63,
    68,
    70,
    100,
    113,
    126,
    157,
    169,
    185,
    192,
    198,
    204,
    208,
    211,
    226,
    233,
    238,
    240,
)

# Observation-space projections per part, with the original parameters (see skin.projection).
PROJECTIONS: dict[str, dict[str, dict[str, object]]] = {
    "torso": {
        "planar": {"kind": "planar"},
        "cylindrical": {
            "kind": "cylindrical",
            "radius": 0.100,
            "centre": (0.0, 0.0, 0.050),
            "arc": False,
        },
        "cylindrical-arc": {
            "kind": "cylindrical",
            "radius": 0.100,
            "centre": (0.0, 0.0, 0.050),
            "arc": True,
        },
    },
    "head": {
        "planar": {"kind": "planar"},
        "cylindrical": {
            "kind": "cylindrical",
            "radius": 0.100,
            "centre": (0.0, 0.0, 0.180),
            "shift": (-0.005, 0.0, 0.132),
            "arc": False,
        },
        "cylindrical-arc": {
            "kind": "cylindrical",
            "radius": 0.100,
            "centre": (0.0, 0.0, 0.180),
            "shift": (-0.005, 0.0, 0.132),
            "arc": True,
        },
    },
    # The wrists (targets beyond the paper): position along the forearm and arc around it.
    "r_wrist": {"sleeve": {"kind": "sleeve", "radius": 0.038}},
    "l_wrist": {"sleeve": {"kind": "sleeve", "radius": 0.038}},
}

# The original's default projection per part and resolution.
DEFAULT_PROJECTION: dict[tuple[str, str], str] = {
    ("torso", "low"): "planar",
    ("torso", "high"): "cylindrical",
    ("head", "low"): "planar",
    ("head", "high"): "cylindrical-arc",
    ("r_wrist", "low"): "sleeve",
    ("r_wrist", "high"): "sleeve",
    ("l_wrist", "low"): "sleeve",
    ("l_wrist", "high"): "sleeve",
}

# Joints whose angle changes sign from the right side to the left (mirror in the sagittal plane).
_MIRRORED = {"ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw", "HeadYaw"}


def mirror_part(part: str) -> str:
    """The skin part on the other side of the body (the wrists swap; torso and head stay)."""
    return {"r_wrist": "l_wrist", "l_wrist": "r_wrist"}.get(part, part)


def home_angles(hand: str, part: str, names: tuple[str, ...]) -> tuple[float, ...]:
    """Angles (rad) of ``names`` from the right-hand home posture of ``part``, mirrored for the left."""
    base = HOME_POSTURES[part if hand == "right" else mirror_part(part)]
    values = []
    for name in names:
        if name.startswith("Head"):
            value = base.get(name, 0.0)
            values.append(-value if hand == "left" and name == "HeadYaw" else value)
            continue
        joint = name[1:]
        source = name if hand == "right" else {"L": "R", "R": "L"}[name[0]] + joint
        value = base.get(source, 0.0)
        values.append(-value if hand == "left" and joint in _MIRRORED else value)
    return tuple(values)


# Camera presets framing each skin part: lookat (m), distance (m), azimuth and elevation (deg).
CAMERA_VIEWS: dict[str, dict[str, Any]] = {
    "torso": {"lookat": (0.06, 0.0, 0.07), "distance": 0.45, "azimuth": 195.0, "elevation": -12.0},
    "head": {"lookat": (0.05, 0.0, 0.17), "distance": 0.38, "azimuth": 160.0, "elevation": -8.0},
    "r_wrist": {
        "lookat": (0.12, 0.0, 0.06),
        "distance": 0.55,
        "azimuth": 210.0,
        "elevation": -25.0,
    },
    "l_wrist": {
        "lookat": (0.12, 0.0, 0.06),
        "distance": 0.55,
        "azimuth": 150.0,
        "elevation": -25.0,
    },
}


def camera_view(part: str) -> dict[str, Any]:
    """The camera preset framing a skin part: ``lookat`` (m), ``distance`` (m), angles (deg)."""
    return dict(CAMERA_VIEWS.get(part, CAMERA_VIEWS["torso"]))
