"""The iCub upper body from the URDF of a named iCub model of ``icub-models`` (an optional extra).

``icub-models`` (robotology, CC BY-SA 4.0) is read where pip installed it and never copied: install
it with ``pip install "selftouch[icub]"``. This module parses the URDF itself (links, joint frames,
axes and limits, inertias, collision meshes) and keeps the upper body: the chain from ``root_link``
through the torso to ``chest``, and everything the chest carries (neck and head, both arms with
hands), without the skin-patch and sensor frames (``*_skin_*``) and without the legs. The MuJoCo
model is generated from it by ``selftouch.simulation.icub_model``.

Frames: those of the URDF (iCub convention: ``root_link`` x backward, y to the robot's right, z up);
the world places ``root_link`` turned by pi about z, so that in the world x points forward and y to
the robot's left as for the Nao.

The end-effector of each arm (:data:`HAND_LINK`) is the hand: the convex hull of its collision
mesh is what touches. The V2 models' hand is one rigid link with straight fingers, and within the
URDF's joint limits the fingertip cannot touch the chest's middle without the hand's hull meeting
the chest first, so the whole hand touches (the home postures below). Its fingertip
(:attr:`IcubBody.tips`), a reference point, is the vertex of the hand's collision mesh farthest
from the wrist, moved :data:`TIP_RADIUS` inward toward the wrist.

:data:`HOME_POSTURES` (found by inverse kinematics of the hand's hull onto a test taxel, the other
joints at 0): at each the right hand touches the part's skin, and only it (no other contact).
"""

from __future__ import annotations

import functools
import importlib
import importlib.metadata
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from selftouch.validation import Anything, Options, ParameterError, param, validate_fields

__all__ = [
    "DEFAULT_MODEL",
    "EXTRA_HINT",
    "IcubModelsMissing",
    "ARM_JOINTS",
    "NECK_JOINTS",
    "TORSO_JOINTS",
    "HAND_LINK",
    "TIP_RADIUS",
    "HOME_POSTURES",
    "HOME_TARGET",
    "PART_HAND",
    "UrdfMesh",
    "UrdfLink",
    "UrdfJoint",
    "Urdf",
    "IcubConfig",
    "IcubBody",
    "icub_models",
    "icub_models_version",
    "urdf_path",
    "parse_urdf",
    "load_icub",
    "rpy_matrix",
]

#: The iCub model used unless another is named (the iCub 2.5 of the Gazebo simulations).
DEFAULT_MODEL: str = "iCubGazeboV2_5"
#: How to get the iCub models.
EXTRA_HINT: str = 'the iCub needs the optional extra icub-models: pip install "selftouch[icub]"'

#: The joints of each arm a self-touch reach needs, shoulder to wrist.
ARM_JOINTS: dict[str, tuple[str, ...]] = {
    side: tuple(
        f"{side[0]}_{j}"
        for j in (
            "shoulder_pitch",
            "shoulder_roll",
            "shoulder_yaw",
            "elbow",
            "wrist_prosup",
            "wrist_pitch",
            "wrist_yaw",
        )
    )
    for side in ("right", "left")
}
#: The neck joints.
NECK_JOINTS: tuple[str, ...] = ("neck_pitch", "neck_roll", "neck_yaw")
#: The torso joints (welded at 0 unless :attr:`IcubConfig.torso` is set).
TORSO_JOINTS: tuple[str, ...] = ("torso_pitch", "torso_roll", "torso_yaw")
#: The end-effector link of each arm.
HAND_LINK: dict[str, str] = {"right": "r_hand", "left": "l_hand"}
#: Radius of the sphere at the fingertip (m).
TIP_RADIUS: float = 0.006

#: Home postures (rad) per target skin part: the right hand touches the part's skin.
HOME_POSTURES: dict[str, dict[str, float]] = {
    "torso": dict(
        zip(
            ARM_JOINTS["right"],
            (-0.2204, 0.8835, 1.3067, 1.85, 0.7795, -1.2531, -0.0345),
            strict=True,
        )
    ),
    "l_forearm": dict(
        zip(
            ARM_JOINTS["right"] + ARM_JOINTS["left"],
            (-0.6251, 0.2955, 0.8777, 1.3008, 0.3335, -0.0464, 0.1231)
            + (-1.032, 0.3569, 0.5778, 1.1483, 0.264, -0.48, 0.0436),
            strict=True,
        )
    ),
}
#: The taxel (id within the part) the hand touches at each home posture.
HOME_TARGET: dict[str, int] = {"torso": 223, "l_forearm": 33}
#: Which hand touches a part by default.
PART_HAND: dict[str, str] = {"torso": "right", "l_forearm": "right"}

_ROOT = "root_link"
_UPPER_BODY_ROOT = "chest"


class IcubModelsMissing(ImportError):
    """``icub-models`` is not installed; the message names the extra."""


def icub_models() -> Any:
    """The ``icub_models`` module, or :class:`IcubModelsMissing` naming the extra."""
    try:
        return importlib.import_module("icub_models")
    except ImportError:
        raise IcubModelsMissing(f"icub-models is not installed: {EXTRA_HINT}.") from None


def icub_models_version() -> str:
    """The installed ``icub-models`` version (e.g. ``3.2.0``)."""
    icub_models()
    return importlib.metadata.version("icub-models")


def urdf_path(model: str = DEFAULT_MODEL) -> Path:
    """The URDF file of iCub model ``model`` in the installed ``icub-models``."""
    package = icub_models()
    names = sorted(package.get_robot_names())
    if model not in names:
        raise ParameterError(
            f"The 'model' parameter must be one of {names}. Got {model!r} instead."
        )
    return Path(package.get_model_file(model))


def rpy_matrix(rpy: tuple[float, ...]) -> np.ndarray:
    """``(3, 3)`` rotation of URDF fixed-axis roll-pitch-yaw angles: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@dataclass(frozen=True)
class UrdfMesh:
    """A mesh of a link: its STL file, scale and pose in the link frame (m, rad)."""

    file: Path
    scale: tuple[float, ...]
    xyz: tuple[float, ...]
    rpy: tuple[float, ...]


@dataclass(frozen=True)
class UrdfLink:
    """A URDF link: mass (kg), centre of mass and inertia (kg m^2) in the link frame, meshes.

    Args:
        name: link name.
        mass: mass (kg).
        com: centre of mass in the link frame (m).
        com_rpy: orientation of the inertia frame (rad).
        inertia: ``(ixx, iyy, izz, ixy, ixz, iyz)`` in the inertia frame.
        collision: the collision meshes.
        visual: the visual meshes.
    """

    name: str
    mass: float
    com: tuple[float, ...]
    com_rpy: tuple[float, ...]
    inertia: tuple[float, ...]
    collision: tuple[UrdfMesh, ...]
    visual: tuple[UrdfMesh, ...]


@dataclass(frozen=True)
class UrdfJoint:
    """A URDF joint: the child frame's pose in the parent frame, its axis (child frame) and limits."""

    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple[float, ...]
    rpy: tuple[float, ...]
    axis: tuple[float, ...]
    low: float
    high: float


@dataclass(frozen=True)
class Urdf:
    """A parsed URDF: its robot name, links by name and joints in file order."""

    name: str
    links: dict[str, UrdfLink]
    joints: tuple[UrdfJoint, ...]

    def joint(self, name: str) -> UrdfJoint:
        """The joint called ``name``."""
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise KeyError(f"Unknown joint {name!r}.")

    def parent_joint(self, link: str) -> UrdfJoint | None:
        """The joint whose child is ``link`` (``None`` for the root)."""
        for joint in self.joints:
            if joint.child == link:
                return joint
        return None


def _floats(text: str | None, default: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(float(v) for v in text.split()) if text else default


def _origin(element: ET.Element | None) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if element is None:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    return (
        _floats(element.get("xyz"), (0.0, 0.0, 0.0)),
        _floats(element.get("rpy"), (0.0, 0.0, 0.0)),
    )


def _mesh_file(filename: str, urdf: Path) -> Path:
    """The file of a ``package://iCub/...`` (or relative) mesh name next to the URDF's models."""
    if filename.startswith("package://"):
        rest = filename[len("package://") :].split("/", 1)[1]
        return urdf.parent.parent.parent / rest  # <share>/iCub/robots/<model>/model.urdf
    return (urdf.parent / filename).resolve()


def _meshes(link: ET.Element, tag: str, urdf: Path) -> tuple[UrdfMesh, ...]:
    out = []
    for element in link.findall(tag):
        mesh = element.find("geometry/mesh")
        if mesh is None:
            continue
        xyz, rpy = _origin(element.find("origin"))
        out.append(
            UrdfMesh(
                file=_mesh_file(mesh.get("filename", ""), urdf),
                scale=_floats(mesh.get("scale"), (1.0, 1.0, 1.0)),
                xyz=xyz,
                rpy=rpy,
            )
        )
    return tuple(out)


def parse_urdf(path: Path) -> Urdf:
    """Parse a URDF file: links (inertia, meshes) and joints (frames, axes, limits)."""
    root = ET.parse(path).getroot()
    links: dict[str, UrdfLink] = {}
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass = 0.0
        com, com_rpy = _origin(None)
        inertia: tuple[float, ...] = (0.0,) * 6
        if inertial is not None:
            mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
            mass = float(mass_el.get("value", "0")) if mass_el is not None else 0.0
            com, com_rpy = _origin(inertial.find("origin"))
            if inertia_el is not None:
                inertia = tuple(
                    float(inertia_el.get(k, "0"))
                    for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
                )
        name = link.get("name", "")
        links[name] = UrdfLink(
            name=name,
            mass=mass,
            com=com,
            com_rpy=com_rpy,
            inertia=inertia,
            collision=_meshes(link, "collision", path),
            visual=_meshes(link, "visual", path),
        )
    joints = []
    for joint in root.findall("joint"):
        xyz, rpy = _origin(joint.find("origin"))
        axis_el, limit = joint.find("axis"), joint.find("limit")
        parent, child = joint.find("parent"), joint.find("child")
        joints.append(
            UrdfJoint(
                name=joint.get("name", ""),
                kind=joint.get("type", ""),
                parent=parent.get("link", "") if parent is not None else "",
                child=child.get("link", "") if child is not None else "",
                xyz=xyz,
                rpy=rpy,
                axis=_floats(axis_el.get("xyz") if axis_el is not None else None, (1.0, 0.0, 0.0)),
                low=float(limit.get("lower", "0")) if limit is not None else 0.0,
                high=float(limit.get("upper", "0")) if limit is not None else 0.0,
            )
        )
    return Urdf(name=root.get("name", ""), links=links, joints=tuple(joints))


@dataclass(frozen=True, kw_only=True)
class IcubConfig:
    """Which iCub to build.

    Args:
        model: the ``icub-models`` robot (checked against the installed package when loading).
        torso: actuate the three torso joints (otherwise welded at 0).
    """

    model: str = param(DEFAULT_MODEL, constraint=Anything(str), doc="icub-models robot name")
    torso: bool = param(False, constraint=Options((False, True)), doc="actuate the torso joints")

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True, eq=False)
class IcubBody:
    """The iCub upper body of one URDF.

    Args:
        config: what was asked for.
        urdf_file: the URDF it came from.
        version: the ``icub-models`` version.
        urdf: the parsed URDF.
        links: upper-body link names, parents before children (``root_link`` first).
        joints: the joints between them, in the order of ``links[1:]`` (each link's parent joint).
        actuated: the joints that move: both arms, the neck, the torso if asked.
        tips: the fingertip sphere centre of each arm in its hand frame (m).
    """

    config: IcubConfig
    urdf_file: Path
    version: str
    urdf: Urdf
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    actuated: tuple[str, ...]
    tips: dict[str, tuple[float, float, float]] = field(default_factory=dict)

    def joint_limits(self, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` limit arrays (rad) of the named joints (the URDF's)."""
        joints = [self.urdf.joint(n) for n in names]
        return np.array([j.low for j in joints]), np.array([j.high for j in joints])

    def group(self, link: str) -> str:
        """The limb a link belongs to: ``r_arm``, ``l_arm`` or ``body`` (torso, neck, head)."""
        chain = link
        while chain not in (_UPPER_BODY_ROOT, _ROOT):
            joint = self.urdf.parent_joint(chain)
            if joint is None:
                break
            if joint.name.startswith("r_shoulder_pitch"):
                return "r_arm"
            if joint.name.startswith("l_shoulder_pitch"):
                return "l_arm"
            chain = joint.parent
        return "body"


def stl_vertices(path: Path) -> np.ndarray:
    """``(n, 3)`` vertices (file units) of a binary STL file (every triangle's three corners)."""
    data = path.read_bytes()
    count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    if len(data) != 84 + 50 * count:
        raise ValueError(f"{path} is not a binary STL file.")
    record = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
    triangles = np.frombuffer(data, dtype=record, count=count, offset=84)
    return triangles["corners"].reshape(-1, 3).astype(np.float64)


def mesh_points(mesh: UrdfMesh) -> np.ndarray:
    """``(n, 3)`` a mesh's vertices in its link frame (m)."""
    v = stl_vertices(mesh.file) * np.asarray(mesh.scale)
    return v @ rpy_matrix(mesh.rpy).T + np.asarray(mesh.xyz)


def _tip(urdf: Urdf, hand: str) -> tuple[float, float, float]:
    points = np.concatenate([mesh_points(m) for m in urdf.links[hand].collision])
    far = points[np.argmax(np.linalg.norm(points, axis=1))]
    centre = far * (1.0 - TIP_RADIUS / np.linalg.norm(far))
    return (float(centre[0]), float(centre[1]), float(centre[2]))


@functools.cache
def load_icub(config: IcubConfig = IcubConfig()) -> IcubBody:
    """The iCub upper body of ``config`` (raises :class:`IcubModelsMissing` without the extra)."""
    path = urdf_path(config.model)
    urdf = parse_urdf(path)
    children: dict[str, list[UrdfJoint]] = {}
    for joint in urdf.joints:
        children.setdefault(joint.parent, []).append(joint)
    chain = [_UPPER_BODY_ROOT]
    while chain[0] != _ROOT:
        up = urdf.parent_joint(chain[0])
        if up is None:
            raise ValueError(f"{path}: no chain from {_ROOT} to {_UPPER_BODY_ROOT}.")
        chain.insert(0, up.parent)
    links = list(chain)
    joints: list[UrdfJoint | None] = [urdf.parent_joint(c) for c in chain[1:]]
    stack = [_UPPER_BODY_ROOT]
    while stack:
        for joint in children.get(stack.pop(0), []):
            if "_skin_" in joint.child:
                continue
            links.append(joint.child)
            joints.append(joint)
            stack.append(joint.child)
    actuated = ARM_JOINTS["right"] + ARM_JOINTS["left"] + NECK_JOINTS
    if config.torso:
        actuated = TORSO_JOINTS + actuated
    names = {j.name for j in joints if j is not None}
    missing = [n for n in actuated if n not in names]
    if missing:
        raise ValueError(f"{path}: the iCub model lacks the joints {missing}.")
    return IcubBody(
        config=config,
        urdf_file=path,
        version=icub_models_version(),
        urdf=urdf,
        links=tuple(links),
        joints=tuple(j for j in joints if j is not None),
        actuated=actuated,
        tips={side: _tip(urdf, hand) for side, hand in HAND_LINK.items()},
    )
