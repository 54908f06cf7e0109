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

import hashlib
import json
from typing import TYPE_CHECKING, Any

from selftouch.experiments import strategies
from selftouch.experiments.config import WHOLE_BODY, ExperimentConfig
from selftouch.robot.nao import DEFAULT_MOTOR_NOISE
from selftouch.validation import to_dict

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
    if config.body == "nao" and config.collisions != "hand":
        tags.append(f"collisions-{config.collisions}")
    if config.motor_noise != DEFAULT_MOTOR_NOISE:
        tags.append(f"motor{_number(config.motor_noise)}")
    if config.start_jitter != 0.0:
        tags.append(f"jitter{_number(config.start_jitter)}")
    return tags


def resolve_strategy(config: ExperimentConfig) -> Any:
    """The experiment's strategy config: the registered preset with the config's overrides applied.

    Raises:
        ParameterError: an override that the strategy has no use for (e.g. ``eps`` with RGB).
    """
    return strategies.resolve(config.strategy, config.overrides)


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
