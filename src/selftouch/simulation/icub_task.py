"""The iCub as a self-touch task: the right hand reaching the chest or the left forearm.

The same interface (``selftouch.interface.Environment``) and the same protocol as the Nao's
:class:`~selftouch.simulation.task.SelfTouchTask`: :class:`IcubSimBody` is a
:class:`~selftouch.simulation.body.Body` whose model is the iCub's
(``simulation.icub_model``) and whose movements run the Nao body's own code, so both motion modes
are the Nao's, unchanged:

- ``physical``: reset to the start posture, position servos drive the joints to the target, both
  hands polled every 0.1 s until they move less than 5 mm per poll (timeout 5 s: no observation),
  contacts read after a further 0.3 s; physics step 5 ms (implicit integration). The servo gains
  are :data:`~selftouch.simulation.icub_model.SERVO_GAINS` (tuned, ``benchmarks/icub_gains.py``).
- ``fast``: the kinematic sweep from the start posture, stopping at the first contact.
- motor noise: per movement one Gaussian draw (rad) per actuated joint added to the target, then
  clipped to the limits, from the task's generator (``rng``), in the Nao's order.

Tasks (:data:`ICUB_TASK_PARTS`): ``torso`` (the right hand on the chest) and ``forearm`` (the
right hand on the left forearm, the left arm held still at its home posture, as the Nao's other
arm holds its wrist out). The action space is the right arm's 7 joints (URDF limits); the home
posture is ``robot.icub.HOME_POSTURES``' (the hand touches the part there; on the forearm
:data:`TASK_HOME` presses it 1.5 mm deeper, so that it touches in physical mode too). The start posture is
q = 0 clipped to the limits (the arms hang down; the elbow at its 15-degree limit).

The touch rule is the Nao's (``simulation.contacts``): a contact of the hand activates the pads
within ``sqrt(2 rho h - h^2)`` of its point, with ``h`` = 1 mm the pad height and ``rho`` the
touching geom's curvature radius. The iCub's hand is a convex hull (a mesh, no radius), so it is
given :data:`HAND_CONTACT_RADIUS` (the curvature of its fingers' cover): a contact activates
pads within 4.4 mm of its point. The touched taxel is the activated one nearest the deepest skin
contact of the right hand.
"""

from __future__ import annotations

import functools
import threading
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np

from selftouch.interface import ActionSpace, Metric, ObservationSpace
from selftouch.robot.icub import (
    ARM_JOINTS,
    DEFAULT_MODEL,
    HAND_LINK,
    HOME_POSTURES,
    IcubConfig,
    load_icub,
)
from selftouch.robot.icub import IcubBody as IcubRobot
from selftouch.robot.icub_skin import ICUB_PARTS, IcubSkinPart, icub_skin_part
from selftouch.robot.nao import DEFAULT_MOTOR_NOISE
from selftouch.simulation.body import Body, BodyConfig, Collisions, Mode, ReachOutcome, check_rng
from selftouch.simulation.contacts import ContactReader, _ModuleInfo
from selftouch.simulation.icub_model import (
    IcubModelOptions,
    backing_geom_name,
    build_icub_spec,
)
from selftouch.simulation.model import casing_body_name, module_mesh_name
from selftouch.simulation.spec import TaskSpec
from selftouch.simulation.task import SelfTouchTask, _Joints
from selftouch.skin.graph import graph_distances
from selftouch.skin.projection import goal_bounds
from selftouch.validation import (
    Anything,
    Constraint,
    Interval,
    Options,
    ParameterError,
    Sequence_,
    param,
)

__all__ = [
    "ICUB_TASK_PARTS",
    "HAND_CONTACT_RADIUS",
    "ICUB_TASK_REVISION",
    "TASK_HOME",
    "IcubBodyConfig",
    "IcubSimBody",
    "IcubContactReader",
    "IcubSelfTouchTask",
    "make_icub_task",
    "icub_observation_space",
    "icub_task_version",
]

#: The iCub tasks: task part -> the skin part the right hand reaches.
ICUB_TASK_PARTS: dict[str, str] = {"torso": "torso", "forearm": "l_forearm"}
#: Curvature radius (m) given to the hand's hull by the touch rule (module docstring).
HAND_CONTACT_RADIUS: float = 0.010
#: The right arm's home posture (rad) per task part where it differs from ``HOME_POSTURES``: on
#: the forearm the plain home leaves the hand 0.1 mm off the skin once the servos hold the arms
#: against gravity, so the task's home presses the hand 1.5 mm into the module of taxel 33 (found
#: by Newton steps on the hand-module distance from the plain home; it touches taxel 33).
TASK_HOME: dict[str, dict[str, float]] = {
    "forearm": dict(
        zip(
            ARM_JOINTS["right"],
            (-0.6268, 0.2934, 0.878, 1.3025, 0.3333, -0.0465, 0.1227),
            strict=True,
        )
    )
}
#: Revision of the iCub task's behaviour (body, gains, touch rule); part of :func:`icub_task_version`.
ICUB_TASK_REVISION: str = "icub-task-1"

Part = Literal["torso", "forearm"]
_PARTS = Options(tuple(ICUB_TASK_PARTS))
_MODES = Options(("fast", "physical"))
_METRICS = Options(("euclidean", "graph"))
_PADDING = Interval(float, 0.0, None)
_NON_NEGATIVE = Interval(float, 0.0, None)
_HAND: Literal["right"] = "right"


def _check(owner: str, name: str, value: object, constraint: Constraint) -> None:
    if not constraint.check(value):
        raise ParameterError(
            f"The {name!r} parameter of {owner} must be {constraint.describe()}. "
            f"Got {value!r} instead."
        )


@dataclass(frozen=True, kw_only=True)
class IcubBodyConfig(BodyConfig):
    """The Nao body's options (same protocol defaults) and which iCub to build.

    ``resolution`` is always ``"high"`` (the iCub's skin has 10 pads per triangle) and the model
    always actuates both arms and the neck (``actuated``); ``skin_parts`` sense.
    """

    model: str = param(DEFAULT_MODEL, constraint=Anything(str), doc="icub-models robot name.")
    """The ``icub-models`` robot (checked against the installed package)."""
    resolution: Literal["high"] = param(
        "high", constraint=Options(("high",)), doc="Skin resolution (the iCub's: high)."
    )
    """The iCub skin's resolution: 10 pads per triangle module."""
    skin_parts: tuple[str, ...] = param(
        ICUB_PARTS, constraint=Sequence_(Options(ICUB_PARTS)), doc="Parts whose skin senses."
    )
    """Which iCub skin parts sense (every module is collision geometry regardless)."""
    actuated: tuple[str, ...] = param(
        ("right", "left", "head"),
        constraint=Options((("right", "left", "head"),)),
        doc="Limbs that move (the iCub model: both arms and the neck).",
    )
    """The limbs with servos: both arms and the neck (the iCub model actuates all three)."""


@functools.cache
def _skin_part(part: str) -> IcubSkinPart:
    return icub_skin_part(part)


class IcubContactReader(ContactReader):
    """The Nao's contact rule on the iCub model: roles ``hand``, ``skin``, ``body``, limbs by URDF."""

    def __init__(
        self,
        model: mujoco.MjModel,
        robot: IcubRobot,
        skin: dict[str, IcubSkinPart],
        sensing: tuple[str, ...],
    ) -> None:
        m = model
        self.model = model
        self.skin = {name: part.skin for name, part in skin.items()}
        self.sensing = set(sensing)
        self.module_of_geom: dict[int, _ModuleInfo] = {}
        module_role: dict[int, str] = {}
        for part in self.skin.values():
            body = m.body(casing_body_name(part.name)).id
            for k in range(part.n_modules):
                gid = m.geom(module_mesh_name(part.name, k)).id
                self.module_of_geom[gid] = _ModuleInfo(part.name, k, body)
                module_role[gid] = "skin"
            module_role[m.geom(backing_geom_name(part.name)).id] = "casing"
        links = set(robot.links)
        hands = set(HAND_LINK.values())
        self.role: dict[int, str] = {}
        self.limb: dict[int, str] = {}
        self.radius = np.zeros(m.ngeom)
        for gid in range(m.ngeom):
            b = int(m.geom_bodyid[gid])
            while m.body(b).name not in links and b > 0:
                b = int(m.body_parentid[b])
            link = m.body(b).name
            self.limb[gid] = robot.group(link) if link in links else "body"
            if link in hands:
                self.role[gid] = "hand"
                self.radius[gid] = HAND_CONTACT_RADIUS
            else:
                self.role[gid] = module_role.get(gid, "body")
        self.module_taxels: dict[tuple[str, int], tuple[np.ndarray, np.ndarray]] = {}
        for part in self.skin.values():
            planar = part.pad_plane_coordinates()
            for k in range(part.n_modules):
                idx = np.flatnonzero(part.triangle == k)
                self.module_taxels[(part.name, k)] = (idx, planar[idx])


class IcubSimBody(Body):
    """The iCub upper body with its skin in MuJoCo, moved by the Nao body's protocol.

    Args:
        config: the body options (the Nao's protocol defaults).
    """

    def __init__(self, config: IcubBodyConfig | None = None) -> None:  # noqa: D107
        self.config = config or IcubBodyConfig()
        if not isinstance(self.config, IcubBodyConfig):
            raise ParameterError(
                f"The 'config' parameter of IcubSimBody must be an IcubBodyConfig or None. "
                f"Got {self.config!r} instead."
            )
        config = self.config
        #: the iCub robot (URDF) the model is built from
        self.icub = load_icub(IcubConfig(model=config.model))
        self.robot = self.icub  # type: ignore[assignment]
        self.joint_names: tuple[str, ...] = self.icub.actuated
        self.icub_skin = {p: _skin_part(p) for p in ICUB_PARTS}
        self.skin = {p: s.skin for p, s in self.icub_skin.items()}
        #: what the MuJoCo model is built from (rendering adds taxel visuals to the same options)
        self.model_options = IcubModelOptions(  # type: ignore[assignment]
            timestep=config.timestep, collisions=config.collisions
        )
        self.model = build_icub_spec(self.icub, self.model_options).compile()  # type: ignore[arg-type]
        self.low, self.high = self.icub.joint_limits(self.joint_names)
        self.joint_space = ActionSpace(
            names=self.joint_names,
            low=self.low,
            high=self.high,
            home=np.clip(np.zeros(len(self.low)), self.low, self.high),
        )
        self._qadr = np.array(
            [self.model.jnt_qposadr[self.model.joint(n).id] for n in self.joint_names], dtype=int
        )
        self.contacts = IcubContactReader(self.model, self.icub, self.icub_skin, config.skin_parts)
        self._role, self._limb = self.contacts.role, self.contacts.limb
        #: the end-effector bodies whose motion decides when a physical movement has settled
        self._hand_bodies = [self.model.body(link).id for link in HAND_LINK.values()]
        self._local = threading.local()
        self._n_substeps = max(1, round(config.poll_interval / config.timestep))

    @property
    def version(self) -> str:
        """The iCub model and the ``icub-models`` version: ``"iCubGazeboV2_5@icub-models-3.2.0"``."""
        return f"{self.icub.config.model}@icub-models-{self.icub.version}"

    def home(self, part: str) -> np.ndarray:
        """``(n_joints,)`` the home posture for an iCub task part (other joints at 0, clipped)."""
        if part not in ICUB_TASK_PARTS:
            raise KeyError(f"No home posture for part {part!r}. Available: torso, forearm")
        posture = {**HOME_POSTURES[ICUB_TASK_PARTS[part]], **TASK_HOME.get(part, {})}
        q = np.array([posture.get(n, 0.0) for n in self.joint_names])
        return np.clip(q, self.low, self.high)


def icub_task_version(body: IcubSimBody) -> str:
    """The version of the iCub task's behaviour: the iCub model, ``icub-models``' and the revision."""
    return f"icub:{body.version}/{ICUB_TASK_REVISION}"


def icub_observation_space(
    part: str, *, metric: Metric = "euclidean", goal_padding: float = 1.0
) -> ObservationSpace:
    """The 2-D observation space of an iCub task part (``torso`` planar, ``forearm`` sleeve)."""
    _check("icub_observation_space", "part", part, _PARTS)
    _check("icub_observation_space", "metric", metric, _METRICS)
    _check("icub_observation_space", "goal_padding", goal_padding, _PADDING)
    skin = _skin_part(ICUB_TASK_PARTS[part])
    taxels = skin.taxels_2d()
    low, high = goal_bounds(taxels, goal_padding)
    return ObservationSpace(
        part=part,
        taxels=taxels,
        low=low,
        high=high,
        test_taxels=skin.test_taxels,
        metric=metric,
        taxel_distances=graph_distances(skin.skin.positions, skin.edges),
        projection=f"icub-{skin.projection.kind}",
    )


class IcubSelfTouchTask(SelfTouchTask):
    """The iCub's right hand reaching one skin part (an ``Environment``, as the Nao's task).

    Args:
        body: the simulated iCub.
        part: ``"torso"`` (the chest) or ``"forearm"`` (the left forearm).
        mode: motion mode of every movement.
        metric: reaching-error metric between taxels.
        goal_padding: goal box = taxel box padded by this many extents per side.
        rng: the generator of the body's motor noise (required to move a noisy body).
    """

    def __init__(  # noqa: PLR0913 - the Nao task's arguments
        self,
        body: IcubSimBody,
        *,
        part: Part = "torso",
        mode: Mode = "physical",
        metric: Metric = "euclidean",
        goal_padding: float = 1.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        owner = "IcubSelfTouchTask"
        if not isinstance(body, IcubSimBody):
            raise ParameterError(
                f"The 'body' parameter of {owner} must be an IcubSimBody. Got {body!r} instead."
            )
        _check(owner, "part", part, _PARTS)
        _check(owner, "mode", mode, _MODES)
        _check(owner, "metric", metric, _METRICS)
        _check(owner, "goal_padding", goal_padding, _PADDING)
        names = ARM_JOINTS[_HAND]
        self.body = body
        self.hand = _HAND
        self.task_part = part
        #: the skin part touched (``torso`` or ``l_forearm``), as ``ReachOutcome.touches`` keys it
        self.part = ICUB_TASK_PARTS[part]
        self.mode = mode
        self.rng = check_rng(rng, owner)
        self.version = icub_task_version(body)
        config = body.config
        #: the task this is (as ``SelfTouchTask.spec``: the body's movement and noise, the spaces)
        self.spec = TaskSpec.build(
            owner,
            body="icub",
            part=part,
            mode=mode,
            metric=metric,
            goal_padding=goal_padding,
            collisions=config.collisions,
            motor_noise=config.motor_noise,
            start_jitter=config.start_jitter,
        )
        index = np.array([body.joint_names.index(n) for n in names], dtype=int)
        self._joints = _Joints(names, index)
        low, high = body.icub.joint_limits(names)
        home = body.home(part)
        self.action_space = ActionSpace(names=names, low=low, high=high, home=home[index])
        self.observation_space = icub_observation_space(
            part, metric=metric, goal_padding=goal_padding
        )
        # the start posture: q = 0 clipped to the limits, the part's other arm at its home
        start = np.clip(np.zeros(body.n_joints), body.low, body.high)
        if part == "forearm":
            left = [body.joint_names.index(n) for n in ARM_JOINTS["left"]]
            start[left] = home[left]
        self._start = start
        self._limb = f"{_HAND[0]}_arm"

    def reach(self, q: np.ndarray) -> ReachOutcome:
        """The full outcome of one movement to task command ``q`` (noise drawn from ``rng``)."""
        q = self.action_space.validate(q)
        if self.body.noisy and self.rng is None:
            raise ParameterError(
                f"The 'rng' parameter of IcubSelfTouchTask must be a numpy.random.Generator to "
                f"move a body with execution noise (motor_noise={self.body.config.motor_noise} "
                f"rad): pass rng=numpy.random.default_rng(seed) to make_icub_task (or use "
                f"task.with_rng), or build the body with motor_noise=0. Got None instead."
            )
        return self.body.reach(
            self.body_posture(q), mode=self.mode, start=self._start, rng=self.rng
        )


def make_icub_task(  # noqa: PLR0913 - the Nao task's arguments
    *,
    part: Part = "torso",
    mode: Mode = "physical",
    metric: Metric = "euclidean",
    goal_padding: float = 1.0,
    collisions: Collisions = "hand",
    motor_noise: float = DEFAULT_MOTOR_NOISE,
    start_jitter: float = 0.0,
    model: str = DEFAULT_MODEL,
    rng: np.random.Generator | None = None,
) -> IcubSelfTouchTask:
    """A ready iCub self-touch task (raises ``IcubModelsMissing`` without the ``icub`` extra)."""
    owner = "make_icub_task"
    _check(owner, "part", part, _PARTS)
    _check(owner, "mode", mode, _MODES)
    _check(owner, "metric", metric, _METRICS)
    _check(owner, "goal_padding", goal_padding, _PADDING)
    _check(owner, "collisions", collisions, Options(("hand", "all")))
    _check(owner, "motor_noise", motor_noise, _NON_NEGATIVE)
    _check(owner, "start_jitter", start_jitter, _NON_NEGATIVE)
    _check(owner, "model", model, Anything(str))
    check_rng(rng, owner)
    body = IcubSimBody(
        IcubBodyConfig(
            model=model,
            mode=mode,
            collisions=collisions,
            motor_noise=float(motor_noise),
            start_jitter=float(start_jitter),
        )
    )
    return IcubSelfTouchTask(
        body, part=part, mode=mode, metric=metric, goal_padding=goal_padding, rng=rng
    )
