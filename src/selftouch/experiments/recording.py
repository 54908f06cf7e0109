"""What every trial kind records: its result in memory and the facts ``meta.json`` keeps.

- :func:`trial_seed`: the seed of trial ``i`` of an experiment;
- :class:`TrialResult`: a single-part trial's result (goal babbling or deep RL), which names its own
  files (:meth:`TrialResult.files`) in the results format;
- :class:`CountingEnvironment`: the body as the evaluation sees it (its own noise, movements counted);
- :func:`tests_frame`: the ``tests.csv`` rows of one checkpoint;
- :func:`trial_facts` / :func:`versions`: timings, versions and worker of a trial.
"""

from __future__ import annotations

import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import pandas as pd

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.evaluation import TestOutcome
from selftouch.experiments.results import TESTS_COLUMNS, csv_bytes, npz_bytes
from selftouch.interface import Environment

__all__ = [
    "ProgressFn",
    "ProgressBatch",
    "TrialResult",
    "TrialRecord",
    "trial_seed",
    "versions",
    "trial_facts",
    "CountingEnvironment",
    "tests_frame",
]

#: Called with the number of iterations done since the last call.
ProgressFn = Callable[[int], None]


class TrialRecord(Protocol):
    """What the result of every trial kind offers its writer (``storage.write_trial``)."""

    @property
    def config(self) -> ExperimentConfig:
        """The experiment config."""

    @property
    def trial(self) -> int:
        """The trial index."""

    @property
    def info(self) -> dict[str, Any]:
        """Trial facts for ``meta.json`` (``trial_facts`` plus ``touches``, ``database_size``)."""

    def files(self) -> dict[str, bytes]:
        """The trial's data files by ``results.TRIAL_FILES`` role (all but config and meta)."""


def trial_seed(config: ExperimentConfig, trial: int) -> np.random.SeedSequence:
    """The seed of trial ``trial``: ``SeedSequence(config.seed).spawn(config.n_trials)[trial]``."""
    if not 0 <= trial < config.n_trials:
        raise IndexError(f"Trial index {trial} out of range [0, {config.n_trials}).")
    return np.random.SeedSequence(config.seed).spawn(config.n_trials)[trial]


@dataclass(frozen=True, eq=False)
class TrialResult:
    """Everything one trial produced, in memory (written by ``storage.write_trial``).

    Args:
        config: the experiment config.
        trial: the trial index.
        metrics: one row per checkpoint, columns ``results.METRICS_COLUMNS``.
        tests: one row per checkpoint, test target and try, columns ``results.TESTS_COLUMNS``.
        dataset: arrays of ``dataset.npz`` (q, x, taxel, goals, step_touches, step_movements).
        interest: arrays of ``interest.npz`` (iterations, maps, low, high), or None.
        info: trial facts for ``meta.json`` (timings, movements, versions seen by the worker).
        tables: further CSV files by ``results.TRIAL_FILES`` role (modular strategies:
            ``modules``, ``module_tests``, ``choices``).
    """

    config: ExperimentConfig
    trial: int
    metrics: pd.DataFrame
    tests: pd.DataFrame
    dataset: dict[str, np.ndarray]
    interest: dict[str, np.ndarray] | None
    info: dict[str, Any]
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)

    def files(self) -> dict[str, bytes]:
        """The trial's data files by ``results.TRIAL_FILES`` role (all but config and meta)."""
        files = {
            "metrics": csv_bytes(self.metrics),
            "tests": csv_bytes(self.tests),
            "dataset": npz_bytes(self.dataset),
        }
        if self.interest is not None:
            files["interest"] = npz_bytes(self.interest)
        for role, table in self.tables.items():
            files[role] = csv_bytes(table)
        return files


def versions() -> dict[str, str | None]:
    """Versions of selftouch, numpy, MuJoCo and Python in this process."""
    import selftouch

    try:
        import mujoco

        mujoco_version: str | None = mujoco.__version__
    except ImportError:
        mujoco_version = None
    return {
        "selftouch": selftouch.__version__,
        "numpy": np.__version__,
        "mujoco": mujoco_version,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
    }


def trial_facts(
    *, start: float, eval_seconds: float, movements: int, eval_movements: int, env: Any
) -> dict[str, Any]:
    """The timings, versions and worker of a trial that ``meta.json`` records."""
    seconds = time.perf_counter() - start
    return {
        "seconds": seconds,
        "eval_seconds": eval_seconds,
        "movements": movements,
        "movements_per_second": movements / max(seconds - eval_seconds, 1e-9),
        "eval_movements": eval_movements,
        "env_version": str(getattr(env, "version", "")),
        "worker_versions": versions(),
        "worker": platform.node(),
    }


class CountingEnvironment:
    """The body as the evaluation sees it: its own noise stream; counts the movements it executes.

    Args:
        env: the body task; rng: its noise generator for the evaluation (None: ``env`` as given).
    """

    def __init__(self, env: Environment, rng: np.random.Generator | None = None) -> None:
        with_rng = getattr(env, "with_rng", None)
        self.env = with_rng(rng) if with_rng is not None and rng is not None else env
        self.action_space = env.action_space
        self.observation_space = env.observation_space
        #: The wrapped body's version (the evaluation's movements are the body's own).
        self.version: str | int = getattr(env, "version", "")
        self.movements = 0

    def execute(self, q: np.ndarray) -> Any:
        """One movement (counted)."""
        self.movements += 1
        return self.env.execute(q)

    def execute_batch(self, qs: np.ndarray) -> list[Any]:
        """Independent movements (counted)."""
        self.movements += len(qs)
        return self.env.execute_batch(qs)


def tests_frame(iteration: int, test: TestOutcome, taxels: np.ndarray) -> pd.DataFrame:
    """The ``tests.csv`` rows of one checkpoint: target-major, then try."""
    n, repeats = test.tries_reached.shape
    reached = test.tries_reached.reshape(-1)
    targets = np.repeat(test.targets, repeats)
    hit = reached >= 0
    reached_xy = np.full((len(reached), 2), np.nan)
    reached_xy[hit] = taxels[reached[hit], :2]
    return pd.DataFrame(
        {
            "iteration": np.full(len(reached), iteration, dtype=np.int64),
            "target": targets,
            "try": np.tile(np.arange(repeats, dtype=np.int64), n),
            "target_u": taxels[targets, 0],
            "target_v": taxels[targets, 1],
            "reached": reached,
            "reached_u": reached_xy[:, 0],
            "reached_v": reached_xy[:, 1],
            "error_m": test.tries_errors.reshape(-1),
        },
        columns=list(TESTS_COLUMNS),
    )


class ProgressBatch:
    """Reports iterations to a progress callback in batches of 10 (and at the last iteration)."""

    def __init__(self, progress: ProgressFn | None, n: int) -> None:
        self.progress, self.n, self.pending = progress, n, 0

    def step(self, iteration: int) -> None:
        """Iteration ``iteration`` (1-based) done."""
        self.pending += 1
        if self.progress is not None and (self.pending >= 10 or iteration == self.n):
            self.progress(self.pending)
            self.pending = 0
