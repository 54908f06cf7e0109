"""The Nao body as a learner sees it: one hand, one target skin part, its 2-D observation space.

A task owns the generator its body's motor noise is drawn from (``rng``): every movement
(``execute``, ``execute_batch`` row by row, ``reach``) takes its draws from it, in order.
``task.with_rng(other)`` is a view of the same task (same body, spaces) drawing from another
generator, so that e.g. an evaluation does not change the learning trajectory's noise. The learner
stores the commanded posture; the noise only affects what the body executes.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from selftouch.interface import ActionSpace, Metric, ObservationSpace, Touch
from selftouch.robot.nao import (
    ARM_JOINTS,
    DEFAULT_PROJECTION,
    HEAD_JOINTS,
    NAO,
    PROJECTIONS,
    TORSO_TEST_GRID,
    home_angles,
)
from selftouch.simulation.body import (
    BODY_VERSION,
    Body,
    BodyConfig,
    Mode,
    ReachOutcome,
    check_rng,
)
from selftouch.simulation.spec import TaskSpec, single_part_spec
from selftouch.skin.graph import farthest_point_subset, graph_distances, neighbour_graph
from selftouch.skin.layout import SkinPart
from selftouch.skin.projection import ProjectionConfig, goal_bounds, project
from selftouch.validation import Constraint, Interval, Options, ParameterError

__all__ = [
    "SelfTouchTask",
    "make_nao_task",
    "observation_space",
    "test_taxels",
    "HAND_ROLES",
    "TASK_VERSION",
]

Hand = Literal["right", "left"]
#: Geometry of the acting arm whose touches count: the original lumped hand, pen and wrist casing
#: (with its skin) together.
HAND_ROLES: frozenset[str] = frozenset({"tip", "pen", "hand", "casing", "skin"})
#: Version of the task's behaviour (body, projections, touch rule); saved with every result.
#: The pruned task model (``simulation.model.kept_geoms``) moves bit for bit like the full one, so
#: it is the same task version.
TASK_VERSION = f"{BODY_VERSION}/task-1"
_PADDING = Interval(float, 0.0, None)


def _check(owner: str, name: str, value: Any, constraint: Constraint) -> None:
    """Raise ``ParameterError`` in the project's wording if ``value`` breaks ``constraint``."""
    if not constraint.check(value):
        raise ParameterError(
            f"The {name!r} parameter of {owner} must be {constraint.describe()}. "
            f"Got {value!r} instead."
        )


def _home_for(hand: Hand, part: str, names: tuple[str, ...]) -> np.ndarray:
    """A posture for ``names`` from the right-hand home posture of ``part``, mirrored for the left."""
    return np.array(home_angles(hand, part, names))


def test_taxels(part: str, skin: SkinPart) -> tuple[int, ...]:
    """Evaluation targets: all taxels at low resolution; a 25-taxel grid at high resolution."""
    if skin.resolution == "low":
        return tuple(range(skin.n_taxels))
    if part == "torso":
        return TORSO_TEST_GRID
    # A grid comparable to the torso's: 25 taxels spread by farthest-point sampling.
    return farthest_point_subset(skin.positions, 25)


def observation_space(
    part: str,
    skin: SkinPart,
    *,
    projection: str | None = None,
    metric: Metric = "euclidean",
    goal_padding: float = 1.0,
) -> ObservationSpace:
    """The 2-D observation space of a skin part."""
    options = PROJECTIONS.get(part, {})
    name = projection or DEFAULT_PROJECTION[(part, skin.resolution)]
    if name not in options:
        raise ParameterError(
            f"The 'projection' parameter for part {part!r} must be one of {sorted(options)}. "
            f"Got {name!r} instead."
        )
    _check("observation_space", "goal_padding", goal_padding, _PADDING)
    taxels = project(skin.positions, ProjectionConfig(**options[name]))  # type: ignore[arg-type]
    low, high = goal_bounds(taxels, goal_padding)
    distances = graph_distances(skin.positions, neighbour_graph(skin.positions))
    return ObservationSpace(
        part=part,
        taxels=taxels,
        low=low,
        high=high,
        test_taxels=test_taxels(part, skin),
        metric=metric,
        taxel_distances=distances,
        projection=name,
    )


@dataclass(frozen=True)
class _Joints:
    names: tuple[str, ...]
    body_index: np.ndarray


class SelfTouchTask:
    """One hand reaching one target skin part of the simulated Nao (an ``Environment``).

    Args:
        body: the simulated body (must actuate the hand's arm, and the head for head targets).
        hand: ``"right"`` or ``"left"``.
        part: target skin part.
        mode: motion mode of every movement.
        projection: observation-space projection (default: the original's for part and resolution).
        metric: reaching-error metric between taxels.
        goal_padding: goal box = taxel box padded by this many extents per side.
        rng: the generator of the body's motor noise (required to move a noisy body).
    """

    version: str = TASK_VERSION

    def __init__(
        self,
        body: Body,
        *,
        hand: Hand = "right",
        part: str = "torso",
        mode: Mode = "physical",
        projection: str | None = None,
        metric: Metric = "euclidean",
        goal_padding: float = 1.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        owner = "SelfTouchTask"
        if not isinstance(body, Body):
            raise ParameterError(
                f"The 'body' parameter of {owner} must be a Body. Got {body!r} instead."
            )
        config = body.config
        #: the task this is (the body's skin, movement and noise; the given hand, part, spaces)
        self.spec = single_part_spec(
            owner,
            hand=hand,
            part=part,
            mode=mode,
            projection=projection,
            metric=metric,
            goal_padding=goal_padding,
            resolution=config.resolution,
            collisions=config.collisions,
            motor_noise=config.motor_noise,
            start_jitter=config.start_jitter,
        )
        names = ARM_JOINTS[hand] + (HEAD_JOINTS if part == "head" else ())
        missing = [n for n in names if n not in body.joint_names]
        if missing:
            raise ParameterError(
                f"The 'body' parameter of {owner} must actuate {missing} for hand {hand!r} "
                f"and part {part!r}; build it with those limbs."
            )
        self.body = body
        self.hand = hand
        self.part = part
        self.mode: Mode = mode
        self.rng = check_rng(rng, owner)
        self._joints = _Joints(
            names, np.array([body.joint_names.index(n) for n in names], dtype=int)
        )
        low, high = NAO.joint_limits(names)
        self.action_space = ActionSpace(
            names=names, low=low, high=high, home=_home_for(hand, part, names)
        )
        self.observation_space = observation_space(
            part,
            body.skin[part],
            projection=projection,
            metric=metric,
            goal_padding=goal_padding,
        )
        passive = tuple(n for n in body.joint_names if n not in names)
        self._start = np.zeros(body.n_joints)
        self._start[[body.joint_names.index(n) for n in passive]] = _home_for(hand, part, passive)
        self._limb = f"{hand[0]}_arm"

    @classmethod
    def from_spec(
        cls, spec: TaskSpec, *, rng: np.random.Generator | None = None, prune: bool = True
    ) -> SelfTouchTask:
        """The task of ``spec`` (one Nao hand and part) on a freshly built body (``prune``: the
        model holds only what the task can touch, ``simulation.model.kept_geoms``)."""
        body = Body(BodyConfig.for_task(spec, prune=prune))
        return cls(
            body,
            hand=spec.hand,
            part=spec.part,
            mode=spec.mode,
            projection=spec.projection,
            metric=spec.metric,
            goal_padding=spec.goal_padding,
            rng=rng,
        )

    def with_rng(self, rng: np.random.Generator) -> SelfTouchTask:
        """A view of this task (same body and spaces) whose movements draw noise from ``rng``."""
        view = copy.copy(self)
        view.rng = check_rng(rng, "SelfTouchTask.with_rng")
        return view

    def body_posture(self, q: np.ndarray) -> np.ndarray:
        """The full body posture (rad) for a task command ``q`` (other joints held still)."""
        full = self._start.copy()
        full[self._joints.body_index] = q
        return full

    def touch_of(self, outcome: ReachOutcome) -> Touch | None:
        """The learner's observation of a movement outcome: a touch of the target by the hand."""
        for contact in outcome.touches.get(self.part, ()):  # deepest first
            if contact.limb == self._limb and contact.geom in HAND_ROLES:
                taxel = contact.taxel
                return Touch(x=self.observation_space.taxels[taxel].copy(), taxel=taxel)
        return None

    def reach(self, q: np.ndarray) -> ReachOutcome:
        """The full outcome of one movement to task command ``q`` (noise drawn from ``rng``)."""
        q = self.action_space.validate(q)
        if self.body.noisy and self.rng is None:
            config = self.body.config
            raise ParameterError(
                f"The 'rng' parameter of SelfTouchTask must be a numpy.random.Generator to move "
                f"a body with execution noise (motor_noise={config.motor_noise} rad, "
                f"start_jitter={config.start_jitter} rad): pass rng=numpy.random.default_rng(seed)"
                f" to make_nao_task or SelfTouchTask (or use task.with_rng), or build the body "
                f"with motor_noise=0. Got None instead."
            )
        return self.body.reach(
            self.body_posture(q), mode=self.mode, start=self._start, rng=self.rng
        )

    def execute(self, q: np.ndarray) -> Touch | None:
        """Run one movement; the touch of the target part, or ``None`` (a miss)."""
        return self.touch_of(self.reach(q))

    def execute_batch(self, qs: np.ndarray) -> list[Touch | None]:
        """Run ``(n, motor_dim)`` independent movements in row order; one result per row."""
        qs = np.atleast_2d(np.asarray(qs, dtype=np.float64))
        if qs.ndim != 2 or qs.shape[1] != self.action_space.motor_dim:
            raise ValueError(
                f"qs must have shape (n, {self.action_space.motor_dim}); got {qs.shape}."
            )
        return [self.execute(q) for q in qs]


def make_nao_task(
    *, rng: np.random.Generator | None = None, prune: bool = True, **fields: Any
) -> SelfTouchTask:
    """``make_task(TaskSpec(**fields), rng)`` for one Nao hand and part (a fresh Nao body).

    ``fields`` are :class:`~selftouch.simulation.spec.TaskSpec`'s (``hand``, ``part``,
    ``resolution``, ``mode``, ``motor_noise``, ...); a bad value names ``make_nao_task``.
    ``prune``: build the model without the geoms the task can never bring into contact
    (``simulation.model.kept_geoms``; movements are bit-identical; ``False``: the full model).
    """
    check_rng(rng, "make_nao_task")
    _check("make_nao_task", "prune", prune, Options((False, True)))
    spec = single_part_spec("make_nao_task", **fields)
    return SelfTouchTask.from_spec(spec, rng=rng, prune=bool(prune))
