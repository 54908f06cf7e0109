"""The experiment config: plain typed data, validated when built.

An :class:`ExperimentConfig` is one body task (body, acting hand, target skin part, resolution,
projection, metric, motion mode, collision rule, motor noise) x one exploration strategy (a
registered strategy name plus any overrides of its parameters), the trial budget and the evaluation
protocol. It loads from TOML, YAML or JSON (``experiments.files``) and round-trips through
:func:`~selftouch.validation.to_dict`. What a config means beyond its fields (the resolved strategy,
its name tags, its task version and hash) is in ``experiments.variants``; studies (named lists of
experiments) are in ``experiments.study``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from selftouch.experiments import strategies
from selftouch.experiments.strategies import STRATEGY_OVERRIDES
from selftouch.experiments.variants import config_hash, resolve_strategy, variant_tags
from selftouch.simulation.spec import (
    RESOLUTIONS,
    WHOLE_BODY,
    Body,
    Collisions,
    Hand,
    Metric,
    Mode,
    Part,
    Projection,
    Resolution,
    TaskSpec,
)
from selftouch.validation import (
    Constraint,
    Forward,
    Interval,
    Options,
    ParameterError,
    Sequence_,
    flat,
    flat_init,
    from_dict,
    param,
    to_dict,
    validate_fields,
)

__all__ = [
    "ExperimentConfig",
    "PAPER_STRATEGIES",
    "STRATEGY_OVERRIDES",
    "WHOLE_BODY",
    "RESOLUTIONS",
]

#: Upper bounds of the trial budget (a bad value is refused before any memory is taken).
MAX_TRIALS = 10_000
MAX_ITERATIONS = 10_000_000
#: The most evaluation checkpoints a trial may have (``n_iterations / eval_every``, rounded up):
#: each evaluates every test taxel ``eval_repeats`` times and adds rows to ``tests.csv``.
MAX_CHECKPOINTS = 10_000
#: About how many bytes a trial keeps per iteration (goals, per-step counts, database rows).
BYTES_PER_ITERATION = 120
#: The strategies compared in the paper (Gama et al. 2020), by their registered names.
PAPER_STRATEGIES = ("rmb", "rgb", "dgb-15x15", "dgb-32x32", "rgb-do", "dgb-do")

#: Experiment and study names: a file-system-safe directory name. ``@`` joins the variant tags of a
#: generated name (``right-torso-low__rgb@sigma0.05rad``); the pattern is matched in full (a trailing
#: newline is refused).
_NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.@\-]*")
#: The longest name (a directory-name component, well within the usual 255-byte limit).
NAME_MAX_LENGTH = 200


def _joined_name(stem: str, tags: list[str]) -> str:
    """``stem@tag1@tag2...``; past NAME_MAX_LENGTH the tags that do not fit become ``@more-<hash>``."""
    full = stem + "".join(f"@{tag}" for tag in tags)
    if len(full) <= NAME_MAX_LENGTH:
        return full
    digest = hashlib.sha256(full.encode("utf-8")).hexdigest()[:10]
    tail = f"@more-{digest}"
    name = stem
    for tag in tags:
        if len(name) + 1 + len(tag) + len(tail) > NAME_MAX_LENGTH:
            break
        name += f"@{tag}"
    return name + tail


@dataclass(frozen=True)
class _Name(Constraint):
    """A file-system-safe name (letters, digits, '_', '.', '-', '@'), optionally None."""

    allow_none: bool = False

    def check(self, value: Any) -> bool:
        """Whether ``value`` is a safe name."""
        if value is None:
            return self.allow_none
        return (
            isinstance(value, str)
            and _NAME_PATTERN.fullmatch(value) is not None
            and len(value) <= NAME_MAX_LENGTH
        )

    def describe(self) -> str:
        """The rule in words."""
        text = (
            "a name of letters, digits, '_', '.', '-', '@' that starts with a letter or digit "
            f"(at most {NAME_MAX_LENGTH} characters)"
        )
        return text + (" or None" if self.allow_none else "")


@dataclass(frozen=True)
class _StrategyName(Constraint):
    """A strategy registered in :mod:`selftouch.exploration` (looked up when checked)."""

    def check(self, value: Any) -> bool:
        """Whether ``value`` names a registered strategy (single-part, modular or deep RL)."""
        return isinstance(value, str) and value in _all_strategy_names()

    def describe(self) -> str:
        """E.g. "one of ['rmb', 'rgb', ...]"."""
        return f"one of {list(_all_strategy_names())}"


@dataclass(frozen=True)
class _Cells(Constraint):
    """None, or a tuple of 1 to 8 ints in [1, 4096] (cells per goal-space axis)."""

    def check(self, value: Any) -> bool:
        """Whether ``value`` is None or a valid cells tuple."""
        return value is None or Sequence_(Interval(int, 1, 4096), 1, 8).check(value)

    def describe(self) -> str:
        """The rule in words."""
        return "None or a tuple of 1 to 8 ints, each in the range [1, 4096]"


def _all_strategy_names() -> tuple[str, ...]:
    """Every registered strategy name (``experiments.strategies``)."""
    return strategies.names()


@dataclass(frozen=True, kw_only=True, init=False)
class ExperimentConfig:
    """One experiment: a body task x one exploration strategy, its trials and its evaluation.

    A trial of an experiment is a pure function of (config, trial index): trial ``i`` uses the seed
    ``numpy.random.SeedSequence(seed).spawn(n_trials)[i]``.
    """

    label: str | None = param(
        None,
        constraint=_Name(allow_none=True),
        doc="Experiment name in results; None = '<hand>-<part>-<resolution>__<strategy>'.",
    )
    """Experiment name in results; None = ``<hand>-<part>-<resolution>__<strategy>``."""
    task: TaskSpec = flat(
        TaskSpec, doc="The body task (flat in plain data: body, hand, part, ..., goal_padding)."
    )
    """The body task: :class:`~selftouch.simulation.spec.TaskSpec` (its fields are flat on the
    command line, in config files and in ``experiment.json``; ``config.hand`` reads
    ``config.task.hand``)."""
    strategy: str = param(
        "dgb-32x32",
        constraint=_StrategyName(),
        doc="Strategy: exploration, whole-body (modular) or deep RL (needs selftouch[rl]).",
    )
    """Registered exploration strategy name (see ``selftouch.exploration.strategy_names()``), or a
    deep-RL preset (``selftouch.rl.method_names()``: ``sac-her``, ``ppo``, ...; needs
    ``selftouch[rl]``), trained for ``n_iterations`` movements and evaluated the same way."""
    inverse_sigma: float | None = param(
        None,
        constraint=Interval(float, 0.0, None, allow_none=True),
        doc="Inverse-model exploration noise (unit: inverse_sigma_unit); None = the strategy's.",
    )
    """Exploration noise of the nearest-neighbour inverse model, in ``inverse_sigma_unit``
    (goal babbling only); None keeps the strategy's (RGB 0.1 x range, DGB 0.05 rad)."""
    inverse_sigma_unit: Literal["rad", "range_ratio"] | None = param(
        None,
        constraint=Options((None, "rad", "range_ratio")),
        doc="Unit of inverse_sigma: 'rad' or 'range_ratio' (x joint range); None = the strategy's.",
    )
    """Unit of ``inverse_sigma``: ``"rad"`` or ``"range_ratio"`` (a fraction of each joint's
    range); None keeps the strategy's."""
    eps: float | None = param(
        None,
        constraint=Interval(float, 0.0, 1.0, allow_none=True),
        doc="Probability of a uniformly random cell/region; None = the strategy's.",
    )
    """Probability of choosing a uniformly random cell (DGB) or region (SAGG-RIAC); None keeps
    the strategy's (0.1, the scripts')."""
    cells: tuple[int, ...] | None = param(
        None,
        constraint=_Cells(),
        doc="Discretized-progress grid, cells per goal axis, e.g. [32, 32]; None = the strategy's.",
    )
    """Discretized-progress grid: cells per goal-space axis; None keeps the strategy's."""
    do_trials: int | None = param(
        None,
        constraint=Interval(int, 1, 1000, allow_none=True),
        doc="CMA-ES evaluations per goal of direct optimization; None = the strategy's.",
    )
    """CMA-ES evaluations per goal of direct optimization (DO strategies); None keeps 10."""
    do_budget: Literal["exact", "scripts"] | None = param(
        None,
        constraint=Options((None, "exact", "scripts")),
        doc="DO budget rule: 'exact' or 'scripts' (cma.fmin + re-execution); None = the strategy's.",
    )
    """DO budget rule: ``"exact"`` (``do_trials`` evaluations) or ``"scripts"`` (the original
    scripts' ``cma.fmin(maxfevals=do_trials)`` plus one re-execution); None keeps the strategy's."""
    do_x0_noise: bool | None = param(
        None,
        constraint=Options((None, False, True)),
        doc="Start DO at a noisy inverse command (the scripts); None = the strategy's.",
    )
    """Start CMA-ES at the inverse model's explore-mode command (as the scripts did); None keeps
    the strategy's."""
    do_memory: Literal["best", "all"] | None = param(
        None,
        constraint=Options((None, "best", "all")),
        doc="What the main model keeps of a DO iteration: 'best' (the paper) or 'all' (the "
        "scripts); None = the strategy's.",
    )
    """What the main model keeps of a DO iteration: ``"best"`` (the paper: the command whose
    observation is closest to the goal) or ``"all"`` (the scripts: every CMA-ES evaluation that
    touched); None keeps the strategy's."""
    bootstrap_until: Literal["touches", "moves"] | None = param(
        None,
        constraint=Options((None, "touches", "moves")),
        doc="Bootstrap stopping rule: 'touches' or 'moves'; None = the strategy's.",
    )
    """Bootstrap stopping rule: ``"touches"`` (the paper: until 10 touches) or ``"moves"`` (the
    scripts: a fixed number of moves); None keeps the strategy's."""
    bootstrap_touches: int | None = param(
        None,
        constraint=Interval(int, 1, 10_000, allow_none=True),
        doc="Touches the bootstrap collects (rule 'touches'); None = the strategy's.",
    )
    """Touches the bootstrap collects under rule ``"touches"``; None keeps 10."""
    bootstrap_moves: int | None = param(
        None,
        constraint=Interval(int, 1, 100_000, allow_none=True),
        doc="Moves the bootstrap makes (rule 'moves'); None = the strategy's.",
    )
    """Moves the bootstrap makes under rule ``"moves"``; None keeps 90."""
    bootstrap_radius: float | None = param(
        None,
        constraint=Interval(float, 0.0, 10.0, closed="right", allow_none=True),
        doc="Bootstrap babbling half-width around home (rad); None = the strategy's.",
    )
    """Half-width (rad) of the bootstrap's babbling around home; None keeps 0.5."""
    n_trials: int = param(10, constraint=Interval(int, 1, MAX_TRIALS), doc="Number of trials.")
    """Number of independent trials."""
    n_iterations: int = param(
        1000,
        constraint=Interval(int, 1, MAX_ITERATIONS),
        doc="Iterations per trial (RL strategies: movements, --budget).",
    )
    """Exploration iterations per trial (bootstrap included; for an RL strategy, its training
    budget in movements on the body); a trial keeps about
    :data:`BYTES_PER_ITERATION` bytes per iteration in memory."""
    eval_every: int = param(
        100, constraint=Interval(int, 1, MAX_ITERATIONS), doc="Evaluate every this many iterations."
    )
    """Evaluate every this many iterations (and always after the last one)."""
    eval_repeats: int = param(
        2,
        constraint=Interval(int, 1, 20),
        doc="Tries per test taxel at each evaluation (each with the body's motor noise).",
    )
    """Tries per test taxel at each evaluation, each with the body's execution noise (2, like the
    original scripts' tries per goal); per target the best try is kept and the exact rate over
    all tries is reported."""
    seed: int = param(0, constraint=Interval(int, 0, None), doc="Root seed of the trials.")
    """Root seed (entropy of ``numpy.random.SeedSequence``) of the trials."""
    grid_size: int = param(
        0,
        constraint=Interval(int, 0, 100),
        doc="Side of the scripts' goal grid over the taxel box (the scripts: 10); 0 = off.",
    )
    """Side of the original scripts' goal grid over the taxel bounding box (the scripts used 10;
    2 x 100 extra movements per checkpoint); 0 (default: the paper's protocol, which reaches the
    test taxels only) turns it off."""
    grid_tries: int = param(2, constraint=Interval(int, 1, 10), doc="Tries per grid goal.")
    """Tries per grid goal (best kept); tries after the first add ``grid_retry_sigma`` noise."""
    grid_retry_sigma: float = param(
        0.0,
        constraint=Interval(float, 0.0, None),
        doc="Extra std (rad) of command noise on the 2nd and later grid tries (0: body noise only).",
    )
    """Extra std (rad) of Gaussian noise on the command of the second and later grid tries; 0:
    the tries differ only by the body's execution noise, as in the original (Gazebo varied)."""

    body = Forward[Body]("task")
    hand = Forward[Hand]("task")
    part = Forward[Part]("task")
    neck = Forward[bool]("task")
    resolution = Forward[Resolution]("task")
    mode = Forward[Mode]("task")
    collisions = Forward[Collisions]("task")
    motor_noise = Forward[float]("task")
    start_jitter = Forward[float]("task")
    projection = Forward[Projection | None]("task")
    metric = Forward[Metric]("task")
    goal_padding = Forward[float]("task")

    def __init__(self, **values: Any) -> None:
        """Build from field values; the task's fields may be given flat (``hand="left"``)."""
        flat_init(self, values)
        self.__post_init__()

    def __post_init__(self) -> None:
        if isinstance(self.cells, list):
            object.__setattr__(self, "cells", tuple(self.cells))
        try:
            validate_fields(self)
        except ParameterError as error:
            n = self.n_iterations
            about = str(error).startswith("The 'n_iterations' parameter")
            if about and isinstance(n, int) and not isinstance(n, bool) and n > MAX_ITERATIONS:
                need = n * BYTES_PER_ITERATION / 2**30
                raise ParameterError(
                    f"{error} A trial keeps about {BYTES_PER_ITERATION} bytes per iteration: "
                    f"{n} iterations would need {need:,.0f} GiB per trial."
                ) from None
            raise
        for f in dataclasses.fields(self):
            constraint = f.metadata["constraint"]
            value = getattr(self, f.name)
            if isinstance(constraint, Interval) and constraint.kind is float and value is not None:
                object.__setattr__(self, f.name, float(value))
        modular = strategies.get(self.strategy).kind == "modular"
        if (self.task.part == WHOLE_BODY) != modular:
            single = strategies.names("single-part") + strategies.names("rl")
            allowed = list(strategies.names("modular") if self.task.part == WHOLE_BODY else single)
            raise ParameterError(
                f"The 'strategy' parameter of ExperimentConfig must be one of {allowed} for part "
                f"{self.task.part!r}. Got {self.strategy!r} instead."
            )
        if self.rl:
            self._check_rl()
        if self.task.part == WHOLE_BODY and self.overrides:
            name = next(iter(self.overrides))
            raise ParameterError(
                f"The {name!r} parameter of ExperimentConfig must be None for whole-body "
                f"experiments (the modular strategy fixes its modules' parameters). Got "
                f"{getattr(self, name)!r} instead."
            )
        if self.eval_every > self.n_iterations:
            raise ParameterError(
                f"The 'eval_every' parameter of ExperimentConfig must be at most n_iterations "
                f"({self.n_iterations}). Got {self.eval_every!r} instead."
            )
        checkpoints = -(-self.n_iterations // self.eval_every)
        if checkpoints > MAX_CHECKPOINTS:
            raise ParameterError(
                f"The 'eval_every' parameter of ExperimentConfig must be at least "
                f"{-(-self.n_iterations // MAX_CHECKPOINTS)} for n_iterations "
                f"{self.n_iterations} (at most {MAX_CHECKPOINTS} evaluation checkpoints). Got "
                f"{self.eval_every!r} instead ({checkpoints} checkpoints)."
            )
        resolve_strategy(self)  # raises if an override does not apply to the strategy

    def _check_rl(self) -> None:
        """An RL strategy: the Nao, one part, no goal-babbling overrides, no goal grid."""
        if self.task.body != "nao":
            raise ParameterError(
                f"The 'body' parameter of ExperimentConfig must be 'nao' for the RL strategy "
                f"{self.strategy!r} (its preset was set and measured on the Nao). Got {self.task.body!r} instead."
            )
        if self.overrides:
            name = next(iter(self.overrides))
            raise ParameterError(
                f"The {name!r} parameter of ExperimentConfig must be None for the RL strategy "
                f"{self.strategy!r} (its preset fixes its parameters). Got "
                f"{getattr(self, name)!r} instead."
            )
        if self.grid_size != 0:
            raise ParameterError(
                f"The 'grid_size' parameter of ExperimentConfig must be 0 for the RL strategy "
                f"{self.strategy!r} (the goal grid is evaluated for goal babbling only). Got "
                f"{self.grid_size!r} instead."
            )

    @property
    def rl(self) -> bool:
        """Whether the strategy is a deep-RL preset (``selftouch.rl``: trained, not explored)."""
        return strategies.get(self.strategy).kind == "rl"

    @property
    def overrides(self) -> dict[str, Any]:
        """The strategy overrides that are set (field -> value)."""
        return {k: getattr(self, k) for k in STRATEGY_OVERRIDES if getattr(self, k) is not None}

    @property
    def strategy_config(self) -> Any:
        """The fully resolved :class:`~selftouch.exploration.StrategyConfig` (overrides applied)."""
        return resolve_strategy(self)

    @property
    def task_name(self) -> str:
        """The body task, e.g. ``right-torso-low`` (``toy-low`` for the toy body)."""
        return self.task.name

    @property
    def whole_body(self) -> bool:
        """Whether this is a whole-body (modular) experiment."""
        return self.task.whole_body

    @property
    def variant(self) -> str:
        """What differs from the strategy preset and the default body, e.g. ``@sigma0.05rad``."""
        return "".join(f"@{tag}" for tag in variant_tags(self))

    @property
    def name(self) -> str:
        """The experiment name used for its results directory (label, or task, strategy, variant)."""
        if self.label is not None:
            return self.label
        return _joined_name(f"{self.task_name}__{self.strategy}", variant_tags(self))

    @property
    def checkpoints(self) -> tuple[int, ...]:
        """Iterations after which the agent is evaluated: every ``eval_every``, and the last one."""
        points = list(range(self.eval_every, self.n_iterations + 1, self.eval_every))
        if not points or points[-1] != self.n_iterations:
            points.append(self.n_iterations)
        return tuple(points)

    def to_dict(self) -> dict[str, Any]:
        """Plain data of this config."""
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, where: str = "") -> ExperimentConfig:
        """Build from plain data; unknown names raise with a close-match suggestion."""
        return from_dict(cls, data, where=where)

    @property
    def hash(self) -> str:
        """Stable sha256 (hex) of everything that changes a result (``variants.config_hash``)."""
        return config_hash(self)
