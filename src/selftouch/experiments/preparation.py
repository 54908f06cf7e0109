"""An experiment's body, and what its directory records about its task.

:func:`make_environment` builds the body task of a config (the Nao in MuJoCo, the toy body, or a
whole-body modular body).

:func:`task_records` builds the experiment's body once (with a fixed generator: nothing random is
recorded) and returns the tables ``storage`` writes: ``taxels.csv`` (with the shipped reachability
table's verdict per taxel), ``space.json`` and, for a whole-body experiment, ``module_taxels.csv``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.results import TAXELS_COLUMNS
from selftouch.experiments.whole_body import module_taxels
from selftouch.interface import Environment
from selftouch.simulation.factory import make_task

__all__ = ["make_environment", "TaskRecords", "task_records", "reachability"]


def make_environment(config: ExperimentConfig, *, rng: np.random.Generator) -> Environment:
    """Build the body task of ``config``: ``simulation.factory.make_task(config.task, rng)``.

    ``rng`` is the body's execution-noise generator (unused when ``motor_noise`` is 0). A
    whole-body experiment gets its modular body.
    """
    return make_task(config.task, rng)


@dataclass(frozen=True, eq=False)
class TaskRecords:
    """The task tables of an experiment directory.

    Args:
        taxels: ``taxels.csv`` (columns ``results.TAXELS_COLUMNS``; empty for a whole-body one).
        space: ``space.json``.
        module_taxels: a whole-body experiment's ``module_taxels.csv``, else None.
    """

    taxels: pd.DataFrame
    space: dict[str, Any]
    module_taxels: pd.DataFrame | None = None


def task_records(config: ExperimentConfig) -> TaskRecords:
    """The taxel table and space record of ``config``'s task (its body built once)."""
    env: Any = make_environment(config, rng=np.random.default_rng(0))
    if config.whole_body:
        return TaskRecords(
            taxels=pd.DataFrame(columns=list(TAXELS_COLUMNS)),
            space={
                "part": config.part,
                "resolution": config.resolution,
                "body": config.body,
                "mode": config.mode,
                "modules": [m.name for m in env.modules],
                "env_version": str(getattr(env, "version", "")),
            },
            module_taxels=module_taxels(env, env.modules),
        )
    space = env.observation_space
    action = env.action_space
    is_test = np.zeros(space.n_taxels, dtype=bool)
    is_test[list(space.test_taxels)] = True
    taxels = pd.DataFrame(
        {
            "taxel": np.arange(space.n_taxels),
            "u": space.taxels[:, 0],
            "v": space.taxels[:, 1],
            "is_test": is_test,
            "reachable": reachability(config, space.n_taxels, str(getattr(env, "version", ""))),
        },
        columns=list(TAXELS_COLUMNS),
    )
    record = {
        "part": space.part,
        "resolution": config.resolution,
        "projection": space.projection,
        "metric": space.metric,
        "low": space.low.tolist(),
        "high": space.high.tolist(),
        "taxel_low": space.taxel_low.tolist(),
        "taxel_high": space.taxel_high.tolist(),
        "n_taxels": space.n_taxels,
        "test_taxels": list(space.test_taxels),
        "body": config.body,
        "hand": config.hand,
        "mode": config.mode,
        "env_version": str(getattr(env, "version", "")),
        "joints": list(action.names),
        "joint_low": action.low.tolist(),
        "joint_high": action.high.tolist(),
        "home": action.home.tolist(),
    }
    return TaskRecords(taxels=taxels, space=record)


def reachability(config: ExperimentConfig, n_taxels: int, env_version: str = "") -> list[Any]:
    """Per taxel: whether the shipped reachability table counts it reachable (None: unknown).

    The table (:mod:`selftouch.simulation.reachability_table`) is computed once by
    ``benchmarks/reachability.py``; a setting it lacks (the left hand, the wrists, the toy body) or
    a table of another task version is unknown. The iCub's is
    :mod:`selftouch.simulation.icub_reachability`'s (``benchmarks/icub_reachability.py``), read
    for the task version ``env_version``.
    """
    if config.body == "icub":
        from selftouch.simulation.icub_reachability import icub_table_reachable

        found = icub_table_reachable(config.part, env_version, config.collisions)
        return [None] * n_taxels if found is None or len(found) != n_taxels else list(found)
    if config.body != "nao":
        return [None] * n_taxels
    from selftouch.simulation.reachability_table import table_reachable

    reachable = table_reachable(config.hand, config.part, config.resolution, config.collisions)
    if reachable is None or len(reachable) != n_taxels:
        return [None] * n_taxels
    return list(reachable)
