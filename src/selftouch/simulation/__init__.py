"""The simulated body in MuJoCo: model generation, movements (fast and physical) with motor noise,
the self-touch task (``TaskSpec``, ``make_task``), measured reachability of the taxels.

Names are imported on first use, so ``selftouch.simulation.toy`` (the pure-NumPy toy body) loads
without MuJoCo.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "BODY_VERSION": "body",
    "Body": "body",
    "BodyConfig": "body",
    "Collisions": "body",
    "Mode": "body",
    "ReachOutcome": "body",
    "SkinContact": "body",
    "static_reachability": "reachability",
    "touched_by_movements": "reachability",
    "static_search": "reachability",
    "movement_search": "reachability",
    "taxel_classes": "reachability_table",
    "TaskSpec": "spec",
    "make_task": "factory",
    "TASK_VERSION": "task",
    "SelfTouchTask": "task",
    "make_nao_task": "task",
    "observation_space": "task",
    **dict.fromkeys(("WholeBodyTask", "make_whole_body_task", "WHOLE_BODY_VERSION"), "whole_body"),
}

__all__ = list(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Import an exported name from its module on first use."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'selftouch.simulation' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"selftouch.simulation.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
