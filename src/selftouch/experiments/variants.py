"""What an experiment config means beyond its fields: its strategy, name, task version and hash.

- :func:`resolve_strategy`: the strategy preset with the config's overrides applied (an override the
  strategy has no use for is refused);
- :func:`variant_tags`: the name tags of what differs from the preset and the default body
  (``right-torso-low__rgb@sigma0.05rad@motor0.02``);
- :func:`hashed_data` / :func:`config_hash`: the sha256 of the canonical JSON of everything that
  changes a result (the config's fields, the fully resolved strategy, the task version), so the
  same config has the same hash on every machine and editing a strategy parameter changes it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from typing import TYPE_CHECKING, Any

from selftouch.experiments.config import WHOLE_BODY, ExperimentConfig, _modular_names
from selftouch.robot.nao import DEFAULT_MOTOR_NOISE
from selftouch.validation import ParameterError, to_dict

if TYPE_CHECKING:
    from selftouch.experiments.study import StudyConfig

__all__ = ["resolve_strategy", "variant_tags", "task_version", "hashed_data", "config_hash"]


def _number(value: float) -> str:
    """A compact number for names: 0.05 -> '0.05', 1.0 -> '1', 1e6 -> '1e06' (no '+')."""
    return f"{value:g}".replace("e+", "e")


def variant_tags(config: ExperimentConfig) -> list[str]:
    """Name tags of the non-default strategy overrides and body options, in a fixed order."""
    tags: list[str] = []
    if config.inverse_sigma is not None or config.inverse_sigma_unit is not None:
        inverse = resolve_strategy(config).inverse
        unit = {"rad": "rad", "range_ratio": "range"}[inverse.sigma_unit]
        tags.append(f"sigma{_number(inverse.sigma)}{unit}")
    if config.eps is not None:
        tags.append(f"eps{_number(config.eps)}")
    if config.cells is not None:
        tags.append("cells" + "x".join(str(c) for c in config.cells))
    if config.do_trials is not None:
        tags.append(f"do{config.do_trials}")
    if config.do_budget is not None:
        tags.append(f"budget-{config.do_budget}")
    if config.do_x0_noise is not None:
        tags.append("x0noise" if config.do_x0_noise else "x0exact")
    if config.do_memory is not None:
        tags.append(f"domem-{config.do_memory}")
    if config.bootstrap_until is not None:
        tags.append(f"boot-{config.bootstrap_until}")
    if config.bootstrap_touches is not None:
        tags.append(f"boot{config.bootstrap_touches}t")
    if config.bootstrap_moves is not None:
        tags.append(f"boot{config.bootstrap_moves}m")
    if config.bootstrap_radius is not None:
        tags.append(f"boot{_number(config.bootstrap_radius)}rad")
    if config.part == WHOLE_BODY and not config.neck:
        tags.append("noneck")
    if config.body in ("nao", "icub") and config.collisions != "hand":
        tags.append(f"collisions-{config.collisions}")
    if config.motor_noise != DEFAULT_MOTOR_NOISE:
        tags.append(f"motor{_number(config.motor_noise)}")
    if config.start_jitter != 0.0:
        tags.append(f"jitter{_number(config.start_jitter)}")
    return tags


def resolve_strategy(config: ExperimentConfig) -> Any:
    """The experiment's :class:`~selftouch.exploration.StrategyConfig`: the preset + overrides.

    Raises:
        ParameterError: an override that the strategy has no use for (e.g. ``eps`` with RGB).
    """
    from selftouch.exploration import (
        DiscretizedProgressConfig,
        get_strategy,
    )

    if config.strategy in _modular_names():
        from selftouch.exploration.modular_configs import get_modular_strategy

        return get_modular_strategy(config.strategy)
    if config.rl:
        from selftouch.rl.methods import get_method

        return get_method(config.strategy)
    base = get_strategy(config.strategy)

    def refuse(field: str, needs: str) -> ParameterError:
        return ParameterError(
            f"The {field!r} parameter of ExperimentConfig applies only to strategies with "
            f"{needs}; strategy {config.strategy!r} has none. Got {getattr(config, field)!r}."
        )

    changes: dict[str, Any] = {}
    if config.inverse_sigma is not None or config.inverse_sigma_unit is not None:
        if not base.goal_babbling:
            field = "inverse_sigma" if config.inverse_sigma is not None else "inverse_sigma_unit"
            raise refuse(field, "an inverse model (goal babbling)")
        inverse = base.inverse
        sigma = inverse.sigma if config.inverse_sigma is None else config.inverse_sigma
        unit = (
            inverse.sigma_unit if config.inverse_sigma_unit is None else config.inverse_sigma_unit
        )
        changes["inverse"] = dataclasses.replace(inverse, sigma=sigma, sigma_unit=unit)
    interest: Any = base.interest
    if config.eps is not None:
        if not hasattr(interest, "eps"):
            raise refuse("eps", "a random-cell probability (DGB, SAGG-RIAC)")
        interest = dataclasses.replace(interest, eps=config.eps)
    if config.cells is not None:
        if not isinstance(interest, DiscretizedProgressConfig):
            raise refuse("cells", "a discretized-progress grid (DGB)")
        interest = dataclasses.replace(interest, cells=tuple(config.cells))
    if interest is not base.interest:
        changes["interest"] = interest
    for attribute, prefix, needs, values in (
        (
            "direct_optimization",
            "do_",
            "direct optimization (DO)",
            {
                "trials": config.do_trials,
                "budget": config.do_budget,
                "x0_noise": config.do_x0_noise,
                "memory": config.do_memory,
            },
        ),
        (
            "bootstrap",
            "bootstrap_",
            "a bootstrap (goal babbling)",
            {
                "until": config.bootstrap_until,
                "touches": config.bootstrap_touches,
                "moves": config.bootstrap_moves,
                "radius": config.bootstrap_radius,
            },
        ),
    ):
        given = {k: v for k, v in values.items() if v is not None}
        if not given:
            continue
        part = getattr(base, attribute)
        if part is None:
            raise refuse(prefix + next(iter(given)), needs)
        changes[attribute] = dataclasses.replace(part, **given)
    return dataclasses.replace(base, **changes) if changes else base


def task_version(body: str, part: str = "torso") -> str:
    """The behaviour version of a body's task (saved with results, part of the config hash)."""
    if body == "toy" and part == WHOLE_BODY:
        from selftouch.simulation.toy_modules import TOY_MODULES_VERSION

        return f"toy-modules-{TOY_MODULES_VERSION}"
    if body == "toy":
        from selftouch.simulation.toy import TOY_VERSION

        return f"toy-{TOY_VERSION}"
    if part == WHOLE_BODY:
        from selftouch.simulation.whole_body import WHOLE_BODY_VERSION

        return WHOLE_BODY_VERSION
    if body == "icub":  # the iCub model and the installed icub-models (IcubModelsMissing if absent)
        from selftouch.robot.icub import DEFAULT_MODEL, icub_models_version
        from selftouch.simulation.icub_task import ICUB_TASK_REVISION

        return f"icub:{DEFAULT_MODEL}@icub-models-{icub_models_version()}/{ICUB_TASK_REVISION}"
    from selftouch.simulation.task import TASK_VERSION

    return TASK_VERSION


def hashed_data(config: ExperimentConfig) -> dict[str, Any]:
    """Everything that changes a result: the config, the resolved strategy, the task version."""
    return {
        "config": to_dict(config),
        "strategy": to_dict(resolve_strategy(config)),
        "task_version": task_version(config.body, config.part),
    }


def _digest(data: Any) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def config_hash(config: ExperimentConfig | StudyConfig) -> str:
    """Stable sha256 (hex) of everything that changes a result (see :func:`hashed_data`).

    A study's hash covers its name and its experiments' hashes.
    """
    if not isinstance(config, ExperimentConfig):
        return _digest(
            {"name": config.name, "experiments": [config_hash(e) for e in config.experiments]}
        )
    return _digest(hashed_data(config))
