"""The MuJoCo model, built in code (``mujoco.MjSpec``) from a :class:`~selftouch.robot.description.RobotDescription`.

There is no XML: every body, joint, geom, skin module and servo is added to an ``MjSpec`` from the
description, then compiled.

Skin modules are collision geometry: each triangle module is a thin triangular prism (convex mesh)
whose outer face holds the taxels, so the collision cost does not grow with the number of taxels;
which taxels a contact activates is computed from the contact point (``simulation.contacts``). The
casing backing geoms and the link primitives sit behind the skin, so a pen between modules touches
casing, not skin.

Collision filtering (``contype``/``conaffinity`` bits, see :func:`collision_bits`), two rules:

- ``"hand"`` (the original's): in the original Gazebo model only the hand's links had ``selfCollide``
  set, and two links collide only if one of them self-collides. So each arm's *hand group* (every geom
  on its end-effector link: hand, pen, pen tip, wrist casing, and the skin mounted on that link)
  collides with everything except its own arm; every other geom (torso, head, upper arms, forearms)
  collides only with the hand groups of other arms, so an upper arm passes through the chest.
- ``"all"``: static parts (torso, head) collide with every arm and not with each other; an arm
  collides with the static parts and with the other arms (every link), never with itself.

Pruning (``ModelOptions.prune``, :func:`kept_geoms`): a task's model may leave out the collision
geoms that no movement it allows can bring into contact, so that MuJoCo's collision pass does not
visit them (collision is most of a physical step). A pair of geoms can never touch when

1. the collision rule's bits refuse it (e.g. under ``"hand"`` an upper arm and the torso);
2. neither geom moves (no actuated joint between it and the root): MuJoCo never collides two
   bodies welded to the world;
3. one is a *resting* arm's forearm, hand, pen, pen tip, wrist casing or wrist skin
   (:data:`OUT_OF_REACH_ROLES`: an arm with no actuated joint hangs at q = 0 beside the torso) and
   the other moves: over the moving arm's (and head's) whole joint box the nearest approach is
   1.6 cm (right arm moving, with or without the head) and 2.8 cm (left arm), found by sampling
   20 000 postures and minimising locally from the 8 nearest; ``tests/simulation/test_pruning.py``
   rechecks it (nothing left out comes within 1 cm).

A geom is left out when every pair it forms is impossible; every pair that can occur keeps both its
geoms, with the same numbers and the same order within their bodies, so contact is unaffected.
Only the resting arm's upper arm is not covered by 3: the moving hand can reach it. Visual-only
geoms (taxel visuals) always stay; rendering builds the full model (``prune=False``).

Precision: numbers enter the model rounded to 9 significant digits (the servo damping, the
armature, the command filter's time constant and the link inertias to 6), the precision of the
XML text this model was first generated as. The rounding is far below any physical tolerance
(< 1 nm at the robot's scale) and keeps the compiled model bit-for-bit the one the recorded results
of ``BODY_VERSION`` nao-skin-3 came from: the physical outcome amplifies the last bit (see
``simulation.body``), and at full precision 1.4 % (low-res) and 1.7 % (high-res) of the 1000
reference movements of ``benchmarks/model_equivalence.py`` touch another taxel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from selftouch.robot.description import Geom, RobotDescription
from selftouch.skin.layout import SkinPart

__all__ = [
    "ModelOptions",
    "build_spec",
    "build_model",
    "casing_body_name",
    "module_mesh_name",
    "taxel_geom_name",
    "MODULE_THICKNESS",
    "Collisions",
    "collision_bits",
    "kept_geoms",
    "OUT_OF_REACH_ROLES",
]

Collisions = Literal["hand", "all"]

#: Roles of a resting arm's geoms that no moving limb can reach (module docstring, Pruning).
OUT_OF_REACH_ROLES: frozenset[str] = frozenset({"forearm", "hand", "pen", "tip", "casing", "skin"})
#: Depth of the skin-module prisms behind the taxel plane (m).
MODULE_THICKNESS: float = 0.003
_GREY, _LIGHT_GREY = (0.82, 0.82, 0.80, 1.0), (0.75, 0.75, 0.73, 1.0)
_RGBA: dict[str, tuple[float, float, float, float]] = {
    "body": _GREY,
    "head": _GREY,
    "upper_arm": _LIGHT_GREY,
    "forearm": _LIGHT_GREY,
    "hand": (0.70, 0.70, 0.68, 1.0),
    "pen": (0.15, 0.25, 0.55, 1.0),
    "tip": (0.85, 0.35, 0.10, 1.0),
    "casing": (0.35, 0.35, 0.38, 1.0),
    "module": (0.22, 0.22, 0.25, 1.0),
    "taxel": (0.95, 0.85, 0.25, 1.0),
}
_GEOM_TYPE = {
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "box": mujoco.mjtGeom.mjGEOM_BOX,
}
#: The geom drawing each taxel footprint shape (``skin.layout.TaxelFootprint.shape``).
_TAXEL_GEOM = {"square": mujoco.mjtGeom.mjGEOM_BOX, "disc": mujoco.mjtGeom.mjGEOM_CYLINDER}
#: Visual group of the taxel geoms (the renderer's default shows groups 0-2).
TAXEL_GROUP = 1
#: Offscreen framebuffer (pixels) the renderer can draw into.
OFFSCREEN_SIZE = (1600, 1200)


@dataclass(frozen=True)
class ModelOptions:
    """What to build.

    Args:
        actuated: joint names that get a joint and a position servo; other joints are welded at 0.
        skin_parts: the skin parts whose modules are built, with their taxels (for visuals).
        timestep: physics step (s).
        taxel_visuals: add non-colliding taxel geoms (for rendering only).
        armature: rotor inertia added to every joint (kg m^2), for a stable stiff servo.
        servo_timeconst: time constant (s) of a first-order filter on the servo commands; 0 sends the
            target at once (the original). With a filter every joint's reference moves in step, so
            the hand follows the straight joint-space path more closely.
        collisions: which geoms collide (module docstring): ``"hand"`` (the original's rule) or
            ``"all"``.
        prune: leave out the collision geoms that no movement of the actuated joints can bring
            into contact (:func:`kept_geoms`); contact is unaffected for every pair that can occur.
    """

    actuated: tuple[str, ...]
    skin_parts: tuple[SkinPart, ...]
    timestep: float = 0.005
    taxel_visuals: bool = False
    armature: float = 0.01
    servo_timeconst: float = 0.0
    collisions: Collisions = "hand"
    prune: bool = False


def _decimal(values: ArrayLike, digits: int = 9) -> list[float]:
    """``values``, flattened, rounded to ``digits`` significant decimal digits (module docstring)."""
    return [float(f"{float(v):.{digits}g}") for v in np.ravel(values)]


def _size(values: tuple[float, ...]) -> list[float]:
    """A MuJoCo size triple: the given entries, the rest 0."""
    return (_decimal(values) + [0.0, 0.0, 0.0])[:3]


def collision_bits(
    group: str, *, hand: bool, arms: tuple[str, ...], rule: Collisions
) -> tuple[int, int]:
    """``(contype, conaffinity)`` of a geom of link group ``group`` (``hand``: on an end-effector)."""
    if rule not in ("hand", "all"):
        raise ValueError(f"collisions must be one of ['hand', 'all']; got {rule!r}.")
    if len(arms) > 15:
        raise ValueError(f"At most 15 arms fit MuJoCo's 32 collision bits; got {len(arms)}.")
    arm_bit = {arm: 1 << (1 + i) for i, arm in enumerate(arms)}  # bit 0: the static parts
    if rule == "all":
        if group not in arm_bit:
            return 1, sum(arm_bit.values())
        return arm_bit[group], 1 + sum(b for a, b in arm_bit.items() if a != group)
    hand_bit = {arm: 1 << (1 + len(arms) + i) for i, arm in enumerate(arms)}
    if group not in arm_bit:  # static: only the hands
        return 1, sum(hand_bit.values())
    others = [a for a in arms if a != group]
    if hand:  # everything except its own arm
        return hand_bit[group], 1 + sum(arm_bit[a] | hand_bit[a] for a in others)
    return arm_bit[group], sum(hand_bit[a] for a in others)


@dataclass(frozen=True)
class _CollisionGeom:
    """A collision geom as the model builds it: its link group, role, bits and whether it moves."""

    name: str
    group: str
    role: str
    bits: tuple[int, int]
    moving: bool


def _collision_geoms(robot: RobotDescription, options: ModelOptions) -> list[_CollisionGeom]:
    """Every collision geom (link primitives, casings, skin modules) ``build_spec`` would add."""
    arms = tuple(robot.arm_groups)
    hands = set(robot.arm_groups.values())
    parent = {j.child: j for j in robot.joints}

    def moving(link: str) -> bool:
        joint = parent.get(link)
        return joint is not None and (joint.name in options.actuated or moving(joint.parent))

    def geom(name: str, link: str, group: str, role: str) -> _CollisionGeom:
        bits = collision_bits(group, hand=link in hands, arms=arms, rule=options.collisions)
        return _CollisionGeom(name, group, role, bits, moving(link))

    found = [geom(g.name, k.name, k.group, g.role) for k in robot.links for g in k.geoms]
    for part in options.skin_parts:
        spec = robot.skin_part(part.name)
        found += [geom(g.name, part.link, spec.group, g.role) for g in spec.backing]
        found += [
            geom(module_mesh_name(part.name, m), part.link, spec.group, "skin")
            for m in range(part.n_modules)
        ]
    return found


def kept_geoms(robot: RobotDescription, options: ModelOptions) -> frozenset[str]:
    """Names of the collision geoms some movement of ``options.actuated`` can bring into contact.

    The rule is the module docstring's (Pruning). For the Nao's paper tasks it keeps, with the
    right hand acting (the left hand mirrors it):

    - torso or head target (the right arm moves; for the head the head too), ``"hand"`` rule:
      the torso, the head and their skin, the left upper arm (the right hand can reach all of
      them), the right hand group (hand, pen, tip, wrist casing, wrist skin). Left out: the left
      forearm, hand group and wrist skin (out of reach), and the right upper arm and forearm
      (under ``"hand"`` they collide only with the left hand group).
    - the same with ``"all"``: also the right upper arm and forearm (they collide with the torso,
      the head and the left upper arm).
    - a wrist target (both arms move): everything.

    The motion mode does not enter: both modes move the same joints within the same limits.
    """
    geoms = _collision_geoms(robot, options)
    resting = {g for g in robot.arm_groups if not any(x.moving for x in geoms if x.group == g)}
    far = [g.group in resting and g.role in OUT_OF_REACH_ROLES for g in geoms]
    kept: set[str] = set()
    for i, a in enumerate(geoms):
        for j in range(i + 1, len(geoms)):
            b = geoms[j]
            if not (a.moving or b.moving) or (far[i] and b.moving) or (far[j] and a.moving):
                continue
            if a.bits[0] & b.bits[1] or b.bits[0] & a.bits[1]:
                kept.update((a.name, b.name))
    return frozenset(kept)


def casing_body_name(part: str) -> str:
    """Name of the (welded) body whose frame is a skin part's casing frame."""
    return f"{part}_casing"


def module_mesh_name(part: str, module: int) -> str:
    """Name of a skin module's mesh and geom."""
    return f"skin_{part}_{module:02d}"


def taxel_geom_name(part: str, taxel: int) -> str:
    """Name of a taxel's visual geom (built with ``ModelOptions.taxel_visuals``)."""
    return f"taxel_{part}_{taxel}"


def build_model(robot: RobotDescription, options: ModelOptions) -> mujoco.MjModel:
    """The compiled MuJoCo model of ``robot`` as ``options`` ask."""
    return build_spec(robot, options).compile()


def build_spec(robot: RobotDescription, options: ModelOptions) -> mujoco.MjSpec:
    """The ``mujoco.MjSpec`` of ``robot`` as ``options`` ask (compile it with ``.compile()``)."""
    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = True
    spec.option.timestep = _decimal(options.timestep)[0]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.default.geom.friction = [0.5, 0.005, 0.0001]
    spec.default.geom.condim = 3
    _add_scenery(spec)
    kept = kept_geoms(robot, options) if options.prune else None
    for part in options.skin_parts:
        outline = part.module_outline()
        for m in range(part.n_modules):
            if kept is not None and module_mesh_name(part.name, m) not in kept:
                continue
            top = outline[m]
            bottom = top - MODULE_THICKNESS * part.module_rotations[m][:, 2]
            spec.add_mesh(
                name=module_mesh_name(part.name, m),
                uservert=_decimal(np.concatenate([top, bottom])),
            )
    root = spec.worldbody.add_body(name=robot.root, pos=[0.0, 0.0, 0.0])
    _add_link(spec, root, robot, options, robot.root, kept)
    for a, b in robot.contact_excludes:
        spec.add_exclude(bodyname1=a, bodyname2=b)
    for name in options.actuated:
        joint = robot.joint(name)
        actuator = spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrlrange=_decimal([joint.low, joint.high]),
        )
        kv = max(joint.kv, 2.0 * np.sqrt(joint.kp * options.armature))
        timeconst = _decimal(options.servo_timeconst, 6)[0] if options.servo_timeconst > 0 else -1
        actuator.set_to_position(
            kp=_decimal(joint.kp)[0], kv=_decimal(kv, 6)[0], timeconst=timeconst
        )
    return spec


def _add_scenery(spec: mujoco.MjSpec) -> None:
    """The sky, the lights and the offscreen buffer the renderer relies on."""
    spec.visual.global_.offwidth, spec.visual.global_.offheight = OFFSCREEN_SIZE
    spec.visual.quality.shadowsize = 4096
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[1.0, 1.0, 1.0],
        rgb2=[0.80, 0.84, 0.90],
        width=32,
        height=512,
    )
    world = spec.worldbody
    world.add_light(name="key", pos=[0.6, -0.4, 0.8], dir=[-0.6, 0.4, -0.6], diffuse=[0.8] * 3)
    world.add_light(name="fill", pos=[0.5, 0.6, 0.5], dir=[-0.5, -0.6, -0.4], diffuse=[0.4] * 3)


def _add_link(
    spec: mujoco.MjSpec,
    body: mujoco.MjsBody,
    robot: RobotDescription,
    options: ModelOptions,
    link_name: str,
    kept: frozenset[str] | None,
) -> None:
    """Fill ``body`` with link ``link_name``: inertia, geoms, skin casings, then the child links.

    ``kept``: the collision geoms to build (``None``: all).
    """
    link = robot.link(link_name)
    arms = tuple(robot.arm_groups)
    hand = link_name in robot.arm_groups.values()

    def bits(group: str) -> tuple[int, int]:
        return collision_bits(group, hand=hand, arms=arms, rule=options.collisions)

    # A small sphere-like inertia; the links' exact inertia tensors do not matter for servoed
    # reaching.
    inertia = _decimal([max(2.0 / 5.0 * link.mass * 0.03**2, 1e-6)] * 3, 6)
    body.explicitinertial = True
    body.mass, body.inertia, body.ipos = _decimal(link.mass)[0], inertia, [0.0, 0.0, 0.0]
    for geom in link.geoms:
        if kept is None or geom.name in kept:
            _add_geom(body, geom, link.group, bits(link.group))
    for part in options.skin_parts:
        if part.link != link_name:
            continue
        part_spec = robot.skin_part(part.name)
        contype, conaffinity = bits(part_spec.group)
        for geom in part_spec.backing:
            if kept is None or geom.name in kept:
                _add_geom(body, geom, part_spec.group, (contype, conaffinity))
        casing = body.add_body(name=casing_body_name(part.name), pos=_decimal(part.casing_offset))
        for m in range(part.n_modules):
            if kept is not None and module_mesh_name(part.name, m) not in kept:
                continue
            casing.add_geom(
                name=module_mesh_name(part.name, m),
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname=module_mesh_name(part.name, m),
                contype=contype,
                conaffinity=conaffinity,
                rgba=_RGBA["module"],
            )
        if options.taxel_visuals:
            _add_taxel_visuals(casing, part)
    for joint in robot.joints:
        if joint.parent != link_name:
            continue
        child = body.add_body(name=joint.child, pos=_decimal(joint.origin))
        if joint.name in options.actuated:
            child.add_joint(
                name=joint.name,
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=_decimal(joint.axis),
                range=_decimal([joint.low, joint.high]),
                limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                armature=_decimal(options.armature, 6)[0],
            )
        _add_link(spec, child, robot, options, joint.child, kept)


def _add_geom(body: mujoco.MjsBody, geom: Geom, group: str, bits: tuple[int, int]) -> None:
    """Add a collision primitive of link group ``group`` to ``body``."""
    contype, conaffinity = bits
    added = body.add_geom(
        name=geom.name,
        type=_GEOM_TYPE[geom.kind],
        size=_size(geom.size),
        contype=contype,
        conaffinity=conaffinity,
        rgba=_RGBA.get(geom.role if geom.role != "body" else group, _RGBA["body"]),
    )
    if geom.fromto is not None:
        added.fromto = _decimal(geom.fromto)
    else:
        added.pos = _decimal(geom.pos)
    if geom.zaxis is not None:
        added.alt.type = mujoco.mjtOrientation.mjORIENTATION_ZAXIS
        added.alt.zaxis = _decimal(geom.zaxis)


def _add_taxel_visuals(casing: mujoco.MjsBody, part: SkinPart) -> None:
    """Non-colliding geoms drawing the taxels of a part from its footprint (for rendering)."""
    footprint = part.footprint
    half_height = footprint.thickness / 2.0
    if footprint.shape == "square":
        size = [footprint.half_size, footprint.half_size, half_height]
    else:
        size = [footprint.half_size, half_height, 0.0]
    for i in range(part.n_taxels):
        quat = np.zeros(4)
        rotation = part.module_rotations[part.triangle[i]]
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation).ravel())
        casing.add_geom(
            name=taxel_geom_name(part.name, i),
            type=_TAXEL_GEOM[footprint.shape],
            size=size,
            pos=_decimal(part.positions[i] + half_height * part.normals[i]),
            quat=_decimal(quat),
            contype=0,
            conaffinity=0,
            group=TAXEL_GROUP,
            rgba=_RGBA["taxel"],
        )
