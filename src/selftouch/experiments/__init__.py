"""Experiments: configs, presets, the evaluation protocol, trials, results on disk, parallel runs.

Floors, lowest first (no module imports a higher one): ``strategies`` (the strategy registry),
``variants`` / ``config`` / ``study`` (what an experiment is: fields, names, hash), ``layout`` /
``reading`` / ``results`` (the results format), ``evaluation``, ``recording`` (what every trial
records), ``whole_body`` and ``preparation`` (an experiment's body and task tables), the trial kinds
``goal_babbling`` / ``rl_trial`` (and ``whole_body``'s), ``trial`` (``run_trial``), ``storage``
(writes results directories), ``parallel`` / ``cluster``, ``runner``; ``presets``, ``sensitivity``,
``files`` and ``check`` beside them.

See ``docs/experiments.md`` for the command line and ``docs/results-format.md`` for the files.
"""

from selftouch.experiments.config import PAPER_STRATEGIES, ExperimentConfig
from selftouch.experiments.evaluation import (
    Checkpoint,
    GridOutcome,
    TestOutcome,
    coverage_error,
    evaluate,
    evaluate_grid,
    evaluate_test_taxels,
    grid_goals,
    reach,
)
from selftouch.experiments.files import dumps_toml, dumps_yaml, load_experiment, load_study
from selftouch.experiments.parallel import DaskMissingError, iter_trials
from selftouch.experiments.presets import (
    default_experiment,
    experiment_preset,
    experiment_preset_names,
    study_preset,
    study_preset_names,
)
from selftouch.experiments.results import (
    METRICS_COLUMNS,
    TESTS_COLUMNS,
    ResultsConflictError,
    ResultsError,
    ResultsLockedError,
    TrialCheck,
    trial_dir,
    verify_trial,
)
from selftouch.experiments.runner import run_experiment, run_study
from selftouch.experiments.storage import default_results_dir, prepare_study_dir, write_trial
from selftouch.experiments.study import StudyConfig
from selftouch.experiments.trial import TrialResult, make_environment, run_trial, trial_seed
from selftouch.experiments.variants import config_hash, resolve_strategy

__all__ = [
    "PAPER_STRATEGIES",
    "ExperimentConfig",
    "StudyConfig",
    "config_hash",
    "default_experiment",
    "dumps_toml",
    "dumps_yaml",
    "experiment_preset",
    "experiment_preset_names",
    "load_experiment",
    "load_study",
    "study_preset",
    "study_preset_names",
    "resolve_strategy",
    "Checkpoint",
    "GridOutcome",
    "TestOutcome",
    "coverage_error",
    "evaluate",
    "evaluate_grid",
    "evaluate_test_taxels",
    "grid_goals",
    "reach",
    "DaskMissingError",
    "iter_trials",
    "METRICS_COLUMNS",
    "TESTS_COLUMNS",
    "ResultsConflictError",
    "TrialResult",
    "default_results_dir",
    "make_environment",
    "prepare_study_dir",
    "run_experiment",
    "run_study",
    "run_trial",
    "trial_dir",
    "verify_trial",
    "TrialCheck",
    "ResultsError",
    "ResultsLockedError",
    "trial_seed",
    "write_trial",
]
