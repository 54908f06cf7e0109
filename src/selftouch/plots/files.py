"""Read the trial files of one experiment directory, through the results-format module only.

:func:`read_trials` verifies every trial (:func:`~selftouch.experiments.results.verify_trial`)
and reads the files a complete one must have: ``metrics.csv`` and ``tests.csv`` for a single-part
experiment, ``modules.csv``, ``module_tests.csv`` and ``choices.csv`` for a whole-body one. A
damaged or unfinished trial is skipped with one line (:func:`skip_line`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from selftouch.experiments import results as results_format

__all__ = [
    "Frames",
    "skip_line",
    "single_part_files",
    "whole_body_files",
    "read_trials",
    "read_taxel_table",
    "WHOLE_BODY_ROLES",
]

ResultsError = results_format.ResultsError

_BOOLEAN = {True: True, False: False, "True": True, "False": False, "true": True, "false": False}


Frames = dict[str, pd.DataFrame]


def skip_line(check: Any) -> str:
    """The one-line message of a skipped trial (a :class:`TrialCheck` that is not complete)."""
    what = "damaged" if check.status == "damaged" else "unfinished"
    where = f"{check.directory.parent.name}/{check.directory.name}"
    return f"skipped {what} trial {where}: {check.problems[0]}"


def single_part_files(trial: Path) -> Frames:
    """``metrics.csv`` and ``tests.csv`` of a single-part trial."""
    return {
        "metrics": results_format.read_metrics(trial),
        "tests": results_format.read_tests(trial),
    }


def whole_body_files(trial: Path) -> Frames:
    """``modules.csv``, ``module_tests.csv`` and ``choices.csv`` of a whole-body trial (all needed)."""
    out: Frames = {}
    for role, read in (
        ("modules", results_format.read_modules),
        ("module_tests", results_format.read_module_tests),
        ("choices", results_format.read_choices),
    ):
        frame = read(trial)
        if frame is None:
            name = results_format.TRIAL_FILES[role]
            raise ResultsError(f"{trial / name} does not exist (a whole-body trial needs it).")
        out[role] = frame
    return out


def read_trials(
    experiment_dir: Path,
    only: str | None,
    skipped: list[Any],
    warnings: list[str],
    read: Callable[[Path], Frames],
) -> list[tuple[str, Frames]]:
    """(name, files) of every complete trial; the others go to ``skipped``, one line each."""
    trials = []
    expected = results_format.experiment_expectation(experiment_dir)
    for trial_path in results_format.trial_dirs(experiment_dir):
        if only is not None and trial_path.name != only:
            continue
        check = results_format.verify_trial(trial_path, expected)
        if check.status == "complete":
            try:
                files = read(trial_path)
            except ResultsError as exc:
                check = results_format.TrialCheck(trial_path, "damaged", (str(exc),))
            else:
                trials.append((trial_path.name, files))
                continue
        skipped.append(check)
        warnings.append(skip_line(check))
    return trials


def _read_module_taxels(directory: Path) -> pd.DataFrame:
    """A whole-body experiment's ``module_taxels.csv`` (``module, taxel, u, v, is_test``)."""
    return results_format.read_module_taxels(directory)


WHOLE_BODY_ROLES = ("modules", "module_tests", "choices")


def read_taxel_table(directory: Path, *, whole_body: bool) -> pd.DataFrame:
    """An experiment's ``taxels.csv`` (``reachable`` as a nullable boolean), or for a whole-body
    experiment its ``module_taxels.csv``; :class:`ResultsError` when unreadable."""
    if whole_body:
        return _read_module_taxels(directory)
    taxels = results_format.read_taxels(directory)
    return taxels.assign(reachable=taxels["reachable"].map(_BOOLEAN).astype("boolean"))
