"""One trial of a deep-RL strategy (``sac-her``, ``ppo``, ...): trained, evaluated like goal babbling.

An experiment whose ``strategy`` names an RL preset (``selftouch.rl.method_names()``) trains that
preset on the self-touch Gymnasium env of its task (:class:`~selftouch.gym.SelfTouchEnv`: the same
body, skin, collision rule and motor noise as goal babbling's) for ``n_iterations`` env steps.
Every step moves the arm once, so ``iteration == movements`` here. At every checkpoint
(``eval_every``) the deterministic policy reaches every test taxel ``eval_repeats`` times, one
evaluation episode each with that taxel as the goal, on a second env with its own noise stream;
the taxel touched by an episode's last movement (or none) is the try's result and the best try
counts: the same exact / with error / unreached counts, MRE and rates as goal babbling's
(:mod:`selftouch.experiments.evaluation`). Evaluation movements are not counted and never reach
the learner.

What differs from a goal-babbling trial: the goal grid is not evaluated (``grid_size`` must be 0),
``coverage_error_cm`` uses the taxels touched during training, ``database_size`` counts the
training movements (the replay buffer or rollouts), there is no interest map, and ``dataset.npz``
holds the training movements that touched the part (``q``, ``x``, ``taxel``), the goal of every
step (``goals``, the target taxel's coordinates) and ``step_touches`` / ``step_movements``.

Seeds: trial ``i`` spawns from ``trial_seed(config, i)``, in this order, the training env's seed,
the learner's seed and the evaluation env's seed.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments import strategies
from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.evaluation import Checkpoint, TestOutcome, coverage_error
from selftouch.experiments.recording import (
    ProgressBatch,
    ProgressFn,
    TrialResult,
    tests_frame,
    trial_facts,
    trial_seed,
)
from selftouch.experiments.results import METRICS_COLUMNS
from selftouch.rl import train

__all__ = ["evaluate_policy", "rl_env_options", "run_rl_trial"]


def rl_env_options(config: ExperimentConfig) -> dict[str, Any]:
    """The :class:`~selftouch.gym.SelfTouchEnv` options of an RL experiment (preset + task)."""
    preset = strategies.rl_method(config.strategy)
    return {
        **preset.env,
        "hand": config.hand,
        "part": config.part,
        "resolution": config.resolution,
        "mode": config.mode,
        "task_options": {
            "projection": config.projection,
            "metric": config.metric,
            "goal_padding": config.goal_padding,
            "collisions": config.collisions,
            "motor_noise": config.motor_noise,
            "start_jitter": config.start_jitter,
        },
    }


def evaluate_policy(policy: Any, env: Any, *, repeats: int = 1) -> TestOutcome:
    """Reach every test taxel ``repeats`` times (one deterministic episode each) with ``policy``."""
    return _evaluate(policy, env, repeats)[0]


def _evaluate(policy: Any, env: Any, repeats: int) -> tuple[TestOutcome, int]:
    """The test outcome and the number of movements it took."""
    movements = 0
    space = env.unwrapped.task.observation_space
    targets = np.asarray(space.test_taxels, dtype=np.int64)
    reached = np.full((len(targets), repeats), -1, dtype=np.int64)
    errors = np.full((len(targets), repeats), np.nan)
    for k, target in enumerate(targets):
        for attempt in range(repeats):
            observation, info = env.reset(options={"target": int(target)})
            done = False
            while not done:
                observation, _, terminated, truncated, info = env.step(policy(observation))
                movements += 1
                done = terminated or truncated
            if info["touched"]:
                reached[k, attempt] = info["taxel"]
                errors[k, attempt] = info["error"]
    return TestOutcome(targets=targets, tries_reached=reached, tries_errors=errors), movements


class _Log:
    """The training movements (touches per checkpoint interval, dataset rows) and evaluations."""

    def __init__(self, env: Any, n: int, progress: ProgressBatch) -> None:
        self.env = env
        self.space = env.task.observation_space
        self.progress = progress
        self.movements = 0
        self.interval_touches = 0
        self.cumulative = 0
        self.q: list[np.ndarray] = []
        self.taxel: list[int] = []
        self.goals = np.full((n, self.space.obs_dim), np.nan)
        self.step_touches = np.zeros(n, dtype=np.int64)
        self.rows: list[dict[str, Any]] = []
        self.tests: list[pd.DataFrame] = []
        self.eval_seconds = 0.0
        self.eval_movements = 0

    def record(self, info: Mapping[str, Any]) -> None:
        """One training movement (its env ``info``)."""
        i = self.movements  # training stops at the budget: i < n
        self.movements += 1
        self.goals[i] = self.space.taxels[int(info["target_taxel"]), : self.space.obs_dim]
        if info["touched"]:
            self.interval_touches += 1
            self.cumulative += 1
            self.q.append(np.array(self.env.posture, dtype=np.float64))
            self.taxel.append(int(info["taxel"]))
            self.step_touches[i] = 1
        self.progress.step(self.movements)

    def checkpoint(self, steps: int, policy: Any, eval_env: Any, repeats: int) -> None:
        """Evaluate ``policy`` after ``steps`` training movements."""
        t0 = time.perf_counter()
        outcome, movements = _evaluate(policy, eval_env, repeats)
        self.eval_movements += movements
        self.eval_seconds += time.perf_counter() - t0
        touched = np.asarray(self.taxel, dtype=np.int64)
        checkpoint = Checkpoint(
            iteration=steps,
            movements=steps,
            touches=self.interval_touches,
            cumulative_touches=self.cumulative,
            test=outcome,
            grid=None,
            coverage_error_m=coverage_error(self.space, touched),
            database_size=steps,
        )
        self.rows.append(checkpoint.row())
        self.tests.append(tests_frame(steps, outcome, self.space.taxels))
        self.interval_touches = 0

    def dataset(self, motor_dim: int) -> dict[str, np.ndarray]:
        """``dataset.npz``: the touching movements, every step's goal and touch."""
        taxel = np.asarray(self.taxel, dtype=np.int64)
        q = np.asarray(self.q, dtype=np.float64).reshape(-1, motor_dim)
        return {
            "q": q,
            "x": np.asarray(self.space.taxels[taxel, : self.space.obs_dim], dtype=np.float64),
            "taxel": taxel,
            "goals": self.goals,
            "step_touches": self.step_touches,
            "step_movements": np.ones(len(self.goals), dtype=np.int64),
        }


def run_rl_trial(
    config: ExperimentConfig, trial: int, *, progress: ProgressFn | None = None
) -> TrialResult:
    """Run trial ``trial`` of an RL experiment in memory: a pure function of (config, trial)."""
    from selftouch.gym import SelfTouchEnv

    start = time.perf_counter()
    preset = strategies.rl_method(config.strategy)
    options = rl_env_options(config)
    train_env = SelfTouchEnv(**options)
    eval_env = SelfTouchEnv(**{**options, "task": train_env.task})
    env_seed, learner_seed, eval_seed = (
        int(s.generate_state(1)[0]) for s in trial_seed(config, trial).spawn(3)
    )
    train_env.reset(seed=env_seed)
    eval_env.reset(seed=eval_seed)
    n = config.n_iterations
    log = _Log(train_env, n, ProgressBatch(progress, n))

    def on_checkpoint(steps: int, policy: Any) -> None:
        log.checkpoint(steps, policy, eval_env, config.eval_repeats)

    try:
        train(
            preset,
            train_env,
            n,
            learner_seed,
            checkpoints=config.checkpoints,
            on_step=log.record,
            on_checkpoint=on_checkpoint,
        )
    finally:
        train_env.close()
        eval_env.close()
    info = {
        **trial_facts(
            start=start,
            eval_seconds=log.eval_seconds,
            movements=log.movements,
            eval_movements=int(log.eval_movements),
            env=train_env.task,
        ),
        "touches": int(log.cumulative),
        "database_size": int(log.movements),
        "rl": {"method": preset.to_dict(), "env": dict(options)},
    }
    return TrialResult(
        config=config,
        trial=trial,
        metrics=pd.DataFrame(log.rows, columns=list(METRICS_COLUMNS)),
        tests=pd.concat(log.tests, ignore_index=True),
        dataset=log.dataset(train_env.task.action_space.motor_dim),
        interest=None,
        info=info,
    )
