"""The ``sensitivity`` study: each strategy at its best inverse-model noise, tuned then confirmed.

A two-stage study, every trial a pure function of (config, seed):

1. **Tuning**: RGB, DGB 15x15 and DGB 32x32 at every noise of :data:`NOISE_GRID` on the paper's
   four settings, :func:`tuning_trials` trials each from the root seed ``seed +``
   :data:`TUNING_SEED_OFFSET` (experiment names end in ``@tuning``).
2. **Confirmation** (created once every tuning trial is complete): per (setting, strategy) the
   noise with the highest mean exact reaches at the final checkpoint of the tuning trials
   (:func:`choose_noise`; ties: the first in grid order), plus the scripts' values
   (:data:`SCRIPTS_NOISE`), and RGB + DO and DGB + DO on low-res skin, all at ``n_trials`` trials
   from the root seed ``seed``: fresh seeds that played no part in the choice.

DO is not swept: with the paper's DO (``x0_noise`` off) CMA-ES starts at the noise-free nearest
neighbour and searches with its own step (0.2 rad), so the inverse-model noise does not enter a
DO trial (a grid over it would repeat one experiment); DO runs once per low-res setting, on the
fresh seeds only.

``study.json`` records the stage, both seeds, which experiments are tuning and which fresh, and the
choice; a re-run resumes either stage (the confirmation is derived again from the tuning trials on
disk, so it is the same).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from selftouch.experiments.config import MAX_TRIALS, ExperimentConfig
from selftouch.experiments.results import (
    EXPERIMENT_FILE,
    ResultsError,
    read_json,
    read_metrics,
    trial_dir,
    verify_trial,
)
from selftouch.experiments.study import StudyConfig
from selftouch.validation import Interval, Options, ParameterError, param

__all__ = [
    "NAME",
    "NOISE_GRID",
    "SCRIPTS_NOISE",
    "SWEPT_STRATEGIES",
    "DO_STRATEGIES",
    "TUNING_SEED_OFFSET",
    "Stage",
    "SensitivityStudy",
    "tuning_trials",
    "tuning_entries",
    "tuning_study",
    "is_sensitivity",
    "choose_noise",
    "stage_of",
    "describe_grid",
]

#: The study preset's name.
NAME = "sensitivity"
#: Inverse-model noises of the tuning stage: (sigma, unit). The rad values span DGB's scripts'
#: 0.05 rad and CMA-ES's 0.2 rad; 0.1 x joint range is RGB's scripts' value.
NOISE_GRID: tuple[tuple[float, str], ...] = (
    (0.02, "rad"),
    (0.05, "rad"),
    (0.1, "rad"),
    (0.2, "rad"),
    (0.4, "rad"),
    (0.1, "range_ratio"),
)
#: The strategies swept over :data:`NOISE_GRID`.
SWEPT_STRATEGIES: tuple[str, ...] = ("rgb", "dgb-15x15", "dgb-32x32")
#: The DO strategies (low-res skin only, as the paper): run at their one configuration.
DO_STRATEGIES: tuple[str, ...] = ("rgb-do", "dgb-do")
#: The 2019 scripts' inverse-model noise of each swept strategy.
SCRIPTS_NOISE: dict[str, tuple[float, str]] = {
    "rgb": (0.1, "range_ratio"),
    "dgb-15x15": (0.05, "rad"),
    "dgb-32x32": (0.05, "rad"),
}
#: The tuning trials' root seed is the study's ``seed`` plus this.
TUNING_SEED_OFFSET = 1000
#: Suffix of the tuning experiments' names.
TUNING_SUFFIX = "@tuning"
_TASKS = [("right", part, res) for part in ("torso", "head") for res in ("low", "high")]


def tuning_trials(n_trials: int) -> int:
    """Tuning trials per grid point for ``n_trials`` confirmation trials: 2/5 of them, at least 2."""
    return max(2, (2 * n_trials) // 5)


def describe_grid() -> str:
    """The grid in words (the study list of ``selftouch study --help``)."""
    noises = ", ".join(
        f"{s:g} rad" if u == "rad" else f"{s:g} x joint range" for s, u in NOISE_GRID
    )
    return (
        f"Each strategy at its best inverse-model noise: RGB, DGB 15x15, DGB 32x32 at noise "
        f"{noises}, right hand -> torso / head x low / high; tuning on 2/5 of --trials trials "
        f"(at least 2) from seed + {TUNING_SEED_OFFSET}, then each strategy at its chosen noise "
        f"and at the scripts' values, and RGB + DO, DGB + DO on low-res (DO does not use the "
        f"inverse noise: not swept), on --trials fresh trials from --seed (default 10 of 1000)."
    )


def tuning_entries() -> list[dict[str, Any]]:
    """The tuning grid as field tables (the study's static list, before seeds and labels)."""
    return [
        {
            "hand": hand,
            "part": part,
            "resolution": res,
            "strategy": strategy,
            "inverse_sigma": sigma,
            "inverse_sigma_unit": unit,
        }
        for hand, part, res in _TASKS
        for strategy in SWEPT_STRATEGIES
        for sigma, unit in NOISE_GRID
    ]


def _as_tuning(config: ExperimentConfig, n_tuning: int | None) -> ExperimentConfig:
    return dataclasses.replace(
        config,
        seed=config.seed + TUNING_SEED_OFFSET,
        n_trials=tuning_trials(config.n_trials) if n_tuning is None else n_tuning,
        label=config.name + TUNING_SUFFIX,
    )


@dataclass(frozen=True, kw_only=True)
class SensitivityStudy(StudyConfig):
    """The tuning stage of the sensitivity study, and how many fresh trials confirm it."""

    confirmation_trials: int = param(
        10, constraint=Interval(int, 1, MAX_TRIALS), doc="Trials per confirmation experiment."
    )
    """Trials per experiment of the confirmation stage (fresh seeds)."""
    with_do: bool = param(
        True, constraint=Options((False, True)), doc="Confirm RGB + DO, DGB + DO."
    )
    """Whether the confirmation stage runs RGB + DO and DGB + DO on low-res skin."""


def tuning_study(
    *,
    tasks: Sequence[str] | None = None,
    n_tuning: int | None = None,
    with_do: bool = True,
    **changes: Any,
) -> SensitivityStudy:
    """The tuning stage of the study; ``changes`` are as for a confirmation experiment (``n_trials``
    is the confirmation's, ``seed`` the fresh root seed); ``tasks`` (e.g. ``["right-torso-low"]``)
    keeps only those tasks, ``n_tuning`` sets the tuning trials (default :func:`tuning_trials`),
    ``with_do=False`` leaves DO out of the confirmation."""
    configs = [ExperimentConfig(**{**entry, **changes}) for entry in tuning_entries()]
    if tasks is not None:
        configs = [c for c in configs if c.task_name in tasks]
        if not configs:
            raise ParameterError(f"tasks {list(tasks)!r} match no task of the study.")
    # the toy body has one task per resolution: keep one experiment per name
    tuning = {c.name: c for c in (_as_tuning(c, n_tuning) for c in configs)}
    return SensitivityStudy(
        name=NAME,
        experiments=tuple(tuning.values()),
        confirmation_trials=configs[0].n_trials,
        with_do=with_do,
    )


def is_sensitivity(study: StudyConfig) -> bool:
    """Whether ``study`` is the tuning stage of the sensitivity study."""
    return isinstance(study, SensitivityStudy)


def _key(config: ExperimentConfig) -> str:
    return f"{config.task_name}__{config.strategy}"


def _final_exact(directory: Path, trials: Sequence[int]) -> float | None:
    """Mean exact reaches at the last checkpoint over ``trials``; None if any is unfinished."""
    values = []
    for t in trials:
        d = trial_dir(directory, t)
        if not verify_trial(d).complete:
            return None
        try:
            metrics = read_metrics(d)
        except ResultsError:
            return None
        last = metrics[metrics["iteration"] == metrics["iteration"].max()]
        values.append(float(last["reached_exact"].iloc[-1]))
    return float(np.mean(values))


def choose_noise(
    tuning: StudyConfig, out: str | Path, trials: Sequence[int] | None = None
) -> dict[str, dict[str, Any]] | None:
    """Per ``<task>__<strategy>``: the tuning means per noise and the chosen noise (the highest
    mean exact reaches at the final checkpoint; ties: the first in grid order); None while a
    tuning trial is missing. ``trials``: the tuning trials to use (default: all of them)."""
    out = Path(out)
    means: dict[str, list[tuple[float, str, float]]] = {}
    for e in tuning.experiments:
        directory = out / e.name
        try:
            record = read_json(directory / EXPERIMENT_FILE)
        except ResultsError:
            return None
        if not isinstance(record, dict) or record.get("hash") != e.hash:
            return None
        mean = _final_exact(directory, range(e.n_trials) if trials is None else trials)
        if mean is None:
            return None
        assert e.inverse_sigma is not None and e.inverse_sigma_unit is not None
        means.setdefault(_key(e), []).append((e.inverse_sigma, e.inverse_sigma_unit, mean))
    choice: dict[str, dict[str, Any]] = {}
    for key, rows in means.items():
        best = max(range(len(rows)), key=lambda i: (rows[i][2], -i))
        choice[key] = {
            "sigma": rows[best][0],
            "unit": rows[best][1],
            "tuning_means": [{"sigma": s, "unit": u, "reached_exact": m} for s, u, m in rows],
        }
    return choice


@dataclass(frozen=True)
class Stage:
    """A stage of a staged study: what to run now and what ``study.json`` records about it.

    Attributes:
        study: the experiments of this stage (the confirmation stage includes the tuning ones).
        record: extra ``study.json`` entries (the ``sensitivity`` table).
        replaces: hashes of earlier stages whose ``study.json`` this stage may overwrite.
        final: whether no stage follows.
    """

    study: StudyConfig
    record: dict[str, Any]
    replaces: tuple[str, ...]
    final: bool


def stage_of(tuning: SensitivityStudy, out: str | Path) -> Stage:
    """The stage of the sensitivity study in ``out``: tuning until every tuning trial is complete,
    then the confirmation on fresh seeds."""
    first = tuning.experiments[0]
    fresh_seed = first.seed - TUNING_SEED_OFFSET
    record: dict[str, Any] = {
        "tuning_seed": first.seed,
        "fresh_seed": fresh_seed,
        "tuning": [e.name for e in tuning.experiments],
        "grid": [{"sigma": s, "unit": u} for s, u in NOISE_GRID],
        "scripts": {k: {"sigma": s, "unit": u} for k, (s, u) in SCRIPTS_NOISE.items()},
    }
    choice = choose_noise(tuning, out)
    if choice is None:
        return Stage(tuning, {**record, "stage": "tuning"}, (), False)
    n = tuning.confirmation_trials
    fresh: dict[str, ExperimentConfig] = {}
    for e in tuning.experiments:
        picked = choice[_key(e)]
        scripts = SCRIPTS_NOISE[e.strategy]
        for sigma, unit in ((picked["sigma"], picked["unit"]), scripts):
            if (e.inverse_sigma, e.inverse_sigma_unit) == (sigma, unit):
                c = dataclasses.replace(e, seed=fresh_seed, label=None, n_trials=n)
                fresh.setdefault(c.name, c)
    for e in tuning.experiments:
        if tuning.with_do and e.resolution == "low" and e.strategy == "rgb":
            for strategy in DO_STRATEGIES:
                c = dataclasses.replace(
                    e,
                    strategy=strategy,
                    seed=fresh_seed,
                    label=None,
                    n_trials=n,
                    inverse_sigma=None,
                    inverse_sigma_unit=None,
                )
                fresh.setdefault(c.name, c)
    full = StudyConfig(name=NAME, experiments=(*tuning.experiments, *fresh.values()))
    record = {**record, "stage": "fresh", "fresh": list(fresh), "choice": choice}
    return Stage(full, record, (tuning.hash,), True)
