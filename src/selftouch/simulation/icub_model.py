"""The iCub's MuJoCo model, built in code (``mujoco.MjSpec``) from the URDF and the skin figures.

Bodies and joints follow the URDF (``selftouch.robot.icub``): each link is a body at its joint's
origin (position and roll-pitch-yaw), revolute joints are hinges about the URDF axis with its limits
(the actuated ones; the others are welded at 0), inertias are the URDF's.

Collision geometry, chosen so that the skin is the outer surface where there is skin:

- every skin triangle module is a thin triangular prism (convex mesh) whose outer face holds its
  taxels, as for the Nao (``simulation.model``), with :data:`MODULE_THICKNESS`;
- a skinned link (chest, upper arms, forearms) collides through its skin and a *backing*: the
  convex hull of its taxels moved :data:`BACKING_DEPTH` inward along their normals, behind the
  modules; its STL mesh is drawn but does not collide;
- every other link (torso, neck, head, shoulders, elbows, wrists, hands) collides through the
  convex hull of its URDF collision mesh. The end-effector that touches is the hand (its hull);
  each hand carries a site at the fingertip (``robot.icub``), a reference point that does not
  collide.

Collision filtering is the Nao's (``simulation.model.collision_bits``) with the arms ``r_arm`` and
``l_arm``; a hand group is every geom of the hand link. Position servos drive the actuated joints
with the gains of :data:`SERVO_GAINS` (tuned and measured:
``benchmarks/icub_gains.py``, docs/icub.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from selftouch.robot.icub import HAND_LINK, TIP_RADIUS, IcubBody, rpy_matrix
from selftouch.robot.icub_skin import ICUB_PARTS, IcubSkinPart, icub_skin_part
from selftouch.simulation.model import (
    MODULE_THICKNESS,
    Collisions,
    casing_body_name,
    collision_bits,
    module_mesh_name,
    taxel_geom_name,
)

__all__ = [
    "IcubModelOptions",
    "build_icub_spec",
    "build_icub_model",
    "BACKING_DEPTH",
    "SERVO_GAINS",
    "servo_gains",
    "WORLD_YAW",
    "tip_site_name",
    "backing_geom_name",
    "ARMS",
]

#: Depth of a skinned link's backing behind the taxel plane (m): 1 mm behind the module prisms.
BACKING_DEPTH: float = MODULE_THICKNESS + 0.001
#: Position-servo gains per joint (the side's ``r_``/``l_`` prefix dropped): stiffness kp
#: (N m/rad) and damping kv (N m s/rad). The rule: kp holds the joint within 0.005 rad of its
#: target (half the motor noise) against its largest gravity torque over the joint limits
#: (300 random postures, torso free), and kv gives a damping ratio of 2 at the joint's largest
#: joint-space inertia (armature included): critical damping lets the light wrist overshoot by up
#: to 100 % under the shoulder's step, ratio 2 keeps every joint under 5 %. No torque limits (as
#: the Nao's). Measured by ``benchmarks/icub_gains.py`` (docs/icub.md).
SERVO_GAINS: dict[str, tuple[float, float]] = {
    "torso_pitch": (5800.0, 330.0),
    "torso_roll": (2700.0, 215.0),
    "torso_yaw": (1000.0, 100.0),
    "shoulder_pitch": (800.0, 46.0),
    "shoulder_roll": (820.0, 45.0),
    "shoulder_yaw": (270.0, 17.5),
    "elbow": (220.0, 14.0),
    "wrist_prosup": (30.0, 3.9),
    "wrist_pitch": (34.0, 4.1),
    "wrist_yaw": (34.0, 3.4),
    "neck_pitch": (310.0, 16.0),
    "neck_roll": (230.0, 12.0),
    "neck_yaw": (22.0, 2.4),
}


def servo_gains(joint: str) -> tuple[float, float]:
    """``(kp, kv)`` of an actuated joint's position servo (:data:`SERVO_GAINS`)."""
    key = joint[2:] if joint[:2] in ("r_", "l_") else joint
    return SERVO_GAINS[key]


#: ``root_link``'s yaw in the world (rad): the iCub faces the world's +x.
WORLD_YAW: float = np.pi
#: The arms, as collision groups.
ARMS: tuple[str, ...] = ("r_arm", "l_arm")
_RGBA = {
    "body": (0.80, 0.80, 0.78, 1.0),
    "r_arm": (0.74, 0.74, 0.72, 1.0),
    "l_arm": (0.74, 0.74, 0.72, 1.0),
    "module": (0.22, 0.22, 0.25, 1.0),
    "backing": (0.35, 0.35, 0.38, 0.3),
    "taxel": (0.95, 0.85, 0.25, 1.0),
    "tip": (0.85, 0.35, 0.10, 1.0),
}
_VISUAL_GROUP, _TAXEL_GROUP = 2, 1


@dataclass(frozen=True)
class IcubModelOptions:
    """What to build.

    Args:
        skin_parts: the skin parts whose modules are built (default: all five).
        timestep: physics step (s).
        taxel_visuals: add non-colliding taxel geoms (for rendering).
        armature: rotor inertia added to every joint (kg m^2).
        collisions: which geoms collide: ``"hand"`` or ``"all"`` (``simulation.model``).
    """

    skin_parts: tuple[str, ...] = ICUB_PARTS
    timestep: float = 0.005
    taxel_visuals: bool = False
    armature: float = 0.01
    collisions: Collisions = "hand"


def tip_site_name(side: str) -> str:
    """Name of the fingertip site of arm ``side`` (``right``/``left``)."""
    return f"{side[0]}_tip"


def backing_geom_name(part: str) -> str:
    """Name of a skinned link's backing geom."""
    return f"{part}_backing"


def build_icub_model(
    body: IcubBody, options: IcubModelOptions = IcubModelOptions()
) -> mujoco.MjModel:
    """The compiled MuJoCo model of the iCub ``body`` as ``options`` ask."""
    return build_icub_spec(body, options).compile()


def _quat(rotation: np.ndarray) -> list[float]:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rotation, dtype=np.float64).ravel())
    return q.tolist()


def build_icub_spec(
    body: IcubBody, options: IcubModelOptions = IcubModelOptions()
) -> mujoco.MjSpec:
    """The ``mujoco.MjSpec`` of the iCub ``body`` (compile it with ``.compile()``)."""
    for part in options.skin_parts:
        if part not in ICUB_PARTS:
            raise ValueError(
                f"The 'skin_parts' parameter must hold parts of {list(ICUB_PARTS)}. Got {part!r}."
            )
    spec = mujoco.MjSpec()
    spec.modelname = f"icub_{body.config.model}"
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.option.timestep = options.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.default.geom.friction = [0.5, 0.005, 0.0001]
    world = spec.worldbody
    world.add_light(name="key", pos=[0.8, -0.5, 0.8], dir=[-0.6, 0.4, -0.6], diffuse=[0.8] * 3)
    world.add_light(name="fill", pos=[0.6, 0.7, 0.5], dir=[-0.5, -0.6, -0.4], diffuse=[0.4] * 3)
    skins = {icub_skin_part(p).skin.link: icub_skin_part(p) for p in options.skin_parts}
    skinned = set(skins)
    bodies: dict[str, mujoco.MjsBody] = {}
    mesh_names: set[str] = set()
    for name in body.links:
        joint = body.urdf.parent_joint(name) if name != body.links[0] else None
        if joint is None:
            parent = world
            pos, quat = [0.0, 0.0, 0.0], _quat(rpy_matrix((0.0, 0.0, WORLD_YAW)))
        else:
            parent = bodies[joint.parent]
            pos, quat = list(joint.xyz), _quat(rpy_matrix(joint.rpy))
        b = parent.add_body(name=name, pos=pos, quat=quat)
        bodies[name] = b
        _add_inertia(b, body, name)
        group = body.group(name)
        hand = name in HAND_LINK.values()
        bits = collision_bits(group, hand=hand, arms=ARMS, rule=options.collisions)
        for k, mesh in enumerate(body.urdf.links[name].collision):
            mesh_name = f"{name}_mesh_{k}"
            if mesh_name not in mesh_names:
                spec.add_mesh(name=mesh_name, file=str(mesh.file), scale=list(mesh.scale))
                mesh_names.add(mesh_name)
            contype, conaffinity = (0, 0) if name in skinned else bits
            b.add_geom(
                name=mesh_name,
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname=mesh_name,
                pos=list(mesh.xyz),
                quat=_quat(rpy_matrix(mesh.rpy)),
                contype=contype,
                conaffinity=conaffinity,
                group=_VISUAL_GROUP if name in skinned else 0,
                rgba=_RGBA[group],
            )
        if hand:
            side = next(s for s, h in HAND_LINK.items() if h == name)
            b.add_site(
                name=tip_site_name(side),
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[TIP_RADIUS, 0.0, 0.0],
                pos=list(body.tips[side]),
                rgba=_RGBA["tip"],
            )
        if name in skins:
            _add_skin(spec, b, skins[name], bits, options)
        if (
            joint is not None
            and joint.kind in ("revolute", "continuous")
            and (joint.name in body.actuated)
        ):
            b.add_joint(
                name=joint.name,
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=list(joint.axis),
                range=[joint.low, joint.high],
                limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                armature=options.armature,
            )
    for name in body.actuated:
        joint = body.urdf.joint(name)
        actuator = spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrlrange=[joint.low, joint.high],
        )
        kp, kv = servo_gains(name)
        actuator.set_to_position(kp=kp, kv=max(kv, 2.0 * np.sqrt(kp * options.armature)))
    return spec


def _add_inertia(b: mujoco.MjsBody, body: IcubBody, name: str) -> None:
    """The URDF inertia of link ``name`` (a tiny one for massless frames)."""
    link = body.urdf.links[name]
    b.explicitinertial = True
    if link.mass <= 0.0:
        b.mass, b.inertia, b.ipos = 1e-6, [1e-10] * 3, [0.0, 0.0, 0.0]
        return
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    eigenvalues, vectors = np.linalg.eigh(tensor)
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] *= -1.0
    b.mass = link.mass
    b.ipos = list(link.com)
    b.iquat = _quat(rpy_matrix(link.com_rpy) @ vectors)
    b.inertia = np.maximum(eigenvalues, 1e-10).tolist()


def _add_skin(
    spec: mujoco.MjSpec,
    b: mujoco.MjsBody,
    part: IcubSkinPart,
    bits: tuple[int, int],
    options: IcubModelOptions,
) -> None:
    """A skinned link's backing, its casing body with the module prisms, and the taxel visuals."""
    skin = part.skin
    backing = skin.positions - BACKING_DEPTH * skin.normals
    spec.add_mesh(name=backing_geom_name(skin.name), uservert=backing.ravel().tolist())
    contype, conaffinity = bits
    b.add_geom(
        name=backing_geom_name(skin.name),
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=backing_geom_name(skin.name),
        contype=contype,
        conaffinity=conaffinity,
        rgba=_RGBA["backing"],
    )
    outline = skin.module_outline()
    casing = b.add_body(name=casing_body_name(skin.name), pos=list(skin.casing_offset))
    for m in range(skin.n_modules):
        top = outline[m]
        bottom = top - MODULE_THICKNESS * skin.module_rotations[m][:, 2]
        spec.add_mesh(
            name=module_mesh_name(skin.name, m),
            uservert=np.concatenate([top, bottom]).ravel().tolist(),
        )
        casing.add_geom(
            name=module_mesh_name(skin.name, m),
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=module_mesh_name(skin.name, m),
            contype=contype,
            conaffinity=conaffinity,
            rgba=_RGBA["module"],
        )
    if not options.taxel_visuals:
        return
    half = skin.footprint.thickness / 2.0
    for i in range(skin.n_taxels):
        casing.add_geom(
            name=taxel_geom_name(skin.name, i),
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[skin.footprint.half_size, half, 0.0],
            pos=(skin.positions[i] + half * skin.normals[i]).tolist(),
            quat=_quat(skin.module_rotations[skin.triangle[i]]),
            contype=0,
            conaffinity=0,
            group=_TAXEL_GROUP,
            rgba=_RGBA["taxel"],
        )
