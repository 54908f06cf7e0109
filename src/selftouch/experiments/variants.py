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
from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

from selftouch.experiments import strategies
from selftouch.robot.nao import DEFAULT_MOTOR_NOISE
from selftouch.validation import to_dict

__all__ = [
    "Experiment",
    "resolve_strategy",
    "variant_tags",
    "task_version",
    "hashed_data",
    "config_hash",
]

#: The pseudo-part of whole-body experiments (``ExperimentConfig.part``).
_WHOLE_BODY = "whole-body"


class Experiment(Protocol):
    """What the names and the hash read of an experiment config (``ExperimentConfig``)."""

    @property
    def strategy(self) -> str:
        """The registered strategy name."""

    @property
    def overrides(self) -> Mapping[str, Any]:
        """The strategy overrides that are set (field -> value)."""

    @property
    def body(self) -> str:
        """The body (``nao``, ``toy``)."""

    @property
    def part(self) -> str:
        """The target part, or ``whole-body``."""

    @property
    def neck(self) -> bool:
        """Whole-body: whether the hands command the neck."""

    @property
    def collisions(self) -> str:
        """The collision rule."""

    @property
    def motor_noise(self) -> float:
        """Std (rad) of the execution noise."""

    @property
    def start_jitter(self) -> float:
        """Std (rad) of the start-posture jitter."""


@runtime_checkable
class Study(Protocol):
    """What a study's hash reads (``StudyConfig``)."""

    @property
    def name(self) -> str:
        """The study name."""

    @property
    def experiments(self) -> tuple[Any, ...]:
        """Its experiment configs."""


def _number(value: float) -> str:
    """A compact number for names: 0.05 -> '0.05', 1.0 -> '1', 1e6 -> '1e06' (no '+')."""
    return f"{value:g}".replace("e+", "e")


#: Name tags of the strategy overrides, in their fixed order: field -> tag of its value.
_OVERRIDE_TAGS: tuple[tuple[str, Any], ...] = (
    ("eps", lambda v: f"eps{_number(v)}"),
    ("cells", lambda v: "cells" + "x".join(str(c) for c in v)),
    ("do_trials", lambda v: f"do{v}"),
    ("do_budget", lambda v: f"budget-{v}"),
    ("do_x0_noise", lambda v: "x0noise" if v else "x0exact"),
    ("do_memory", lambda v: f"domem-{v}"),
    ("bootstrap_until", lambda v: f"boot-{v}"),
    ("bootstrap_touches", lambda v: f"boot{v}t"),
    ("bootstrap_moves", lambda v: f"boot{v}m"),
    ("bootstrap_radius", lambda v: f"boot{_number(v)}rad"),
)


def variant_tags(config: Experiment) -> list[str]:
    """Name tags of the non-default strategy overrides and body options, in a fixed order."""
    tags: list[str] = []
    overrides = config.overrides
    if "inverse_sigma" in overrides or "inverse_sigma_unit" in overrides:
        inverse = resolve_strategy(config).inverse
        unit = {"rad": "rad", "range_ratio": "range"}[inverse.sigma_unit]
        tags.append(f"sigma{_number(inverse.sigma)}{unit}")
    tags += [tag(overrides[name]) for name, tag in _OVERRIDE_TAGS if name in overrides]
    if config.part == _WHOLE_BODY and not config.neck:
        tags.append("noneck")
    if config.body in ("nao", "icub") and config.collisions != "hand":
        tags.append(f"collisions-{config.collisions}")
    if config.motor_noise != DEFAULT_MOTOR_NOISE:
        tags.append(f"motor{_number(config.motor_noise)}")
    if config.start_jitter != 0.0:
        tags.append(f"jitter{_number(config.start_jitter)}")
    return tags


def resolve_strategy(config: Experiment) -> Any:
    """The experiment's strategy config: the registered preset with the config's overrides applied.

    Raises:
        ParameterError: an override that the strategy has no use for (e.g. ``eps`` with RGB).
    """
    return strategies.resolve(config.strategy, config.overrides)


def task_version(body: str, part: str = "torso") -> str:
    """The behaviour version of a body's task (saved with results, part of the config hash)."""
    if body == "toy" and part == _WHOLE_BODY:
        from selftouch.simulation.toy_modules import TOY_MODULES_VERSION

        return f"toy-modules-{TOY_MODULES_VERSION}"
    if body == "toy":
        from selftouch.simulation.toy import TOY_VERSION

        return f"toy-{TOY_VERSION}"
    if part == _WHOLE_BODY:
        from selftouch.simulation.whole_body import WHOLE_BODY_VERSION

        return WHOLE_BODY_VERSION
    if body == "icub":  # the iCub model and the installed icub-models (IcubModelsMissing if absent)
        from selftouch.robot.icub import DEFAULT_MODEL, icub_models_version
        from selftouch.simulation.icub_task import ICUB_TASK_REVISION

        return f"icub:{DEFAULT_MODEL}@icub-models-{icub_models_version()}/{ICUB_TASK_REVISION}"
    from selftouch.simulation.task import TASK_VERSION

    return TASK_VERSION


def hashed_data(config: Experiment) -> dict[str, Any]:
    """Everything that changes a result: the config, the resolved strategy, the task version."""
    return {
        "config": to_dict(config),
        "strategy": to_dict(resolve_strategy(config)),
        "task_version": task_version(config.body, config.part),
    }


def _digest(data: Any) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def config_hash(config: Experiment | Study) -> str:
    """Stable sha256 (hex) of everything that changes a result (see :func:`hashed_data`).

    A study's hash covers its name and its experiments' hashes.
    """
    if isinstance(config, Study):
        experiments = [config_hash(e) for e in config.experiments]
        return _digest({"name": config.name, "experiments": experiments})
    return _digest(hashed_data(config))
