"""Named exploration strategies: plain configs (names and numbers only) and the paper's presets.

A strategy is a :class:`StrategyConfig`: an interest model, the inverse model's exploration noise,
optional direct optimization and the bootstrap. Presets live in one table, :data:`PRESETS`; adding
a strategy means adding one entry there. Vary a preset with :func:`dataclasses.replace`::

    cfg = dataclasses.replace(get_strategy("dgb-32x32"),
                              interest=DiscretizedProgressConfig(cells=(20, 20), eps=0.3))

Defaults are the original scripts' parameters (PROTOCOL sec. 4). ``dgb-do`` is DO on top of
``dgb-32x32`` (the PROTOCOL does not say which grid the scripts' DGB + DO used). The paper's DO
presets (``rgb-do``, ``dgb-do``) keep only each iteration's best command in the main model (the
paper's reading); the ``-scripts`` presets keep every evaluation (what the scripts did).
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from selftouch.validation import (
    Anything,
    Constraint,
    ParameterError,
    from_dict,
    to_dict,
    validate_fields,
)

from .bootstrap import BootstrapConfig
from .discretized_progress import DiscretizedProgressConfig
from .interest import RandomGoalConfig, RandomMotorConfig
from .interest_models import InterestConfig
from .optimization import DirectOptimizationConfig
from .sagg_riac import SaggRiacConfig
from .sensorimotor import NearestNeighborInverseConfig

__all__ = [
    "StrategyConfig",
    "PRESETS",
    "get_strategy",
    "strategy_names",
    "strategy_to_dict",
    "strategy_from_dict",
    "INTEREST_CONFIGS",
]

INTEREST_CONFIGS: dict[str, type] = {
    "random_motor": RandomMotorConfig,
    "random_goal": RandomGoalConfig,
    "discretized_progress": DiscretizedProgressConfig,
    "sagg_riac": SaggRiacConfig,
}
"""Interest-model configs by their ``kind`` tag."""


@dataclass(frozen=True)
class _Text(Constraint):
    """A string (non-empty unless ``allow_empty``)."""

    allow_empty: bool = False

    def check(self, value: Any) -> bool:
        return isinstance(value, str) and (self.allow_empty or bool(value.strip()))

    def describe(self) -> str:
        return "a string" if self.allow_empty else "a non-empty string"


def _field(
    *,
    constraint: Constraint,
    doc: str,
    default: Any = dataclasses.MISSING,
    factory: Any = dataclasses.MISSING,
) -> Any:
    metadata = {"constraint": constraint, "doc": doc}
    if factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=factory, metadata=metadata)
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


@dataclass(frozen=True, kw_only=True)
class StrategyConfig:
    """One exploration strategy."""

    name: str = _field(constraint=_Text(), doc="strategy name")
    """Name under which results are saved (the preset's name, e.g. ``"dgb-32x32"``)."""

    interest: InterestConfig = _field(
        constraint=Anything(tuple(INTEREST_CONFIGS.values())), doc="interest model"
    )
    """What to try next: :class:`RandomMotorConfig` (motor babbling), :class:`RandomGoalConfig`,
    :class:`DiscretizedProgressConfig` or :class:`SaggRiacConfig` (goal babbling)."""

    inverse: NearestNeighborInverseConfig = _field(
        constraint=Anything(NearestNeighborInverseConfig),
        doc="inverse-model noise",
        factory=NearestNeighborInverseConfig,
    )
    """Exploration noise of the nearest-neighbour inverse model (goal babbling without DO)."""

    direct_optimization: DirectOptimizationConfig | None = _field(
        constraint=Anything(DirectOptimizationConfig, allow_none=True),
        doc="direct optimization",
        default=None,
    )
    """CMA-ES direct optimization per goal (``None``: off). Needs a goal-babbling interest model."""

    bootstrap: BootstrapConfig | None = _field(
        constraint=Anything(BootstrapConfig, allow_none=True), doc="bootstrap", default=None
    )
    """Motor babbling around home before exploring; required by goal babbling (``None``: none)."""

    description: str = _field(constraint=_Text(allow_empty=True), doc="free text", default="")
    """One line for humans (the paper's label)."""

    def __post_init__(self) -> None:
        validate_fields(self)
        goal_babbling = not isinstance(self.interest, RandomMotorConfig)
        if self.direct_optimization is not None and not goal_babbling:
            raise ParameterError(
                "The 'direct_optimization' parameter of StrategyConfig must be None with a "
                "RandomMotorConfig interest model (DO optimizes goals). Got "
                f"{self.direct_optimization!r} instead."
            )
        if goal_babbling and self.bootstrap is None:
            raise ParameterError(
                "The 'bootstrap' parameter of StrategyConfig must be a BootstrapConfig for goal "
                "babbling (the inverse model needs a first touch). Got None instead."
            )

    @property
    def goal_babbling(self) -> bool:
        """Whether the interest model proposes goals (not commands)."""
        return not isinstance(self.interest, RandomMotorConfig)


_DGB_NOISE = NearestNeighborInverseConfig(sigma=0.05, sigma_unit="rad")
_RGB_NOISE = NearestNeighborInverseConfig(sigma=0.1, sigma_unit="range_ratio")


def _presets() -> dict[str, StrategyConfig]:
    rgb = StrategyConfig(
        name="rgb",
        interest=RandomGoalConfig(),
        inverse=_RGB_NOISE,
        bootstrap=BootstrapConfig(),
        description="RGB: random goal babbling, NN inverse + N(0, (0.1 x joint range)^2)",
    )
    dgb15 = StrategyConfig(
        name="dgb-15x15",
        interest=DiscretizedProgressConfig(cells=(15, 15), eps=0.1),
        inverse=_DGB_NOISE,
        bootstrap=BootstrapConfig(),
        description="DGB 15x15: discretized progress, eps 0.1, NN inverse + N(0, 0.05^2) rad",
    )
    dgb32 = dataclasses.replace(
        dgb15,
        name="dgb-32x32",
        interest=DiscretizedProgressConfig(cells=(32, 32), eps=0.1),
        description="DGB 32x32: discretized progress, eps 0.1, NN inverse + N(0, 0.05^2) rad",
    )
    table = [
        StrategyConfig(
            name="rmb",
            interest=RandomMotorConfig(mode="uniform"),
            description="RMB: random motor babbling, uniform over the action space (the paper)",
        ),
        StrategyConfig(
            name="rmb-home",
            interest=RandomMotorConfig(mode="home", radius=0.5),
            description="RMB around home, +- 0.5 rad (the original scripts)",
        ),
        rgb,
        dgb15,
        dgb32,
        dataclasses.replace(
            rgb,
            name="rgb-do",
            direct_optimization=DirectOptimizationConfig(memory="best"),
            description="RGB + DO: CMA-ES, 10 trials on the body per goal, the best one kept",
        ),
        dataclasses.replace(
            dgb32,
            name="dgb-do",
            direct_optimization=DirectOptimizationConfig(memory="best"),
            description="DGB 32x32 + DO: CMA-ES, 10 trials on the body per goal, the best one kept",
        ),
        dataclasses.replace(
            rgb,
            name="rgb-do-scripts",
            direct_optimization=DirectOptimizationConfig(
                budget="scripts", x0_noise=True, memory="all"
            ),
            description="RGB + DO as the original scripts ran it: cma.fmin(maxfevals=10) "
            "(17 evaluations at 5 joints) + one re-execution, x0 with exploration noise, every "
            "evaluation kept",
        ),
        dataclasses.replace(
            dgb32,
            name="dgb-do-scripts",
            direct_optimization=DirectOptimizationConfig(
                budget="scripts", x0_noise=True, memory="all"
            ),
            description="DGB 32x32 + DO as the original scripts ran it: cma.fmin(maxfevals=10) "
            "(17 evaluations at 5 joints) + one re-execution, x0 with exploration noise, every "
            "evaluation kept",
        ),
        StrategyConfig(
            name="sagg-riac",
            interest=SaggRiacConfig(),
            inverse=_DGB_NOISE,
            bootstrap=BootstrapConfig(),
            description="SAGG-RIAC interest tree (20 points per region, window 10)",
        ),
    ]
    return {cfg.name: cfg for cfg in table}


PRESETS: Mapping[str, StrategyConfig] = _presets()
"""The named strategies (the one place to add a new one)."""


def strategy_names() -> tuple[str, ...]:
    """Names of the preset strategies."""
    return tuple(PRESETS)


def get_strategy(name: str) -> StrategyConfig:
    """The preset strategy called ``name``.

    Raises:
        ParameterError: unknown name (the message lists the presets and suggests a close match).
    """
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        close = difflib.get_close_matches(str(name), list(PRESETS), n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise ParameterError(
            f"Unknown strategy {name!r}.{hint} Available strategies: {', '.join(PRESETS)}."
        ) from None


def _drop_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    return value


def strategy_to_dict(config: StrategyConfig, *, drop_none: bool = False) -> dict[str, Any]:
    """Plain nested data (dicts, lists, numbers, strings, ``None``) of a strategy.

    The interest model is tagged by its ``kind``. With ``drop_none`` the ``None`` entries are left
    out (TOML has no null); every field that may be ``None`` defaults to ``None``, so
    :func:`strategy_from_dict` still round-trips exactly.
    """
    data = to_dict(config)
    return _drop_none(data) if drop_none else data


def strategy_from_dict(data: Mapping[str, Any]) -> StrategyConfig:
    """Build a strategy from :func:`strategy_to_dict` output (exact round trip).

    Raises:
        ParameterError: unknown parameter names, an unknown interest ``kind`` or a bad value.
    """
    if not isinstance(data, Mapping):
        raise ParameterError(
            f"A strategy must be a table of parameters; got {type(data).__name__}."
        )
    values = dict(data)
    interest = values.get("interest")
    if isinstance(interest, Mapping):
        kind = interest.get("kind")
        cls = INTEREST_CONFIGS.get(kind) if isinstance(kind, str) else None
        if cls is None:
            close = difflib.get_close_matches(str(kind), list(INTEREST_CONFIGS), n=1)
            hint = f" Did you mean {close[0]!r}?" if close else ""
            raise ParameterError(
                f"The 'kind' of the interest model must be one of {list(INTEREST_CONFIGS)}. "
                f"Got {kind!r} instead.{hint}"
            )
        values["interest"] = from_dict(cls, interest, where="interest")
    return from_dict(StrategyConfig, values)
