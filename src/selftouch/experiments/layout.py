"""The results layout: file names and columns, size bounds, errors and trial directory names.

The lowest floor of the results format (:mod:`selftouch.experiments.results`): what every file is
called and holds, how large a file of each kind may be, and what a trial must record to belong to
its experiment (:class:`TrialExpectation`). ``docs/results-format.md`` describes the files.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: Version of this format, recorded in every ``meta.json``; a trial of another version is redone.
FORMAT_VERSION = 2

#: The files of a trial directory, by role.
TRIAL_FILES: dict[str, str] = {
    "config": "config.json",
    "metrics": "metrics.csv",
    "tests": "tests.csv",
    "dataset": "dataset.npz",
    "interest": "interest.npz",
    "modules": "modules.csv",
    "module_tests": "module_tests.csv",
    "choices": "choices.csv",
    "meta": "meta.json",
}
#: Roles every complete trial has (``interest`` only for interest-map strategies; ``modules``,
#: ``module_tests`` and ``choices`` only for modular (whole-body) strategies).
REQUIRED_TRIAL_FILES = ("config", "metrics", "tests", "dataset")

STUDY_FILE = "study.json"
EXPERIMENT_FILE = "experiment.json"
TAXELS_FILE = "taxels.csv"
MODULE_TAXELS_FILE = "module_taxels.csv"
SPACE_FILE = "space.json"
LOCK_FILE = ".lock"

#: Columns of ``metrics.csv``: one row per evaluation checkpoint.
METRICS_COLUMNS = (
    "iteration",
    "movements",
    "touches",
    "cumulative_touches",
    "mre_cm",
    "mre_all_cm",
    "reached_exact",
    "reached_error",
    "unreached",
    "n_targets",
    "eval_repeats",
    "exact_rate",
    "touch_rate",
    "coverage_error_cm",
    "grid_mre_cm",
    "grid_unreached",
    "database_size",
)
#: Columns of ``tests.csv``: one row per checkpoint x test target x try.
TESTS_COLUMNS = (
    "iteration",
    "target",
    "try",
    "target_u",
    "target_v",
    "reached",
    "reached_u",
    "reached_v",
    "error_m",
)
#: Columns of ``modules.csv`` (modular strategies): the metrics of every goal-space module.
MODULES_COLUMNS = ("module", *METRICS_COLUMNS)
#: Columns of ``module_tests.csv`` (modular strategies): the test reaches of every module.
MODULE_TESTS_COLUMNS = ("module", *TESTS_COLUMNS)
#: Columns of a whole-body experiment's ``module_taxels.csv``.
MODULE_TAXELS_COLUMNS = ("module", "taxel", "u", "v", "is_test")
#: Columns of an experiment's ``taxels.csv``.
TAXELS_COLUMNS = ("taxel", "u", "v", "is_test", "reachable")
#: Arrays of ``dataset.npz``.
DATASET_ARRAYS = ("q", "x", "taxel", "goals", "step_touches", "step_movements")
#: Arrays of ``interest.npz``.
INTEREST_ARRAYS = ("iterations", "maps", "low", "high")

_TRIAL_RE = re.compile(r"^trial-(\d{3,})$")

#: The largest ``meta.json`` read (1 MiB; one is about 2 KiB).
MAX_META_BYTES = 1 << 20
#: The largest other JSON record read: ``study.json``, ``experiment.json``, ``space.json``, a
#: trial's ``config.json`` (64 MiB; the paper's study.json is about 100 KiB).
MAX_RECORD_BYTES = 64 << 20
#: The largest CSV table or ``.npz`` archive read (8 GiB; a trial of the largest allowed budget,
#: 10 million iterations of about 120 bytes, writes about 1.2 GiB).
MAX_DATA_BYTES = 8 << 30
#: The deepest nesting of a JSON record (ours nest at most 6 deep).
MAX_JSON_DEPTH = 32
#: The largest ``n_trials`` an experiment record may ask for (``config.MAX_TRIALS``).
MAX_RECORD_TRIALS = 10_000
#: An experiment's directory name as ``study.json`` lists it: one path component, no '..'.
EXPERIMENT_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.@-]{0,254}")


class ResultsError(Exception):
    """A results file or directory cannot be read or written (the message is one line)."""


class ResultsConflictError(ResultsError):
    """A results directory already holds a different experiment or study."""


class ResultsLockedError(ResultsError):
    """Another process is writing into the same results directory."""


def trial_dir(experiment_dir: str | Path, trial: int) -> Path:
    """The directory of trial ``trial``: ``<experiment_dir>/trial-000``."""
    return Path(experiment_dir) / f"trial-{trial:03d}"


def trial_index(directory: str | Path) -> int | None:
    """The trial index of a ``trial-NNN`` directory name, or None for another name."""
    match = _TRIAL_RE.match(Path(directory).name)
    return int(match.group(1)) if match else None


def trial_dirs(experiment_dir: str | Path) -> list[Path]:
    """The ``trial-NNN`` sub-directories of an experiment directory, by trial index."""
    directory = Path(experiment_dir)
    if not directory.is_dir():
        return []
    found = [(trial_index(p), p) for p in directory.iterdir() if p.is_dir() or p.is_symlink()]
    return [p for i, p in sorted((i, p) for i, p in found if i is not None)]


@dataclass(frozen=True)
class TrialExpectation:
    """What a trial of an experiment must record to belong to it.

    Args:
        config_hash: the experiment's config hash (``experiment.json``'s ``hash``).
        n_trials: the experiment's number of trials; seed: its root seed (trial ``i``'s seed is
            ``SeedSequence(seed).spawn(n_trials)[i]``: entropy ``seed``, spawn key ``(i,)``).
    """

    config_hash: str
    n_trials: int
    seed: int


def _record_int(value: Any, name: str, low: int, high: int | None) -> int:
    """An integer field of a record within [low, high]; ResultsError otherwise."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ResultsError(f"its {name} is {value!r}, not an integer")
    if value < low or (high is not None and value > high):
        top = "" if high is None else f" and {high}"
        raise ResultsError(f"its {name} {value} is not between {low}{top}")
    return value


def expectation_of(record: Mapping[str, Any]) -> TrialExpectation:
    """The :class:`TrialExpectation` of an ``experiment.json`` record; ResultsError if malformed."""
    config = record.get("config")
    digest = record.get("hash")
    if not isinstance(config, Mapping) or not isinstance(digest, str):
        raise ResultsError("it lacks a hash or a config table")
    return TrialExpectation(
        config_hash=digest,
        n_trials=_record_int(config.get("n_trials"), "n_trials", 1, MAX_RECORD_TRIALS),
        seed=_record_int(config.get("seed"), "seed", 0, None),
    )
