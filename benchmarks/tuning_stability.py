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
from typing import Any

import numpy as np

from selftouch.experiments.sensitivity import (
    DO_STRATEGIES,
    TUNING_SUFFIX,
    choose_noise,
    tuning_study,
)


def _choices(choice: dict[str, dict[str, Any]] | None) -> dict[str, tuple[float, str]]:
    """``choose_noise``'s choice as (sigma, unit) per ``<task>__<strategy>`` (empty: incomplete)."""
    return {key: (c["sigma"], c["unit"]) for key, c in (choice or {}).items()}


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


def main() -> None:
    """Print the choice's stability and cost per number of tuning trials."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    parser.add_argument("--tuning", type=int, nargs="+", default=[1, 2, 3])
    args = parser.parse_args()
    record = json.loads((args.results / "study.json").read_text())["sensitivity"]
    full = tuning_study(n_trials=10, seed=record["fresh_seed"])
    n_full = full.experiments[0].n_trials
    reference = _choices(choose_noise(full, args.results))
    if not reference:
        raise SystemExit(f"{args.results}: the tuning stage is not complete.")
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
        choice = _choices(choose_noise(full, args.results, trials=range(k)))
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
