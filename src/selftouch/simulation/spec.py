"""The task a learner is given, declared and validated in one place: :class:`TaskSpec`.

A task is a body (the Nao in MuJoCo or the toy planar arm), the acting hand, the target skin part
(or ``"whole-body"``: both hands, every part they can touch), the skin resolution, how a movement
is simulated (motion mode, collision rule, motor noise, start jitter) and the observation space the
learner sees (projection, metric, goal padding). The experiment config, the whole-body config, the
body's construction, the Gymnasium env and the command line all hold or build a ``TaskSpec``;
``simulation.factory.make_task(spec, rng)`` turns one into an environment.

Every bound and rule is here once: a bad value raises :class:`~selftouch.validation.ParameterError`
naming the field and its allowed range (``TaskSpec.build(owner, ...)`` names the entry point the
user called instead of ``TaskSpec``), and a hand cannot target its own wrist.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Final, Literal

from selftouch.robot.nao import DEFAULT_MOTOR_NOISE, NAO
from selftouch.robot.nao import PROJECTIONS as NAO_PROJECTIONS
from selftouch.validation import (
    Interval,
    Options,
    ParameterError,
    build_named,
    param,
    validate_fields,
)

__all__ = [
    "TaskSpec",
    "single_part_spec",
    "WHOLE_BODY",
    "MAX_MOTOR_NOISE",
    "NOISE",
    "BODIES",
    "HANDS",
    "PARTS",
    "RESOLUTIONS",
    "MODES",
    "COLLISIONS",
    "METRICS",
    "PROJECTIONS",
]

#: The pseudo-part of whole-body tasks: both hands, every part they can touch.
WHOLE_BODY: Final = "whole-body"
BODIES = ("nao", "toy")
HANDS = ("right", "left")
PARTS = (*NAO.part_names, WHOLE_BODY)
RESOLUTIONS = ("low", "high")
MODES = ("fast", "physical")
COLLISIONS = ("hand", "all")
METRICS = ("euclidean", "graph")
#: Every projection the Nao's parts offer (which part offers which: ``robot.nao.PROJECTIONS``).
PROJECTIONS: tuple[str | None, ...] = (
    None,
    *dict.fromkeys(name for options in NAO_PROJECTIONS.values() for name in options),
)
#: The largest std (rad) of the motor noise and of the start jitter, for every body.
MAX_MOTOR_NOISE = 0.5
#: The range of the motor noise and of the start jitter (rad).
NOISE = Interval(float, 0.0, MAX_MOTOR_NOISE)

Body = Literal["nao", "toy"]
Hand = Literal["right", "left"]
Part = Literal["torso", "head", "r_wrist", "l_wrist", "whole-body"]
Resolution = Literal["low", "high"]
Mode = Literal["fast", "physical"]
Collisions = Literal["hand", "all"]
Metric = Literal["euclidean", "graph"]
Projection = Literal["planar", "cylindrical", "cylindrical-arc", "sleeve"]


@dataclass(frozen=True, kw_only=True)
class TaskSpec:
    """One body task: the body, the hand, the target part, the skin, the movement, the goal space."""

    body: Body = param(
        "nao", constraint=Options(BODIES), doc="The body: the Nao in MuJoCo, or the toy planar arm."
    )
    """The body: ``"nao"`` (MuJoCo) or ``"toy"`` (pure-NumPy planar arm with a skin band, for tests;
    it ignores ``hand``, ``part``, ``mode`` and ``projection``)."""
    hand: Hand = param(
        "right", constraint=Options(HANDS), doc="The acting hand (the one holding the pen)."
    )
    """The acting hand (the one holding the pen)."""
    part: Part = param(
        "torso", constraint=Options(PARTS), doc="The target skin part, or 'whole-body'."
    )
    """The target skin part; a hand cannot target its own wrist. ``"whole-body"``: both hands
    explore every part they can touch with a modular strategy (``amb-dgb``, ``random-dgb``,
    ``fixed-dgb``, ...); ``hand`` and ``projection`` are then unused."""
    neck: bool = param(
        True,
        constraint=Options((True, False)),
        doc="Whole-body experiments: each hand's command includes the two neck joints.",
    )
    """Whole-body experiments: whether each hand's command includes the two neck joints."""
    resolution: Resolution = param(
        "low",
        constraint=Options(RESOLUTIONS),
        doc="Skin resolution: one taxel per triangle or ten.",
    )
    """Skin resolution: ``"low"`` (one taxel per triangle) or ``"high"`` (ten per triangle)."""
    mode: Mode = param("physical", constraint=Options(MODES), doc="Simulation mode of a movement.")
    """Simulation mode: ``"physical"`` (position servos + contacts: the paper's protocol, default)
    or ``"fast"`` (a kinematic sweep: a quicker stand-in, labelled as such in every output)."""
    collisions: Collisions = param(
        "hand",
        constraint=Options(COLLISIONS),
        doc="Collision rule: 'hand' (the original's: only the hands collide) or 'all'.",
    )
    """Collision rule: ``"hand"`` (the original Gazebo model's: only the hand, pen and wrist
    casing collide with other body parts; the upper arm and forearm pass through) or ``"all"``
    (every arm link collides)."""
    motor_noise: float = param(
        DEFAULT_MOTOR_NOISE,
        constraint=NOISE,
        doc="Std (rad) of the execution noise on every commanded joint.",
    )
    """Std (rad) of the Gaussian execution noise on every commanded joint (0: a deterministic
    body, on which replaying a stored command always repeats its touch)."""
    start_jitter: float = param(
        0.0,
        constraint=NOISE,
        doc="Std (rad) of the Gaussian jitter of the start posture of every movement.",
    )
    """Std (rad) of the Gaussian jitter of the start posture of every movement."""
    projection: Projection | None = param(
        None,
        constraint=Options(PROJECTIONS),
        doc="Observation-space projection; None = the paper's.",
    )
    """Observation-space projection; None = the paper's choice for the part and resolution."""
    metric: Metric = param(
        "euclidean", constraint=Options(METRICS), doc="Distance between taxels for reaching errors."
    )
    """Distance between taxels for reaching errors: in the projection, or over the taxel graph."""
    goal_padding: float = param(
        1.0,
        constraint=Interval(float, 0.0, None),
        doc="Goal-space padding on each side, as a fraction of the taxel box extent.",
    )
    """Goal-space padding on each side, as a fraction of the taxel box extent (1.0: scripts)."""

    def __post_init__(self) -> None:
        validate_fields(self)
        for name in ("motor_noise", "start_jitter", "goal_padding"):
            object.__setattr__(self, name, float(getattr(self, name)))
        own_wrist = {"right": "r_wrist", "left": "l_wrist"}[self.hand]
        if self.body == "nao" and self.part == own_wrist:
            other = "l_wrist" if own_wrist == "r_wrist" else "r_wrist"
            raise ParameterError(
                f"The 'part' parameter of TaskSpec cannot be {self.part!r} with hand "
                f"{self.hand!r} (a hand cannot touch its own wrist); use part {other!r} or the "
                f"other hand."
            )
        if self.body == "nao" and self.projection is not None and self.part != WHOLE_BODY:
            allowed = list(NAO_PROJECTIONS[self.part])
            if self.projection not in allowed:
                raise ParameterError(
                    f"The 'projection' parameter of TaskSpec must be one of {allowed} "
                    f"(or None) for part {self.part!r}. Got {self.projection!r} instead."
                )
        if self.body == "toy" and self.metric != "euclidean":
            raise ParameterError(
                f"The 'metric' parameter of TaskSpec must be 'euclidean' for the toy "
                f"body. Got {self.metric!r} instead."
            )

    @classmethod
    def build(cls, owner: str = "TaskSpec", **values: Any) -> TaskSpec:
        """A spec from field values; a bad value raises ``ParameterError`` naming ``owner``."""
        names = [f.name for f in dataclasses.fields(cls)]
        for key in values:
            if key not in names:
                raise TypeError(f"{owner}() got an unexpected keyword argument {key!r}")
        return build_named(cls, values, owner)

    def replace(self, owner: str = "TaskSpec", **changes: Any) -> TaskSpec:
        """This spec with ``changes`` (validated; a bad value names ``owner``)."""
        return TaskSpec.build(owner, **{**dataclasses.asdict(self), **changes})

    @property
    def whole_body(self) -> bool:
        """Whether this is a whole-body task (both hands, every part they can touch)."""
        return self.part == WHOLE_BODY

    @property
    def name(self) -> str:
        """The task's name in results, e.g. ``right-torso-low`` (``toy-low`` for the toy body)."""
        if self.part == WHOLE_BODY:
            prefix = "toy-" if self.body == "toy" else ""
            return f"{prefix}whole-body-{self.resolution}"
        if self.body == "toy":
            return f"toy-{self.resolution}"
        return f"{self.hand}-{self.part}-{self.resolution}"


def single_part_spec(owner: str, **values: Any) -> TaskSpec:
    """A spec of one Nao hand and one Nao part (the Gymnasium env's, ``make_nao_task``'s)."""
    part = values.get("part", "torso")
    if not Options(NAO.part_names).check(part):
        raise ParameterError(
            f"The 'part' parameter of {owner} must be one of {list(NAO.part_names)}. "
            f"Got {part!r} instead."
        )
    if values.get("body", "nao") != "nao":
        raise ParameterError(
            f"The 'body' parameter of {owner} must be 'nao'. Got {values['body']!r} instead."
        )
    return TaskSpec.build(owner, **values)
