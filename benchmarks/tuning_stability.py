"""How many tuning trials the sensitivity study's noise choice needs, from a finished study.

Usage: python benchmarks/tuning_stability.py RESULTS [--tuning 1 2 3]

RESULTS is the directory of a finished ``selftouch study sensitivity`` (default 10 fresh trials, 4
tuning trials per grid point). For each smaller number of tuning trials ``k`` (the first ``k`` of
the 4: the trial seeds do not depend on how many trials an experiment has), the script chooses
each (setting, strategy)'s noise as the study does (``sensitivity.choose_noise``) and prints:

- ``same_choice``: how many of the 12 choices equal the study's (4 trials);
- ``cost``: the study's trial-seconds (sum of ``meta.json`` ``timings.seconds``) with the tuning
  stage scaled to ``k`` trials, and the share of the measured total; first, the measured
  trial-seconds per stage (tuning, fresh goal babbling, fresh DO).

The last line is JSON with these figures per ``k``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from selftouch.experiments.layout import trial_dir
from selftouch.experiments.reading import read_metrics
from selftouch.experiments.sensitivity import (
    DO_STRATEGIES,
    TUNING_SUFFIX,
    choose_noise,
    tuning_study,
)
from selftouch.experiments.study import StudyConfig


def _final_exact(directory: Path, trials: range) -> float:
    """Mean exact reaches at the last checkpoint over ``trials`` of an experiment directory."""
    values = []
    for t in trials:
        metrics = read_metrics(trial_dir(directory, t))
        values.append(float(metrics["reached_exact"].iloc[-1]))
    return float(np.mean(values))


def _trial_seconds(results: Path) -> dict[str, list[float]]:
    """Trial-seconds of every trial, per stage: ``tuning``, ``fresh`` goal babbling, ``do``."""
    stages: dict[str, list[float]] = {"tuning": [], "fresh": [], "do": []}
    for meta in sorted(results.glob("*/trial-*/meta.json")):
        record = json.loads(meta.read_text())
        name = meta.parent.parent.name
        config = json.loads((meta.parent / "config.json").read_text())
        stage = (
            "tuning"
            if name.endswith(TUNING_SUFFIX)
            else "do"
            if config["config"]["strategy"] in DO_STRATEGIES
            else "fresh"
        )
        stages[stage].append(float(record["timings"]["seconds"]))
    return stages


def _choices(full: StudyConfig, results: Path, trials: range) -> dict[str, tuple[float, str]]:
    """Per ``<task>__<strategy>``, the noise with the highest mean exact reaches over ``trials``
    (ties: the first in grid order, as ``sensitivity.choose_noise``)."""
    means: dict[str, list[tuple[float, tuple[float, str]]]] = {}
    for e in full.experiments:
        assert e.inverse_sigma is not None and e.inverse_sigma_unit is not None
        mean = _final_exact(results / e.name, trials)
        means.setdefault(f"{e.task_name}__{e.strategy}", []).append(
            (mean, (e.inverse_sigma, e.inverse_sigma_unit))
        )
    return {
        key: rows[max(range(len(rows)), key=lambda i: (rows[i][0], -i))][1]
        for key, rows in means.items()
    }


def main() -> None:
    """Print the choice's stability and cost per number of tuning trials."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    parser.add_argument("--tuning", type=int, nargs="+", default=[1, 2, 3])
    args = parser.parse_args()
    record = json.loads((args.results / "study.json").read_text())["sensitivity"]
    full = tuning_study(n_trials=10, seed=record["fresh_seed"])
    n_full = full.experiments[0].n_trials
    stored = choose_noise(full, args.results)
    if stored is None:
        raise SystemExit(f"{args.results}: the tuning stage is not complete.")
    reference = _choices(full, args.results, range(n_full))
    assert reference == {k: (v["sigma"], v["unit"]) for k, v in stored.items()}, "rule differs"
    stages = _trial_seconds(args.results)
    tuning_s, other_s = sum(stages["tuning"]), sum(stages["fresh"]) + sum(stages["do"])
    out: dict[str, dict[str, float]] = {
        stage: {
            "trials": len(v),
            "trial_seconds": round(sum(v)),
            "median": round(float(np.median(v)), 1),
        }
        for stage, v in stages.items()
    }
    print(
        f"{len(reference)} choices at {n_full} tuning trials; trial-seconds {tuning_s + other_s:.0f}"
    )
    for stage, figures in out.items():
        print(
            f"  {stage}: {figures['trials']} trials, {figures['trial_seconds']} trial-s, median {figures['median']} s"
        )
    for k in sorted(set(args.tuning)):
        if not 1 <= k <= n_full:
            raise SystemExit(f"--tuning: each value must be in [1, {n_full}]; got {k}.")
        choice = _choices(full, args.results, range(k))
        same = sum(choice[key] == ref for key, ref in reference.items())
        cost = other_s + tuning_s * k / n_full
        out[f"k={k}"] = {
            "same_choice": same,
            "cost_trial_seconds": round(cost),
            "cost_share": round(cost / (tuning_s + other_s), 3),
        }
        print(
            f"k={k}: same choice {same}/{len(reference)}, cost {cost:.0f} trial-s "
            f"({out[f'k={k}']['cost_share']:.0%} of the study)"
        )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
