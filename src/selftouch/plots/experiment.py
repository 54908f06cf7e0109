"""One experiment directory as the figures and the report see it (read by :mod:`~selftouch.plots.load`).

What an experiment is (its task, strategy family, variant, whether it is a whole-body experiment)
comes from the config fields of ``experiment.json``, never from parsing its name.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from selftouch.experiments.config import WHOLE_BODY

from .labels import setting_label, stand_in_notes, variant_label

__all__ = ["Experiment"]


@dataclass(frozen=True, eq=False)
class Experiment:
    """One experiment directory (one body task x one strategy, maybe a variant).

    Attributes:
        name: directory name, e.g. ``right-torso-low__dgb-32x32``.
        path: the directory.
        task: the body task key, e.g. ``right-torso-low`` (``toy-low`` for the toy body).
        setting: ``task`` plus the variant, e.g. ``right-torso-low@motor_noise0.005``.
        setting_label: human label of the setting.
        strategy: the strategy name of the config, e.g. ``dgb-32x32``.
        strategy_label: human label, e.g. ``DGB 32x32``.
        config: the experiment config (``experiment.json["config"]``).
        strategy_config: the fully resolved strategy (``experiment.json["strategy"]``).
        variant: the condition fields in which this experiment differs from others of the results.
        space: ``space.json``.
        trials: names of the complete trial directories, by index.
    """

    name: str
    path: Path
    task: str
    setting: str
    setting_label: str
    strategy: str
    strategy_label: str
    config: dict[str, Any]
    strategy_config: dict[str, Any]
    variant: dict[str, Any]
    space: dict[str, Any]
    trials: tuple[str, ...]

    def _cfg(self, key: str) -> Any:
        return self.config.get(key)

    body = property(lambda self: self._cfg("body"), doc="``nao``, ``icub`` or ``toy``.")

    @property
    def is_whole_body(self) -> bool:
        """A whole-body experiment (``part = "whole-body"``: both hands, one module per part)."""
        return self._cfg("part") == WHOLE_BODY

    @property
    def hand(self) -> str | None:
        """The acting hand (None for the toy arm, which ignores it, and for whole-body ones)."""
        single = self.body in ("nao", "icub") and not self.is_whole_body
        return self._cfg("hand") if single else None

    @property
    def part(self) -> str | None:
        """The target part (None for the toy arm; ``"whole-body"`` for a whole-body experiment)."""
        return self._cfg("part") if self.body in ("nao", "icub") or self.is_whole_body else None

    @property
    def modules(self) -> list[str]:
        """A whole-body experiment's module names ``<hand>-<part>`` (``space.json``; else [])."""
        return [str(m) for m in self.space.get("modules") or []]

    @property
    def selection(self) -> str:
        """A whole-body strategy's module-selection policy (``amb``, ``random``, ``fixed``; else "")."""
        return str(self.strategy_config.get("selection") or "")

    @property
    def module_strategy(self) -> str:
        """A whole-body strategy's strategy inside every module, e.g. ``dgb-32x32`` (else "")."""
        return str((self.strategy_config.get("module_strategy") or {}).get("name") or "")

    resolution = property(lambda self: self._cfg("resolution"), doc="``low`` or ``high``.")
    mode = property(lambda self: self._cfg("mode"), doc="``physical`` or ``fast``.")

    @property
    def task_label(self) -> str:
        """Human label of the task alone (without the variant), e.g. ``right hand -> torso, low-res``."""
        return setting_label(self.config)

    @property
    def variant_label(self) -> str:
        """Human label of the variant (``""`` when none), e.g. ``motor noise 0.005 rad``."""
        return variant_label(self.variant)

    @property
    def goal_bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Goal-space bounds ``(low, high)``, each ``(2,)`` in m, or None when not 2-D."""
        return _pair(self.space.get("low"), self.space.get("high"))

    @property
    def taxel_bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Taxel bounding box ``(low, high)``, each ``(2,)`` in m, or None when not 2-D."""
        return _pair(self.space.get("taxel_low"), self.space.get("taxel_high"))

    @property
    def is_high_res(self) -> bool:
        """True for a high-resolution skin."""
        return self.resolution == "high"

    @property
    def interest_kind(self) -> str:
        """The resolved strategy's interest model: ``random_motor``, ``discretized_progress``, ..."""
        interest = self.strategy_config.get("interest") or {}
        return str(interest.get("kind", ""))

    @property
    def is_motor_babbling(self) -> bool:
        """Random motor babbling (no goals)."""
        return self.interest_kind == "random_motor"

    @property
    def is_rl(self) -> bool:
        """A deep-RL strategy (``sac-her``, ``ppo``, ...: its resolved strategy names an algorithm)."""
        return "algorithm" in self.strategy_config

    @property
    def is_goal_babbling(self) -> bool:
        """Goal babbling without direct optimization (RGB, DGB, SAGG-RIAC)."""
        return not (self.is_motor_babbling or self.is_direct_optimization or self.is_rl)

    @property
    def is_dgb(self) -> bool:
        """Discretized-progress goal babbling (with or without DO)."""
        return self.interest_kind == "discretized_progress"

    @property
    def is_rgb(self) -> bool:
        """Random goal babbling (with or without DO)."""
        return self.interest_kind == "random_goal"

    @property
    def is_direct_optimization(self) -> bool:
        """The strategy runs CMA-ES direct optimization per goal."""
        return self.strategy_config.get("direct_optimization") is not None

    @property
    def without_do(self) -> dict[str, Any]:
        """The resolved strategy without direct optimization, name and description."""
        drop = ("name", "description", "direct_optimization")
        return {k: v for k, v in self.strategy_config.items() if k not in drop}

    @property
    def notes(self) -> list[str]:
        """Stand-in notes of this experiment (fast mode, a stand-in test set)."""
        return stand_in_notes(
            body=self.body, part=self.part, resolution=self.resolution, mode=self.mode
        )


def _pair(low: Any, high: Any) -> tuple[np.ndarray, np.ndarray] | None:
    if low is None or high is None:
        return None
    lo, hi = np.asarray(low, dtype=float).reshape(-1), np.asarray(high, dtype=float).reshape(-1)
    return (lo, hi) if lo.shape == hi.shape == (2,) else None
