"""The whole Nao body as a modular learner sees it: both hands, every skin part they can touch.

A :class:`WholeBodyTask` drives a :class:`~selftouch.simulation.body.Body` that actuates both arms
and the head. Its goal spaces (modules) are ``(hand, part)`` for every acting hand and every skin
part but the hand's own wrist: ``right-torso``, ``right-head``, ``right-l_wrist``, ``left-torso``,
``left-head``, ``left-r_wrist``. For a hand:

- the command is its 5 arm joints, plus the 2 neck joints when ``neck`` (default), in rad;
- the other arm holds still in the posture the single-target tasks give it when the hand targets
  the other wrist (forearm across the front, ``robot.nao.HOME_POSTURES["l_wrist"]``, mirrored for
  the left hand); without ``neck`` the head holds the hand's head-target home posture;
- a module's home posture (the centre of its bootstrap) is the single-target task's home for that
  hand and part (:func:`selftouch.simulation.task._home_for`);
- a movement (:meth:`WholeBodyTask.execute`) reports the touch of that hand on every target part
  it touched, with the rule of :meth:`~selftouch.simulation.task.SelfTouchTask.touch_of`: the
  deepest contact on the part made by the acting arm's hand, pen, tip, wrist casing or wrist skin
  (``task.HAND_ROLES``). The acting hand's own wrist is never a target: nothing the hand does to
  its own sleeve is reported.

Each part's goal space is :func:`selftouch.simulation.task.observation_space` (the part's default
projection for the resolution), with its test taxels. It implements
:class:`selftouch.exploration.modular.ModularEnvironment`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, cast

import numpy as np

from selftouch.interface import ActionSpace, Metric, ObservationSpace, Touch
from selftouch.robot.nao import ARM_JOINTS, HEAD_JOINTS, NAO
from selftouch.simulation.body import BODY_VERSION, Body, BodyConfig, Mode, ReachOutcome
from selftouch.simulation.spec import WHOLE_BODY, TaskSpec
from selftouch.simulation.task import HAND_ROLES, Hand, _home_for, observation_space
from selftouch.validation import ParameterError

__all__ = ["WholeBodyTask", "make_whole_body_task", "WHOLE_BODY_VERSION", "HANDS", "own_wrist"]

#: Version of the whole-body task's behaviour (body, postures, touch rule); saved with results.
WHOLE_BODY_VERSION = f"{BODY_VERSION}/whole-body-1"
HANDS: tuple[str, ...] = ("right", "left")


def own_wrist(hand: str) -> str:
    """The skin part on the hand's own wrist (never a target of that hand)."""
    return f"{hand[0]}_wrist"


def _other(hand: str) -> str:
    return "left" if hand == "right" else "right"


class WholeBodyTask:
    """Both hands of the simulated Nao reaching every skin part they can touch.

    Args:
        body: the simulated body; must actuate both arms and the head.
        hands: the acting hands (default both); each gets one module per target part.
        neck: whether a hand's command includes the two neck joints.
        mode: motion mode of every movement (``None``: the body's default).
        metric: reaching-error metric between taxels.
        goal_padding: goal box = taxel box padded by this many extents per side.
        rng: the generator of the body's execution noise (when the body has noise).

    Attributes:
        modules: the ``GoalModule`` s, hand-major, parts in the robot's order.
        targets: ``{hand: (part, ...)}`` the parts each hand targets.
        version: :data:`WHOLE_BODY_VERSION`.
    """

    version: str = WHOLE_BODY_VERSION

    def __init__(
        self,
        body: Body,
        *,
        hands: tuple[str, ...] = HANDS,
        neck: bool = True,
        mode: Mode | None = None,
        metric: Metric = "euclidean",
        goal_padding: float = 1.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        from selftouch.exploration.modular import GoalModule

        if not hands or len(set(hands)) != len(hands) or any(h not in HANDS for h in hands):
            raise ParameterError(
                f"The 'hands' parameter of WholeBodyTask must be a tuple of distinct items of "
                f"{list(HANDS)}. Got {hands!r} instead."
            )
        if not isinstance(neck, bool):
            raise ParameterError(
                f"The 'neck' parameter of WholeBodyTask must be one of [True, False]. "
                f"Got {neck!r} instead."
            )
        needed = ARM_JOINTS["right"] + ARM_JOINTS["left"] + HEAD_JOINTS
        missing = [n for n in needed if n not in body.joint_names]
        if missing:
            raise ValueError(
                f"The whole-body task needs a body actuating both arms and the head; it does not "
                f"actuate {missing}. Build it with BodyConfig(actuated=('right', 'left', 'head'))."
            )
        self.body = body
        self.hands = tuple(hands)
        self.neck = neck
        self.mode: Mode | None = mode
        self.rng = rng
        parts = NAO.part_names
        self.targets = {h: tuple(p for p in parts if p != own_wrist(h)) for h in self.hands}
        self._spaces: dict[str, ObservationSpace] = {
            part: observation_space(part, body.skin[part], metric=metric, goal_padding=goal_padding)
            for part in parts
        }
        names_of = {h: ARM_JOINTS[h] + (HEAD_JOINTS if neck else ()) for h in self.hands}
        self._index = {
            h: np.array([body.joint_names.index(n) for n in names_of[h]], dtype=int)
            for h in self.hands
        }
        self._start: dict[str, np.ndarray] = {}
        self._action: dict[tuple[str, str], ActionSpace] = {}
        for name in self.hands:
            hand = cast(Hand, name)
            names = names_of[hand]
            low, high = NAO.joint_limits(names)
            for part in self.targets[hand]:
                self._action[(hand, part)] = ActionSpace(
                    names=names, low=low, high=high, home=_home_for(hand, part, names)
                )
            start = np.zeros(body.n_joints)
            passive = ARM_JOINTS[_other(hand)]
            start[[body.joint_names.index(n) for n in passive]] = _home_for(
                hand, own_wrist(_other(hand)), passive
            )
            if not neck:
                start[[body.joint_names.index(n) for n in HEAD_JOINTS]] = _home_for(
                    hand, "head", HEAD_JOINTS
                )
            self._start[hand] = start
        self.modules = tuple(GoalModule(h, p) for h in self.hands for p in self.targets[h])

    # ------------------------------------------------------------------ spaces
    def _key(self, module: object) -> tuple[str, str]:
        key = (getattr(module, "hand", None), getattr(module, "part", None))
        if key not in self._action:
            raise ValueError(
                f"Unknown module {module!r}. Available: {', '.join(m.name for m in self.modules)}."
            )
        return key

    def action_space(self, module: object) -> ActionSpace:
        """The hand's command space; ``home`` is the module's home posture (rad)."""
        return self._action[self._key(module)]

    def observation_space(self, module: object) -> ObservationSpace:
        """The goal space of the module's part."""
        return self._spaces[self._key(module)[1]]

    def part_space(self, part: str) -> ObservationSpace:
        """The goal space of a skin part (any part, the acting hands' own wrists included)."""
        if part not in self._spaces:
            raise ValueError(f"Unknown part {part!r}. Available: {', '.join(self._spaces)}.")
        return self._spaces[part]

    # ------------------------------------------------------------------ movements
    @classmethod
    def from_spec(
        cls,
        spec: TaskSpec,
        *,
        hands: tuple[str, ...] = HANDS,
        metric: Metric = "euclidean",
        goal_padding: float = 1.0,
        rng: np.random.Generator | None = None,
    ) -> WholeBodyTask:
        """The whole-body task of ``spec`` on a freshly built body (``spec``'s own metric and
        goal padding are not used: a whole-body experiment has always had the defaults)."""
        body = Body(BodyConfig.for_task(spec))
        return cls(
            body,
            hands=hands,
            neck=spec.neck,
            mode=spec.mode,
            metric=metric,
            goal_padding=goal_padding,
            rng=rng,
        )

    def with_rng(self, rng: np.random.Generator) -> WholeBodyTask:
        """The same task drawing the body's execution noise from ``rng`` (shares the body)."""
        view = object.__new__(WholeBodyTask)
        view.__dict__.update(self.__dict__)
        view.rng = rng
        return view

    def _hand(self, hand: str) -> str:
        if hand not in self._start:
            raise ValueError(f"Unknown hand {hand!r}. Available: {', '.join(self.hands)}.")
        return hand

    def body_posture(self, hand: str, q: np.ndarray) -> np.ndarray:
        """The full body posture (rad) for command ``q`` of ``hand`` (the rest held still)."""
        full = self._start[self._hand(hand)].copy()
        full[self._index[hand]] = q
        return full

    def reach(self, hand: str, q: np.ndarray) -> ReachOutcome:
        """The full outcome of one movement of ``hand`` to command ``q`` (rad)."""
        space = self._action[(self._hand(hand), self.targets[hand][0])]
        posture = self.body_posture(hand, space.validate(q))
        start = self._start[hand]
        return self.body.reach(posture, mode=self.mode, start=start, rng=self.rng)

    def touches_of(self, hand: str, outcome: ReachOutcome) -> dict[str, Touch]:
        """``{part: touch}``: the hand's touch on every target part of ``hand`` it touched."""
        limb = f"{hand[0]}_arm"
        found: dict[str, Touch] = {}
        for part in self.targets[self._hand(hand)]:
            for contact in outcome.touches.get(part, ()):  # deepest first
                if contact.limb == limb and contact.geom in HAND_ROLES:
                    taxel = int(contact.taxel)
                    found[part] = Touch(x=self._spaces[part].taxels[taxel].copy(), taxel=taxel)
                    break
        return found

    def execute(self, hand: str, q: np.ndarray) -> Mapping[str, Touch]:
        """One movement of ``hand`` to ``q`` (rad): ``{part: touch}`` for every target touched."""
        return self.touches_of(hand, self.reach(hand, q))

    def execute_batch(self, hand: str, qs: np.ndarray) -> list[Mapping[str, Touch]]:
        """``(n, motor_dim)`` independent movements of ``hand``; one ``{part: touch}`` per row."""
        qs = np.atleast_2d(np.asarray(qs, dtype=np.float64))
        return [self.execute(hand, q) for q in qs]


def make_whole_body_task(
    *,
    hands: tuple[str, ...] = HANDS,
    metric: Metric = "euclidean",
    goal_padding: float = 1.0,
    rng: np.random.Generator | None = None,
    **fields: Any,
) -> WholeBodyTask:
    """A whole-body task on a freshly built Nao body (both arms and the head actuated).

    ``fields`` are :class:`~selftouch.simulation.spec.TaskSpec`'s (``resolution``, ``mode``,
    ``collisions``, ``motor_noise``, ``start_jitter``, ``neck``); a bad value names
    ``make_whole_body_task``.
    """
    spec = TaskSpec.build("make_whole_body_task", **{"part": WHOLE_BODY, **fields})
    return WholeBodyTask.from_spec(
        spec, hands=hands, metric=metric, goal_padding=goal_padding, rng=rng
    )
