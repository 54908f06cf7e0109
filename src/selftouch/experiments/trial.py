"""One trial of any experiment: a pure function of (config, trial index) computed in memory.

:func:`run_trial` runs the trial kind of the experiment's strategy (see
``experiments.strategies``): goal or motor babbling on one part
(:mod:`~selftouch.experiments.goal_babbling`), a whole-body modular strategy
(:mod:`~selftouch.experiments.whole_body`) or a deep-RL preset
(:mod:`~selftouch.experiments.rl_trial`). Each returns its own result type, which names its own
files; nothing is written here (``storage.write_trial`` does, in the main process).
"""

from __future__ import annotations

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.goal_babbling import run_goal_babbling_trial
from selftouch.experiments.preparation import make_environment
from selftouch.experiments.recording import (
    CountingEnvironment,
    ProgressFn,
    TrialRecord,
    TrialResult,
    tests_frame,
    trial_facts,
    trial_seed,
    versions,
)
from selftouch.experiments.rl_trial import run_rl_trial
from selftouch.experiments.whole_body import (
    WholeBodyTrialResult,
    run_whole_body_experiment,
    whole_body_totals,
)

__all__ = [
    "TrialRecord",
    "TrialResult",
    "WholeBodyTrialResult",
    "trial_seed",
    "make_environment",
    "run_trial",
    "versions",
    "whole_body_totals",
    "CountingEnvironment",
    "trial_facts",
    "tests_frame",
]


def run_trial(
    config: ExperimentConfig, trial: int, *, progress: ProgressFn | None = None
) -> TrialRecord:
    """Run trial ``trial`` of ``config`` in memory: a pure function of (config, trial)."""
    if config.whole_body:
        return run_whole_body_experiment(config, trial, progress=progress)
    if config.rl:
        return run_rl_trial(config, trial, progress=progress)
    return run_goal_babbling_trial(config, trial, progress=progress)
