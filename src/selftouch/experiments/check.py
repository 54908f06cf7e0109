"""``selftouch check``: verify a results tree against the checksums its trials record.

It is a gate: :func:`exit_code` is :data:`EXIT_COMPLETE` (0) only when every trial the configs ask
for is complete, :data:`EXIT_DAMAGED` (1) when a trial or record is damaged (also a copied or forged
trial, or a file that is not a regular file), :data:`EXIT_INCOMPLETE` (3) when nothing is damaged
but a trial is missing or unfinished (or the tree expects no trial at all); 2 is a directory that
is not a results tree.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from selftouch.experiments.results import (
    EXPERIMENT_FILE,
    STUDY_FILE,
    TRIAL_FILES,
    ResultsError,
    TrialCheck,
    expectation_of,
    read_experiment,
    read_study,
    trial_dirs,
    verify_trial,
)

__all__ = [
    "ExperimentCheck",
    "CheckReport",
    "check_results",
    "format_check",
    "exit_code",
    "EXIT_COMPLETE",
    "EXIT_DAMAGED",
    "EXIT_INCOMPLETE",
]

#: Exit status of ``selftouch check``: every expected trial complete.
EXIT_COMPLETE = 0
#: Exit status: something is damaged (a changed, copied, forged or unreadable trial or record).
EXIT_DAMAGED = 1
#: Exit status: nothing damaged, but a trial is missing or unfinished (or none is expected).
EXIT_INCOMPLETE = 3


@dataclass(frozen=True)
class ExperimentCheck:
    """The trials of one experiment directory, by state.

    Args:
        name: the experiment name; directory: its directory.
        expected: trials its config asks for (None if its experiment.json is unreadable).
        trials: the check of every trial directory present.
        missing: trial indices the config asks for that have no directory.
    """

    name: str
    directory: Path
    expected: int | None
    trials: tuple[TrialCheck, ...]
    missing: tuple[int, ...] = ()

    def count(self, status: str) -> int:
        """Trials in ``status`` (complete, damaged, incomplete)."""
        return sum(1 for t in self.trials if t.status == status)


@dataclass(frozen=True)
class CheckReport:
    """The check of a results tree."""

    root: Path
    experiments: tuple[ExperimentCheck, ...]
    problems: tuple[str, ...] = field(default=())

    @property
    def damaged(self) -> int:
        """Damaged trials (and unreadable experiment records) over the whole tree."""
        return sum(e.count("damaged") for e in self.experiments) + len(self.problems)

    @property
    def incomplete(self) -> int:
        """Trials expected but missing or unfinished, plus experiments of unknown size."""
        return sum(
            e.count("incomplete") + len(e.missing) + (e.expected is None) for e in self.experiments
        )

    @property
    def expected(self) -> int:
        """Trials the configs ask for (those of known size)."""
        return sum(e.expected or 0 for e in self.experiments)


def _check_experiment(directory: Path) -> tuple[ExperimentCheck, list[str]]:
    problems: list[str] = []
    expected: int | None = None
    expectation = None
    name = directory.name
    try:
        record = read_experiment(directory)
        expectation = expectation_of(record)
        name = str(record["name"])
        expected = expectation.n_trials
    except ResultsError as error:
        problems.append(f"{directory / EXPERIMENT_FILE}: {error}")
    checks = tuple(verify_trial(d, expectation) for d in trial_dirs(directory))
    present = {int(c.directory.name.split("-")[1]) for c in checks}
    missing = tuple(i for i in range(expected or 0) if i not in present)
    return ExperimentCheck(name, directory, expected, checks, missing), problems


def check_results(path: str | Path) -> CheckReport:
    """Check a study, an experiment or a single trial directory."""
    root = Path(path)
    if not root.is_dir():
        raise ResultsError(f"{root} is not a results directory.")
    if os.path.lexists(root / TRIAL_FILES["meta"]) or os.path.lexists(root / TRIAL_FILES["config"]):
        check = verify_trial(root)
        experiment = ExperimentCheck(root.parent.name, root.parent, 1, (check,))
        return CheckReport(root, (experiment,))
    if (root / EXPERIMENT_FILE).exists() or trial_dirs(root):
        experiment, found = _check_experiment(root)
        return CheckReport(root, (experiment,), tuple(found))
    if not (root / STUDY_FILE).exists():
        raise ResultsError(f"{root} holds no study.json, experiment.json or trial directories.")
    problems: list[str] = []
    names: list[str] = []
    try:
        names = [str(n) for n in read_study(root)["experiments"]]
    except ResultsError as error:
        problems.append(str(error))
        names = sorted(p.name for p in root.iterdir() if (p / EXPERIMENT_FILE).exists())
    experiments = []
    for name in names:
        directory = root / name
        if directory.is_symlink():
            problems.append(f"{directory}: listed in study.json but a symbolic link")
            continue
        if not directory.is_dir():
            problems.append(f"{directory}: listed in study.json but missing")
            continue
        experiment, found = _check_experiment(directory)
        experiments.append(experiment)
        problems.extend(found)
    return CheckReport(root, tuple(experiments), tuple(problems))


def format_check(report: CheckReport) -> str:
    """The report as text: one line per experiment, then one per damaged trial and problem."""
    lines = [f"{report.root.resolve()}"]
    width = max((len(e.name) for e in report.experiments), default=10)
    for e in report.experiments:
        expected = "?" if e.expected is None else str(e.expected)
        lines.append(
            f"  {e.name:<{width}}  complete {e.count('complete')}/{expected}, "
            f"damaged {e.count('damaged')}, unfinished {e.count('incomplete')}, "
            f"missing {len(e.missing)}"
        )
    for e in report.experiments:
        for t in e.trials:
            if t.status == "damaged":
                lines.append(f"  damaged: {t.describe()}")
    for problem in report.problems:
        lines.append(f"  problem: {problem}")
    total = sum(e.count("complete") for e in report.experiments)
    verdict = "damaged results found" if report.damaged else "no damage found"
    code = exit_code(report)
    if code == EXIT_INCOMPLETE:
        verdict += "; incomplete" + (
            "" if report.expected else " (no trial expected: not a finished selftouch study)"
        )
    lines.append(f"{total} complete trials; {verdict}")
    return "\n".join(lines)


def exit_code(report: CheckReport) -> int:
    """The exit status of ``selftouch check`` for ``report`` (see the module doc)."""
    if report.damaged:
        return EXIT_DAMAGED
    if report.incomplete or not report.expected:
        return EXIT_INCOMPLETE
    return EXIT_COMPLETE
