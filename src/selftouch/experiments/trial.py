"""One trial: a pure function of (config, trial index) computed in memory.

:func:`run_trial` builds the body task and the agent, explores, evaluates at every checkpoint and
returns a :class:`TrialResult`; it writes nothing (``storage.write_trial`` does, in the main
process). Seeds: trial ``i`` of an experiment uses ``SeedSequence(config.seed).spawn(n_trials)[i]``,
spawned in this fixed order into the agent's generator, the body's execution-noise generator
during exploration, the evaluation's generator (grid retries) and the body's execution-noise
generator during evaluation. Evaluating therefore never changes the learning trajectory, and the
number of workers never changes a result.
"""

from __future__ import annotations

import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.evaluation import TestOutcome, evaluate
from selftouch.experiments.results import METRICS_COLUMNS, TESTS_COLUMNS
from selftouch.experiments.variants import resolve_strategy
from selftouch.interface import Environment
from selftouch.simulation.factory import make_task

__all__ = [
    "TrialResult",
    "trial_seed",
    "make_environment",
    "run_trial",
    "versions",
    "whole_body_totals",
    "CountingEnvironment",
    "trial_facts",
    "tests_frame",
]

ProgressFn = Callable[[int], None]


def trial_seed(config: ExperimentConfig, trial: int) -> np.random.SeedSequence:
    """The seed of trial ``trial``: ``SeedSequence(config.seed).spawn(config.n_trials)[trial]``."""
    if not 0 <= trial < config.n_trials:
        raise IndexError(f"Trial index {trial} out of range [0, {config.n_trials}).")
    return np.random.SeedSequence(config.seed).spawn(config.n_trials)[trial]


def make_environment(config: ExperimentConfig, *, rng: np.random.Generator) -> Environment:
    """Build the body task of ``config``: ``simulation.factory.make_task(config.task, rng)``.

    ``rng`` is the body's execution-noise generator (unused when ``motor_noise`` is 0). A
    whole-body experiment gets its modular body.
    """
    return make_task(config.task, rng)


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
        self.movements = 0

    def execute(self, q: np.ndarray) -> Any:
        """One movement (counted)."""
        self.movements += 1
        return self.env.execute(q)

    def execute_batch(self, qs: np.ndarray) -> list[Any]:
        """Independent movements (counted)."""
        self.movements += len(qs)
        return self.env.execute_batch(qs)


def run_trial(
    config: ExperimentConfig, trial: int, *, progress: ProgressFn | None = None
) -> TrialResult:
    """Run trial ``trial`` of ``config`` in memory: a pure function of (config, trial)."""
    if config.whole_body:
        return _whole_body_trial(config, trial, progress)
    if config.rl:
        from selftouch.experiments.rl_trial import run_rl_trial

        return run_rl_trial(config, trial, progress=progress)
    from selftouch.exploration import Agent

    start = time.perf_counter()
    seed = trial_seed(config, trial)
    agent_seed, env_seed, eval_seed, eval_env_seed = seed.spawn(4)
    env = make_environment(config, rng=np.random.default_rng(env_seed))
    agent = Agent(env, resolve_strategy(config), rng=np.random.default_rng(agent_seed))
    eval_rng = np.random.default_rng(eval_seed)
    eval_env = CountingEnvironment(env, np.random.default_rng(eval_env_seed))
    space = env.observation_space

    n = config.n_iterations
    goals = np.full((n, space.obs_dim), np.nan)
    step_touches = np.zeros(n, dtype=np.int64)
    step_movements = np.zeros(n, dtype=np.int64)
    checkpoints = set(config.checkpoints)
    rows: list[dict[str, Any]] = []
    tests: list[pd.DataFrame] = []
    interest_iterations: list[int] = []
    interest_maps: list[np.ndarray] = []
    eval_seconds = 0.0
    interval_touches = 0
    cumulative = 0
    pending_progress = 0

    for i in range(n):
        record = agent.step()
        if record.goal is not None:
            goals[i] = record.goal
        step_touches[i] = record.touches
        step_movements[i] = record.movements
        interval_touches += int(record.touches)
        cumulative += int(record.touches)
        iteration = i + 1
        if iteration in checkpoints:
            t0 = time.perf_counter()
            checkpoint = evaluate(
                agent,
                eval_env,
                iteration=iteration,
                movements=int(agent.movements),
                touches=interval_touches,
                cumulative_touches=cumulative,
                grid_size=config.grid_size,
                grid_tries=config.grid_tries,
                grid_retry_sigma=config.grid_retry_sigma,
                rng=eval_rng,
                repeats=config.eval_repeats,
            )
            eval_seconds += time.perf_counter() - t0
            rows.append(checkpoint.row())
            tests.append(tests_frame(checkpoint.iteration, checkpoint.test, space.taxels))
            interval_touches = 0
            imap = agent.interest_map()
            if imap is not None:
                interest_iterations.append(iteration)
                interest_maps.append(np.asarray(imap, dtype=np.float64))
        pending_progress += 1
        if progress is not None and (pending_progress >= 10 or iteration == n):
            progress(pending_progress)
            pending_progress = 0

    q, x, taxel = _database_arrays(agent, env)
    dataset = {
        "q": q,
        "x": x,
        "taxel": taxel,
        "goals": goals,
        "step_touches": step_touches,
        "step_movements": step_movements,
    }
    interest = None
    if interest_maps:
        interest = {
            "iterations": np.asarray(interest_iterations, dtype=np.int64),
            "maps": np.stack(interest_maps),
            "low": np.asarray(space.low, dtype=np.float64),
            "high": np.asarray(space.high, dtype=np.float64),
        }
    info = {
        **trial_facts(
            start=start,
            eval_seconds=eval_seconds,
            movements=int(agent.movements),
            eval_movements=eval_env.movements,
            env=env,
        ),
        "touches": int(cumulative),
        "database_size": int(len(q)),
    }
    return TrialResult(
        config=config,
        trial=trial,
        metrics=pd.DataFrame(rows, columns=list(METRICS_COLUMNS)),
        tests=pd.concat(tests, ignore_index=True)
        if tests
        else pd.DataFrame(columns=list(TESTS_COLUMNS)),
        dataset=dataset,
        interest=interest,
        info=info,
    )


def _database_arrays(agent: Any, env: Environment) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``q (n, motor_dim)``, ``x (n, obs_dim)``, ``taxel (n,)`` of the agent's database."""
    database = agent.database
    motor_dim = env.action_space.motor_dim
    obs_dim = env.observation_space.obs_dim
    if len(database) == 0:
        return (np.zeros((0, motor_dim)), np.zeros((0, obs_dim)), np.zeros(0, dtype=np.int64))
    return (
        np.asarray(database.q, dtype=np.float64).reshape(-1, motor_dim),
        np.asarray(database.x, dtype=np.float64).reshape(-1, obs_dim),
        np.asarray(database.taxel, dtype=np.int64).reshape(-1),
    )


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


def _whole_body_trial(
    config: ExperimentConfig, trial: int, progress: ProgressFn | None
) -> TrialResult:
    """A whole-body trial (``experiments.whole_body``), with its modules summed into ``metrics``."""
    from selftouch.experiments.whole_body import run_whole_body_trial

    result = run_whole_body_trial(config.whole_body_config(), trial, progress=progress)
    datasets = result.datasets
    names = list(datasets)
    dataset = {
        "q": np.concatenate([datasets[m]["q"] for m in names]),
        "x": np.concatenate([datasets[m]["x"] for m in names]),
        "taxel": np.concatenate([datasets[m]["taxel"] for m in names]).astype(np.int64),
        "module": np.concatenate(
            [np.full(len(datasets[m]["taxel"]), i, dtype=np.int64) for i, m in enumerate(names)]
        ),
        "goals": result.choices[["goal_u", "goal_v"]].to_numpy(dtype=np.float64),
        "step_touches": (result.choices.filter(like="touch_") >= 0).sum(axis=1).to_numpy(np.int64),
        "step_movements": np.ones(len(result.choices), dtype=np.int64),
    }
    info = dict(result.info)
    info["touches"] = int(sum(info["touches"].values()))
    info["database_size"] = len(dataset["taxel"])
    return TrialResult(
        config=config,
        trial=trial,
        metrics=whole_body_totals(result.metrics),
        tests=pd.DataFrame(columns=list(TESTS_COLUMNS)),
        dataset=dataset,
        interest=None,
        info=info,
        tables=result.tables,
    )


def whole_body_totals(modules: pd.DataFrame) -> pd.DataFrame:
    """``metrics.csv`` of a whole-body trial: per checkpoint, every module's targets together.

    Counts are summed; rates and errors are averaged over what they are rates of (MRE over the
    reached targets, the error of all tries over the touching tries, rates over all tries).
    """
    rows = []
    for iteration, group in modules.groupby("iteration", sort=True):
        reached = group["n_targets"] - group["unreached"]
        tries = group["n_targets"] * group["eval_repeats"]
        touching = group["touch_rate"] * tries

        def weighted(column: str, weights: pd.Series, group: pd.DataFrame = group) -> float:
            values = group[column].to_numpy(dtype=np.float64)
            w = weights.to_numpy(dtype=np.float64)
            keep = np.isfinite(values) & (w > 0)
            return float(np.average(values[keep], weights=w[keep])) if keep.any() else np.nan

        rows.append(
            {
                "iteration": int(iteration),
                "movements": int(group["movements"].max()),
                "touches": int(group["touches"].sum()),
                "cumulative_touches": int(group["cumulative_touches"].sum()),
                "mre_cm": weighted("mre_cm", reached),
                "mre_all_cm": weighted("mre_all_cm", touching),
                "reached_exact": int(group["reached_exact"].sum()),
                "reached_error": int(group["reached_error"].sum()),
                "unreached": int(group["unreached"].sum()),
                "n_targets": int(group["n_targets"].sum()),
                "eval_repeats": int(group["eval_repeats"].max()),
                "exact_rate": weighted("exact_rate", tries),
                "touch_rate": weighted("touch_rate", tries),
                "coverage_error_cm": weighted("coverage_error_cm", group["n_targets"]),
                "grid_mre_cm": np.nan,
                "grid_unreached": -1,
                "database_size": int(group["database_size"].sum()),
            }
        )
    return pd.DataFrame(rows, columns=list(METRICS_COLUMNS))
