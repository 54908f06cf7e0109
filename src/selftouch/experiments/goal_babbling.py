"""One goal-babbling (or motor-babbling) trial on one skin part, computed in memory.

:func:`run_goal_babbling_trial` builds the body task and the agent, explores, evaluates at every
checkpoint and returns a :class:`~selftouch.experiments.recording.TrialResult`; it writes nothing
(``storage.write_trial`` does, in the main process). Seeds: trial ``i`` of an experiment uses
``SeedSequence(config.seed).spawn(n_trials)[i]``, spawned in this fixed order into the agent's
generator, the body's execution-noise generator during exploration, the evaluation's generator
(grid retries) and the body's execution-noise generator during evaluation. Evaluating therefore
never changes the learning trajectory, and the number of workers never changes a result.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.evaluation import evaluate
from selftouch.experiments.preparation import make_environment
from selftouch.experiments.recording import (
    CountingEnvironment,
    ProgressBatch,
    ProgressFn,
    TrialResult,
    tests_frame,
    trial_facts,
    trial_seed,
)
from selftouch.experiments.results import METRICS_COLUMNS, TESTS_COLUMNS
from selftouch.experiments.variants import resolve_strategy
from selftouch.exploration import Agent
from selftouch.interface import Environment

__all__ = ["run_goal_babbling_trial"]


def run_goal_babbling_trial(
    config: ExperimentConfig, trial: int, *, progress: ProgressFn | None = None
) -> TrialResult:
    """Run trial ``trial`` of a single-part exploration experiment: a pure function of both."""
    start = time.perf_counter()
    agent_seed, env_seed, eval_seed, eval_env_seed = trial_seed(config, trial).spawn(4)
    env = make_environment(config, rng=np.random.default_rng(env_seed))
    agent = Agent(env, resolve_strategy(config), rng=np.random.default_rng(agent_seed))
    log = _Log(config, agent, env, np.random.default_rng(eval_seed))
    eval_env = CountingEnvironment(env, np.random.default_rng(eval_env_seed))
    checkpoints = set(config.checkpoints)
    batch = ProgressBatch(progress, config.n_iterations)
    for i in range(config.n_iterations):
        log.step(i, agent.step())
        if i + 1 in checkpoints:
            log.checkpoint(i + 1, eval_env)
        batch.step(i + 1)
    q, x, taxel = _database_arrays(agent, env)
    info = {
        **trial_facts(
            start=start,
            eval_seconds=log.eval_seconds,
            movements=int(agent.movements),
            eval_movements=eval_env.movements,
            env=env,
        ),
        "touches": int(log.cumulative),
        "database_size": int(len(q)),
    }
    return TrialResult(
        config=config,
        trial=trial,
        metrics=pd.DataFrame(log.rows, columns=list(METRICS_COLUMNS)),
        tests=pd.concat(log.tests, ignore_index=True)
        if log.tests
        else pd.DataFrame(columns=list(TESTS_COLUMNS)),
        dataset={"q": q, "x": x, "taxel": taxel, **log.steps},
        interest=log.interest(),
        info=info,
    )


class _Log:
    """What a trial records as it goes: per-step goals and counts, the checkpoints' evaluations."""

    def __init__(
        self, config: ExperimentConfig, agent: Any, env: Environment, rng: np.random.Generator
    ) -> None:
        self.config, self.agent, self.rng = config, agent, rng
        self.space = env.observation_space
        n = config.n_iterations
        self.steps = {
            "goals": np.full((n, self.space.obs_dim), np.nan),
            "step_touches": np.zeros(n, dtype=np.int64),
            "step_movements": np.zeros(n, dtype=np.int64),
        }
        self.rows: list[dict[str, Any]] = []
        self.tests: list[pd.DataFrame] = []
        self.interest_iterations: list[int] = []
        self.interest_maps: list[np.ndarray] = []
        self.eval_seconds = 0.0
        self.interval_touches = 0
        self.cumulative = 0

    def step(self, i: int, record: Any) -> None:
        """Iteration ``i`` (0-based) done."""
        if record.goal is not None:
            self.steps["goals"][i] = record.goal
        self.steps["step_touches"][i] = record.touches
        self.steps["step_movements"][i] = record.movements
        self.interval_touches += int(record.touches)
        self.cumulative += int(record.touches)

    def checkpoint(self, iteration: int, eval_env: CountingEnvironment) -> None:
        """Evaluate the agent after ``iteration`` iterations; keep its interest map."""
        config, agent = self.config, self.agent
        t0 = time.perf_counter()
        checkpoint = evaluate(
            agent,
            eval_env,
            iteration=iteration,
            movements=int(agent.movements),
            touches=self.interval_touches,
            cumulative_touches=self.cumulative,
            grid_size=config.grid_size,
            grid_tries=config.grid_tries,
            grid_retry_sigma=config.grid_retry_sigma,
            rng=self.rng,
            repeats=config.eval_repeats,
        )
        self.eval_seconds += time.perf_counter() - t0
        self.rows.append(checkpoint.row())
        self.tests.append(tests_frame(checkpoint.iteration, checkpoint.test, self.space.taxels))
        self.interval_touches = 0
        imap = agent.interest_map()
        if imap is not None:
            self.interest_iterations.append(iteration)
            self.interest_maps.append(np.asarray(imap, dtype=np.float64))

    def interest(self) -> dict[str, np.ndarray] | None:
        """``interest.npz`` arrays, or None for a strategy without an interest map."""
        if not self.interest_maps:
            return None
        return {
            "iterations": np.asarray(self.interest_iterations, dtype=np.int64),
            "maps": np.stack(self.interest_maps),
            "low": np.asarray(self.space.low, dtype=np.float64),
            "high": np.asarray(self.space.high, dtype=np.float64),
        }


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
