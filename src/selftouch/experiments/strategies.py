"""The one strategy registry: every name an experiment's ``strategy`` may take, with its kind.

:data:`STRATEGIES` maps each name to a :class:`Strategy`: its kind (``"single-part"``: goal or
motor babbling on one skin part, ``selftouch.exploration.PRESETS``; ``"modular"``: whole-body
module choice, ``selftouch.exploration.modular``; ``"rl"``: a deep-RL preset, ``selftouch.rl``), its
validated frozen preset config, and the experiment-config overrides it accepts
(:data:`STRATEGY_OVERRIDES`; single-part goal babbling only). :func:`resolve` applies them; an
override the strategy has no use for is refused with a one-line error.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Literal

from selftouch.exploration import PRESETS, DiscretizedProgressConfig, StrategyConfig
from selftouch.exploration.modular import ModularStrategyConfig, get_modular_strategy
from selftouch.exploration.modular import modular_strategy_names as _modular_names
from selftouch.rl.methods import METHODS, RLMethod
from selftouch.validation import ParameterError, _suggest

__all__ = [
    "Strategy",
    "StrategyKind",
    "STRATEGIES",
    "STRATEGY_OVERRIDES",
    "KINDS",
    "get",
    "names",
    "resolve",
    "rl_method",
    "modular",
]

StrategyKind = Literal["single-part", "modular", "rl"]
#: The kinds of strategy, in the order their names are listed.
KINDS: tuple[StrategyKind, ...] = ("single-part", "modular", "rl")

#: ExperimentConfig fields that change a single-part strategy's parameters (None: the preset's).
STRATEGY_OVERRIDES = (
    "inverse_sigma",
    "inverse_sigma_unit",
    "eps",
    "cells",
    "do_trials",
    "do_budget",
    "do_x0_noise",
    "do_memory",
    "bootstrap_until",
    "bootstrap_touches",
    "bootstrap_moves",
    "bootstrap_radius",
)


@dataclass(frozen=True)
class Strategy:
    """A registered strategy: its name, its kind and its validated preset config."""

    name: str
    kind: StrategyKind
    preset: StrategyConfig | ModularStrategyConfig | RLMethod

    def resolve(self, overrides: Mapping[str, Any]) -> Any:
        """The preset with ``overrides`` (ExperimentConfig field -> value, the set ones) applied.

        Raises:
            ParameterError: an override this strategy has no use for (e.g. ``eps`` with RGB).
        """
        if self.kind == "single-part":
            assert isinstance(self.preset, StrategyConfig)
            return _single_part(self.preset, overrides)
        if overrides:
            field = next(iter(overrides))
            raise ParameterError(
                f"The {field!r} parameter of ExperimentConfig must be None for the {self.kind} "
                f"strategy {self.name!r} (its preset fixes its parameters). Got "
                f"{overrides[field]!r} instead."
            )
        return self.preset


def _table() -> Mapping[str, Strategy]:
    """Every registered strategy, single-part first, then modular, then RL."""
    table: dict[str, Strategy] = {}
    entries: list[tuple[StrategyKind, Mapping[str, Any]]] = [
        ("single-part", PRESETS),
        ("modular", {name: get_modular_strategy(name) for name in _modular_names()}),
        ("rl", METHODS),
    ]
    for kind, presets in entries:
        for name, preset in presets.items():
            if name in table:
                raise RuntimeError(f"Strategy {name!r} is registered twice.")
            table[name] = Strategy(name=name, kind=kind, preset=preset)
    return MappingProxyType(table)


STRATEGIES: Mapping[str, Strategy] = _table()
"""Every strategy an experiment may name (read-only)."""


def names(kind: StrategyKind | None = None) -> tuple[str, ...]:
    """The registered names, of one kind or (None) of all kinds."""
    return tuple(name for name, s in STRATEGIES.items() if kind is None or s.kind == kind)


def get(name: str) -> Strategy:
    """The registered strategy ``name``; ParameterError (with a close match) for another name."""
    try:
        return STRATEGIES[name]
    except (KeyError, TypeError):
        raise ParameterError(
            f"Unknown strategy {name!r}.{_suggest(str(name), list(STRATEGIES))} Available "
            f"strategies: {', '.join(STRATEGIES)}."
        ) from None


def rl_method(name: str) -> RLMethod:
    """The deep-RL preset ``name`` (ParameterError for a strategy of another kind)."""
    preset = _of_kind(name, "rl").preset
    assert isinstance(preset, RLMethod)
    return preset


def modular(name: str) -> ModularStrategyConfig:
    """The modular (whole-body) strategy ``name`` (ParameterError for another kind)."""
    preset = _of_kind(name, "modular").preset
    assert isinstance(preset, ModularStrategyConfig)
    return preset


def _of_kind(name: str, kind: StrategyKind) -> Strategy:
    strategy = get(name)
    if strategy.kind != kind:
        raise ParameterError(
            f"Strategy {name!r} is a {strategy.kind} strategy, not a {kind} one; {kind} "
            f"strategies: {list(names(kind))}."
        )
    return strategy


def resolve(name: str, overrides: Mapping[str, Any]) -> Any:
    """The config of strategy ``name`` with the experiment's ``overrides`` applied."""
    return get(name).resolve(overrides)


def _refuse(name: str, field: str, value: Any, needs: str) -> ParameterError:
    return ParameterError(
        f"The {field!r} parameter of ExperimentConfig applies only to strategies with "
        f"{needs}; strategy {name!r} has none. Got {value!r}."
    )


#: (StrategyConfig attribute, override prefix, what it needs, its fields) of the nested parts.
_NESTED = (
    (
        "direct_optimization",
        "do_",
        "direct optimization (DO)",
        ("trials", "budget", "x0_noise", "memory"),
    ),
    (
        "bootstrap",
        "bootstrap_",
        "a bootstrap (goal babbling)",
        ("until", "touches", "moves", "radius"),
    ),
)


def _single_part(base: StrategyConfig, overrides: Mapping[str, Any]) -> StrategyConfig:
    """A single-part preset with the overrides applied (see :data:`STRATEGY_OVERRIDES`)."""
    given = {k: v for k, v in overrides.items() if v is not None}
    changes: dict[str, Any] = {}
    sigma, unit = given.get("inverse_sigma"), given.get("inverse_sigma_unit")
    if sigma is not None or unit is not None:
        if not base.goal_babbling:
            field = "inverse_sigma" if sigma is not None else "inverse_sigma_unit"
            raise _refuse(base.name, field, given[field], "an inverse model (goal babbling)")
        inverse = base.inverse
        changes["inverse"] = dataclasses.replace(
            inverse,
            sigma=inverse.sigma if sigma is None else sigma,
            sigma_unit=inverse.sigma_unit if unit is None else unit,
        )
    interest: Any = base.interest
    if "eps" in given:
        if not hasattr(interest, "eps"):
            raise _refuse(
                base.name, "eps", given["eps"], "a random-cell probability (DGB, SAGG-RIAC)"
            )
        interest = dataclasses.replace(interest, eps=given["eps"])
    if "cells" in given:
        if not isinstance(interest, DiscretizedProgressConfig):
            raise _refuse(base.name, "cells", given["cells"], "a discretized-progress grid (DGB)")
        interest = dataclasses.replace(interest, cells=tuple(given["cells"]))
    if interest is not base.interest:
        changes["interest"] = interest
    for attribute, prefix, needs, fields in _NESTED:
        values = {f: given[prefix + f] for f in fields if prefix + f in given}
        if not values:
            continue
        part = getattr(base, attribute)
        if part is None:
            first = next(iter(values))
            raise _refuse(base.name, prefix + first, values[first], needs)
        changes[attribute] = dataclasses.replace(part, **values)
    return dataclasses.replace(base, **changes) if changes else base
