"""Read a results directory into pandas DataFrames, through the results-format module only.

Figures and reports are made from these files only, never from live objects, so every figure can
be redrawn from disk. Every file is read by :mod:`selftouch.experiments.results` (the one module
that names and writes them), so the reader reads exactly what the writer wrote. A *results
directory* is a study (``study.json``), one experiment (``experiment.json`` and ``trial-NNN/``) or
one trial directory.

Only complete trials are used (:func:`~selftouch.experiments.results.verify_trial`: every file
listed in ``meta.json`` present with its sha256). A damaged or unfinished trial is skipped with
one line in :attr:`Results.warnings` and counted in :attr:`Results.skipped`.

What an experiment is (its task, strategy family, variant) comes from the config fields of
``experiment.json``, never from parsing its name. Whole-body experiments (``part =
"whole-body"``) are kept out of the single-part tables (:attr:`Results.experiments`,
``metrics``, ``tests``, ``taxels``: their ``metrics.csv`` sums the modules and their ``tests.csv``
and ``taxels.csv`` are empty): they are listed in :attr:`Results.whole_body`, with the rows of
their ``modules.csv``, ``module_tests.csv``, ``choices.csv`` and ``module_taxels.csv``; their
variants are computed among themselves.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments import results as results_format
from selftouch.experiments.config import STRATEGY_OVERRIDES, WHOLE_BODY

from .experiment import Experiment
from .files import (
    WHOLE_BODY_ROLES,
    read_taxel_table,
    read_trials,
    single_part_files,
    whole_body_files,
)
from .files import skip_line as skip_line
from .labels import (
    NOISE_FIELDS,
    modular_sort_key,
    modular_strategy_label,
    noise_of_strategy,
    noise_text,
    setting_label,
    strategy_label,
    strategy_sort_key,
    variant_key,
)

__all__ = [
    "ResultsError",
    "Experiment",
    "Results",
    "load_results",
    "IDENTITY_FIELDS",
    "STRATEGY_OVERRIDES",
    "skip_line",
]

ResultsError = results_format.ResultsError

#: Config fields that say *what* an experiment is; every other field that differs between the
#: experiments of a results directory makes a *variant* (a separate setting of the report).
IDENTITY_FIELDS = ("label", "strategy", "body", "hand", "part", "resolution", "n_trials", "seed")


def _trial_number(name: str) -> int:
    index = results_format.trial_index(name)
    return -1 if index is None else index


@dataclass(eq=False)
class Results:
    """A results directory read into DataFrames.

    Attributes:
        root: the directory given.
        kind: ``"study"``, ``"experiment"`` or ``"trial"``.
        experiments: the experiments with at least one complete trial, by setting then paper order.
        metrics: every checkpoint of every complete trial: the columns of ``metrics.csv`` plus
            ``experiment``, ``task``, ``setting``, ``strategy``, ``trial`` (int) and
            ``touches_per_100`` (touching movements per 100 iterations of the interval).
        tests: every row of every ``tests.csv`` plus ``experiment``, ``task``, ``setting``,
            ``strategy``, ``trial``.
        taxels: every ``taxels.csv`` row plus ``experiment``; ``reachable`` is a nullable boolean,
            also true where an evaluation try of the same task touched the taxel
            (``<NA>``: unknown).
        skipped: the damaged or unfinished trials left out (:class:`TrialCheck` records), of
            single-part and whole-body experiments.
        warnings: what was skipped or missing, one line each.
        study: ``study.json`` (empty for an experiment or trial directory).
        whole_body: the whole-body experiments with at least one complete trial, by setting then
            module-selection policy (AMB, random, fixed).
        modules: every ``modules.csv`` row of their complete trials (the metrics of every module)
            plus ``experiment``, ``task``, ``setting``, ``strategy``, ``trial``.
        module_tests: every ``module_tests.csv`` row, tagged the same way.
        choices: every ``choices.csv`` row (the module chosen at each iteration), tagged the same.
        module_taxels: every ``module_taxels.csv`` row (``module, taxel, u, v, is_test``) plus
            ``experiment``.
    """

    root: Path
    kind: str
    experiments: list[Experiment]
    metrics: pd.DataFrame
    tests: pd.DataFrame
    taxels: pd.DataFrame
    skipped: list[Any] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    study: dict[str, Any] = field(default_factory=dict)
    whole_body: list[Experiment] = field(default_factory=list)
    modules: pd.DataFrame = field(default_factory=pd.DataFrame)
    module_tests: pd.DataFrame = field(default_factory=pd.DataFrame)
    choices: pd.DataFrame = field(default_factory=pd.DataFrame)
    module_taxels: pd.DataFrame = field(default_factory=pd.DataFrame)
    _datasets: dict[tuple[str, str], dict[str, np.ndarray] | None] = field(default_factory=dict)
    _goals: pd.DataFrame | None = None

    # -- look-ups ------------------------------------------------------------------------------
    @property
    def settings(self) -> list[str]:
        """Setting keys in a stable order."""
        return list(dict.fromkeys(e.setting for e in self.experiments))

    @property
    def whole_body_settings(self) -> list[str]:
        """Setting keys of the whole-body experiments, in a stable order."""
        return list(dict.fromkeys(e.setting for e in self.whole_body))

    def whole_body_of(self, setting: str) -> list[Experiment]:
        """Whole-body experiments of one setting, AMB first."""
        return [e for e in self.whole_body if e.setting == setting]

    @property
    def strategies(self) -> list[str]:
        """All strategy names of the results, in paper order (fixes each strategy's colour)."""
        return sorted({e.strategy for e in self.experiments}, key=strategy_sort_key)

    @property
    def skipped_counts(self) -> dict[str, int]:
        """Skipped trials by status, e.g. ``{"damaged": 1, "incomplete": 3}``."""
        counts: dict[str, int] = {}
        for check in self.skipped:
            counts[check.status] = counts.get(check.status, 0) + 1
        return counts

    @property
    def n_trials(self) -> int:
        """Complete trials read (single-part and whole-body)."""
        return sum(len(e.trials) for e in [*self.experiments, *self.whole_body])

    def without(self, drop: Callable[[Experiment], bool]) -> Results:
        """A view of these results without the single-part experiments ``drop`` selects."""
        return dataclasses.replace(self, experiments=[e for e in self.experiments if not drop(e)])

    def experiments_of(self, setting: str) -> list[Experiment]:
        """Experiments of one setting, in paper order of their strategies."""
        return [e for e in self.experiments if e.setting == setting]

    def experiment(self, name: str) -> Experiment:
        """The experiment called ``name``."""
        for e in self.experiments:
            if e.name == name:
                return e
        names = ", ".join(e.name for e in self.experiments)
        raise KeyError(f"No experiment {name!r}. Available experiments: {names}.")

    def setting_label(self, setting: str) -> str:
        """Human label of a setting key (single-part or whole-body)."""
        every = [*self.experiments, *self.whole_body]
        return next((e.setting_label for e in every if e.setting == setting), setting)

    def notes_of(self, setting: str) -> list[str]:
        """Stand-in notes of a setting (fast mode, stand-in test set), without repeats."""
        notes: dict[str, None] = {}
        for e in [*self.experiments_of(setting), *self.whole_body_of(setting)]:
            notes.update(dict.fromkeys(e.notes))
        return list(notes)

    # -- per-trial arrays ----------------------------------------------------------------------
    def dataset(self, experiment: Experiment, trial: str) -> dict[str, np.ndarray] | None:
        """``dataset.npz`` of one trial; None (and a warning) when unreadable."""
        key = (experiment.name, trial)
        if key not in self._datasets:
            try:
                self._datasets[key] = results_format.read_dataset(experiment.path / trial)
            except ResultsError as exc:
                self.warnings.append(f"{exc} Skipped in the figures that need it.")
                self._datasets[key] = None
        return self._datasets[key]

    @property
    def goals(self) -> pd.DataFrame:
        """Every goal of every complete trial (steps without a goal dropped).

        Columns: ``experiment, setting, strategy, trial, step, goal_u, goal_v`` (m).
        """
        if self._goals is None:
            cols = ["experiment", "setting", "strategy", "trial", "step", "goal_u", "goal_v"]
            frames = []
            for e in self.experiments:
                for t in e.trials:
                    data = self.dataset(e, t)
                    if data is None:
                        continue
                    g = np.asarray(data["goals"], dtype=float).reshape(-1, 2)
                    steps = np.flatnonzero(np.all(np.isfinite(g), axis=1))
                    frames.append(
                        pd.DataFrame(
                            {
                                "experiment": e.name,
                                "setting": e.setting,
                                "strategy": e.strategy,
                                "trial": _trial_number(t),
                                "step": steps,
                                "goal_u": g[steps, 0],
                                "goal_v": g[steps, 1],
                            }
                        )
                    )
            self._goals = (
                pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=cols)
            )
        return self._goals

    def interest(self, experiment: Experiment) -> list[dict[str, np.ndarray]]:
        """``interest.npz`` of every complete trial that has one (``[]`` for other strategies)."""
        out = []
        for t in experiment.trials:
            try:
                data = results_format.read_interest(experiment.path / t)
            except ResultsError as exc:
                self.warnings.append(f"{exc} Skipped in the interest maps.")
                continue
            if data is not None and np.ndim(data["maps"]) == 3:
                out.append(data)
        return out

    def taxels_of(self, experiment: Experiment) -> pd.DataFrame:
        """``taxels.csv`` of an experiment (``taxel, u, v, is_test, reachable``)."""
        if self.taxels.empty:
            return self.taxels
        return self.taxels[self.taxels["experiment"] == experiment.name]


# --------------------------------------------------------------------------------------------------
# loading


def _kind_and_experiment_dirs(root: Path) -> tuple[str, list[Path], dict[str, Any]]:
    """The kind of results directory, its experiment directories and its ``study.json``."""
    experiment_file, study_file = results_format.EXPERIMENT_FILE, results_format.STUDY_FILE
    if results_format.trial_index(root) is not None and (root.parent / experiment_file).is_file():
        return "trial", [root.parent], {}
    if (root / experiment_file).is_file():
        return "experiment", [root], {}
    if (root / study_file).is_file():
        study = results_format.read_study(root)
        return "study", [root / str(n) for n in study["experiments"]], study
    return "study", sorted(p for p in root.iterdir() if (p / experiment_file).is_file()), {}


def _normal(value: Any) -> str:
    return json.dumps(value, sort_keys=True)


def _variants(configs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per config, the non-identity fields whose value differs between the configs (not the
    inverse noise when each strategy has its own: :func:`~.labels.noise_of_strategy`)."""
    own = noise_of_strategy(configs, _task_key)
    identity = (*IDENTITY_FIELDS, *NOISE_FIELDS) if own else IDENTITY_FIELDS
    keys = list(dict.fromkeys(k for c in configs for k in c if k not in identity))
    varying = [k for k in keys if len({_normal(c.get(k)) for c in configs}) > 1]
    return [{k: c.get(k) for k in varying} for c in configs]


def _variant_order(variant: dict[str, Any]) -> tuple[Any, ...]:
    return tuple(
        (0, float(v), "")
        if isinstance(v, int | float) and not isinstance(v, bool)
        else (1, 0.0, _normal(v))
        for v in variant.values()
    )


def _tag(df: pd.DataFrame, e: Experiment, trial: str) -> pd.DataFrame:
    tags = {"experiment": e.name, "task": e.task, "setting": e.setting, "strategy": e.strategy}
    return df.assign(**tags, trial=_trial_number(trial))[[*tags, "trial", *df.columns]]


def _task_key(config: dict[str, Any]) -> str:
    if config.get("part") == WHOLE_BODY:
        prefix = "toy-" if config.get("body") == "toy" else ""
        return f"{prefix}whole-body-{config.get('resolution')}"
    if config.get("body") == "toy":
        return f"toy-{config.get('resolution')}"
    if config.get("body") == "icub":
        return f"icub-{config.get('part')}"
    return f"{config.get('hand')}-{config.get('part')}-{config.get('resolution')}"


#: How ``taxels.csv``'s reachable column reads back (an empty cell: unknown).
def _experiment(
    d: Path, data: dict[str, Any], space: dict[str, Any], variant: dict[str, Any], trials: list[str]
) -> Experiment:
    config = dict(data["config"])
    strategy_config = dict(data.get("strategy") or {})
    task = _task_key(config)
    strategy = str(config.get("strategy"))
    if config.get("part") == WHOLE_BODY:
        inner = str((strategy_config.get("module_strategy") or {}).get("name") or "")
        label = modular_strategy_label(str(strategy_config.get("selection") or ""), inner)
    else:
        label = strategy_label(strategy)
        if not any(f in variant for f in NOISE_FIELDS) and noise_text(config) is not None:
            label = f"{label} ({noise_text(config)})"  # the strategy at its own noise
    return Experiment(
        name=str(data["name"]),
        path=d,
        task=task,
        setting=task + variant_key(variant),
        setting_label=setting_label(config, variant),
        strategy=strategy,
        strategy_label=label,
        config=config,
        strategy_config=strategy_config,
        variant=variant,
        space=space,
        trials=tuple(trials),
    )


def _concat(frames: list[pd.DataFrame], columns: list[str]) -> pd.DataFrame:
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=columns)


_TAGS = ["experiment", "task", "setting", "strategy", "trial"]


def load_results(results_dir: str | Path) -> Results:
    """Read a study, experiment or trial directory.

    Args:
        results_dir: the directory printed by ``selftouch run`` / ``selftouch study``, one of its
            experiment directories, or one trial directory.

    Returns:
        The :class:`Results`, with DataFrames of every complete trial (whole-body experiments
        apart: :attr:`Results.whole_body`).

    Raises:
        ResultsError: the directory does not exist or holds no complete trial (one line).
    """
    root = Path(results_dir)
    if not root.is_dir():
        raise ResultsError(
            f"RESULTS directory '{results_dir}' does not exist. Run `selftouch run` first."
        )
    kind, dirs, study = _kind_and_experiment_dirs(root)
    reading = _Reading(only=root.name if kind == "trial" else None)
    records = reading.records(dirs)
    experiments = reading.experiments(records[False], whole_body=False)
    whole = reading.experiments(records[True], whole_body=True)
    if not experiments and not whole:
        skipped = reading.skipped
        why = f"{len(skipped)} damaged or unfinished skipped" if skipped else "no meta.json found"
        raise ResultsError(
            f"RESULTS directory '{results_dir}' has no complete trials ({why}). "
            "Run `selftouch run` first."
        )
    _sort(experiments, lambda e: strategy_sort_key(e.strategy))
    _sort(whole, lambda e: modular_sort_key(e.selection, e.module_strategy))
    frames = reading.frames
    tests = _concat(frames["tests"], [*_TAGS, *results_format.TESTS_COLUMNS])
    taxels = _concat(frames["taxels"], [*results_format.TAXELS_COLUMNS, "experiment"])
    return Results(
        root=root,
        kind=kind,
        experiments=experiments,
        metrics=_metrics(frames["metrics"]),
        tests=tests,
        taxels=taxels,
        skipped=reading.skipped,
        warnings=[*reading.warnings, *_touched_unreachable(taxels, tests, experiments)],
        study=study,
        whole_body=whole,
        modules=_concat(frames["modules"], [*_TAGS, *results_format.MODULES_COLUMNS]),
        module_tests=_concat(
            frames["module_tests"], [*_TAGS, *results_format.MODULE_TESTS_COLUMNS]
        ),
        choices=_concat(frames["choices"], [*_TAGS, "iteration", "module"]),
        module_taxels=_concat(frames["module_taxels"], []),
    )


_Record = tuple[Path, dict[str, Any], dict[str, Any]]


class _Reading:
    """The experiments of one results directory as they are read: their frames, what was skipped.

    A single-part experiment's trials are read from ``metrics.csv`` and ``tests.csv``, a
    whole-body one's from its modules' files (``modules.csv``, ``module_tests.csv``,
    ``choices.csv``): each kind from its own files, never one from the other's.
    """

    def __init__(self, only: str | None) -> None:
        self.only = only
        self.warnings: list[str] = []
        self.skipped: list[Any] = []
        self.frames: dict[str, list[pd.DataFrame]] = {
            k: [] for k in ("metrics", "tests", "taxels", *WHOLE_BODY_ROLES, "module_taxels")
        }

    def records(self, dirs: list[Path]) -> dict[bool, list[_Record]]:
        """The readable experiment records, single-part (False) and whole-body (True)."""
        read: dict[bool, list[_Record]] = {False: [], True: []}
        for d in dirs:
            try:
                data, space = results_format.read_experiment(d), results_format.read_space(d)
            except ResultsError as exc:
                self.warnings.append(f"{exc} Experiment {d.name} skipped.")
            else:
                read[dict(data["config"]).get("part") == WHOLE_BODY].append((d, data, space))
        return read

    def experiments(self, group: list[_Record], *, whole_body: bool) -> list[Experiment]:
        """The experiments of one kind with a complete trial; their frames are kept."""
        found = []
        variants = _variants([data["config"] for _, data, _ in group])
        reader = whole_body_files if whole_body else single_part_files
        for (d, data, space), variant in zip(group, variants, strict=True):
            trials = read_trials(d, self.only, self.skipped, self.warnings, reader)
            if not trials:
                continue
            e = _experiment(d, data, space, variant, [t for t, _ in trials])
            found.append(e)
            for t, files in trials:
                for role, frame in files.items():
                    self.frames[role].append(_tag(frame, e, t))
            try:
                taxels = read_taxel_table(d, whole_body=whole_body)
            except ResultsError as exc:
                self.warnings.append(f"{exc} Taxel layers left out of the figures.")
            else:
                role = "module_taxels" if whole_body else "taxels"
                self.frames[role].append(taxels.assign(experiment=e.name))
        return found


def _metrics(frames: list[pd.DataFrame]) -> pd.DataFrame:
    """Every checkpoint of every single-part trial, with ``touches_per_100``."""
    metrics = _concat(frames, [*_TAGS, *results_format.METRICS_COLUMNS])
    metrics = metrics.sort_values(["experiment", "trial", "iteration"], kind="stable")
    interval = metrics.groupby(["experiment", "trial"])["iteration"].diff()
    interval = interval.fillna(metrics["iteration"]).where(lambda s: s > 0)
    metrics["touches_per_100"] = metrics["touches"] * 100.0 / interval
    return metrics.reset_index(drop=True)


def _touched_unreachable(
    taxels: pd.DataFrame, tests: pd.DataFrame, experiments: list[Experiment]
) -> list[str]:
    """One warning per experiment whose evaluation tries touched a taxel that ``taxels.csv`` (the
    shipped reachability table) marks never touched: the table is then incomplete."""
    if taxels.empty or tests.empty:
        return []
    out = []
    hit = tests[tests["reached"] >= 0]
    for e in experiments:
        rows = taxels[taxels["experiment"] == e.name]
        never = set(rows.loc[rows["reachable"].astype("boolean").eq(False).fillna(False), "taxel"])
        seen = set(hit.loc[hit["experiment"] == e.name, "reached"].astype(int))
        if bad := sorted(int(t) for t in seen & {int(t) for t in never}):
            icub = getattr(e, "body", None) == "icub"
            script = "icub_reachability.py" if icub else "reachability.py"
            out.append(
                f"Experiment {e.name}: evaluation tries touched taxels {bad}, which the "
                "reachability table marks never touched; the table is incomplete (regenerate it "
                f"with benchmarks/{script})."
            )
    return out


def _sort(experiments: list[Experiment], strategy_key: Callable[[Experiment], Any]) -> None:
    """Sort in place: by task (first seen), variant, then ``strategy_key``."""
    order = {t: i for i, t in enumerate(dict.fromkeys(e.task for e in experiments))}
    experiments.sort(key=lambda e: (order[e.task], _variant_order(e.variant), strategy_key(e)))
