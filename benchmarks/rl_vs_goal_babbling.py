"""Deep RL (SAC + HER, PPO) against goal babbling (DGB 32x32, RGB) at equal movement budgets.

Every method gets the same number of movements on the body (``--budget``; an RL env step that
moves the arm is one movement, a goal-babbling iteration of these strategies is one movement) and
the same evaluation: the test taxels of the low-res part, reached exactly / with error / unreached,
and the MRE over the reached ones (``selftouch.experiments.evaluation``), at every tenth of the
budget, each target tried ``eval_repeats`` (2) times, the best try kept. Every method runs through
``selftouch.experiments.run_trial`` (an RL preset is an experiment strategy), on the same body
(``--mode``, fast by default to stay within 30 minutes: physical mode, the project's default, takes
about 4 times as long for the RL trials; ``--motor-noise``, the body's default 0.01 rad). 5 trials
per method and part (``--trials``).

Prints a table per part (means +- sd over trials at the end of the budget), then as its last line
one JSON object ``{method: {"movements": n, "exact": k, "mre_cm": x, "touched": f, <part>: {...}}}``
where ``exact`` and ``mre_cm`` are means over all trials of all parts (``mre_cm`` over the trials
that reached any target; null if none did), ``touched`` the fraction of test targets on which the
part was touched.

The same comparison as a study, with its results directory, figures and report (the finding
"goal babbling reaches more taxels than deep RL" per setting): ``selftouch study rl`` (physical mode,
``--budget`` movements, 5000 by default).

Needs ``pip install "selftouch[rl]"``. Default size: 4 methods x 2 parts x 5 trials at 5000
movements in fast mode, 7-8 minutes on 2 cores (``--workers 2``) of a machine shared with other jobs.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

GOAL_BABBLING = ("dgb-32x32", "rgb")
RL = ("sac-her", "ppo")
EVAL_REPEATS = 2


def _run(job: tuple[str, str, int, int, str, float, int]) -> dict[str, Any]:
    """One trial: the final metrics row and the per-checkpoint rows."""
    method, part, trial, budget, mode, motor_noise, eval_every = job
    os.environ.setdefault("MUJOCO_GL", "egl")
    from selftouch.experiments import ExperimentConfig, run_trial

    start = time.perf_counter()
    config = ExperimentConfig(
        part=part,
        resolution="low",
        mode=mode,
        motor_noise=motor_noise,
        eval_repeats=EVAL_REPEATS,
        strategy=method,
        n_trials=max(trial + 1, 1),
        n_iterations=budget,
        eval_every=eval_every,
        grid_size=0,
    )
    rows = run_trial(config, trial).metrics.to_dict("records")
    return {
        "method": method,
        "part": part,
        "trial": trial,
        "rows": rows,
        "seconds": time.perf_counter() - start,
    }


def _mean_sd(values: list[float]) -> tuple[float, float]:
    finite = [v for v in values if not math.isnan(v)]
    if not finite:
        return float("nan"), float("nan")
    mean = sum(finite) / len(finite)
    sd = math.sqrt(sum((v - mean) ** 2 for v in finite) / max(len(finite) - 1, 1))
    return mean, sd


def _summary(results: list[dict[str, Any]], methods: list[str], parts: list[str]) -> dict:
    summary: dict[str, Any] = {}
    for method in methods:
        entry: dict[str, Any] = {}
        finals_all = []
        for part in parts:
            finals = [r["rows"][-1] for r in results if r["method"] == method and r["part"] == part]
            finals_all += finals
            entry[part] = _aggregate(finals)
        entry = {**_aggregate(finals_all), **entry}
        summary[method] = entry
    return summary


def _aggregate(finals: list[dict[str, Any]]) -> dict[str, Any]:
    exact, exact_sd = _mean_sd([float(f["reached_exact"]) for f in finals])
    mre, mre_sd = _mean_sd([float(f["mre_cm"]) for f in finals])
    touched, _ = _mean_sd([1.0 - f["unreached"] / f["n_targets"] for f in finals])
    unreached, _ = _mean_sd([float(f["unreached"]) for f in finals])
    return {
        "movements": int(max(f["movements"] for f in finals)),
        "exact": round(exact, 2),
        "exact_sd": round(exact_sd, 2),
        "mre_cm": round(mre, 3),
        "mre_cm_sd": round(mre_sd, 3),
        "unreached": round(unreached, 2),
        "touched": round(touched, 3),
        "trials": len(finals),
    }


def _finite(value: Any) -> Any:
    """``value`` with NaN replaced by None (valid JSON)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def main() -> None:
    """Run the comparison and print its tables and the JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=5000, help="movements per trial")
    parser.add_argument("--trials", type=int, default=5, help="trials per method and part")
    parser.add_argument("--parts", default="torso,head", help="comma-separated low-res parts")
    parser.add_argument("--methods", default=",".join(RL + GOAL_BABBLING), help="methods")
    parser.add_argument(
        "--mode",
        default="fast",
        choices=("fast", "physical"),
        help="motion mode (physical: about 4x the time for the RL trials)",
    )
    parser.add_argument(
        "--motor-noise", type=float, default=0.01, help="std (rad) of the body's motor noise"
    )
    parser.add_argument("--workers", type=int, default=2, help="processes")
    args = parser.parse_args()
    if args.budget < 10 or args.trials < 1 or args.workers < 1:
        parser.error("--budget must be >= 10, --trials and --workers >= 1")
    methods = [m for m in args.methods.split(",") if m]
    unknown = sorted(set(methods) - set(RL + GOAL_BABBLING))
    if unknown:
        parser.error(f"unknown methods {unknown}; choose among {list(RL + GOAL_BABBLING)}")
    parts = [p for p in args.parts.split(",") if p]
    eval_every = max(1, args.budget // 10)
    jobs = [
        (method, part, trial, args.budget, args.mode, args.motor_noise, eval_every)
        for method in methods
        for part in parts
        for trial in range(args.trials)
    ]
    jobs.sort(key=lambda j: j[0] not in RL)  # the long RL trials first
    start = time.perf_counter()
    print(
        f"{len(jobs)} trials ({', '.join(methods)} x {', '.join(parts)} x {args.trials}), "
        f"{args.budget} movements each, {args.mode} mode, motor noise {args.motor_noise} rad, "
        f"{args.workers} workers",
        flush=True,
    )
    context = multiprocessing.get_context("spawn")
    results = []
    with ProcessPoolExecutor(max_workers=args.workers, mp_context=context) as pool:
        for result in pool.map(_run, jobs):
            final = result["rows"][-1]
            print(
                f"  {result['method']:>10} {result['part']:>5} trial {result['trial']}: "
                f"exact {final['reached_exact']:>2}, unreached {final['unreached']:>2}, "
                f"MRE {final['mre_cm']:.2f} cm ({result['seconds']:.0f} s)",
                flush=True,
            )
            results.append(result)
    seconds = time.perf_counter() - start
    summary = _summary(results, methods, parts)
    for part in parts:
        n_targets = results[[r["part"] for r in results].index(part)]["rows"][-1]["n_targets"]
        print(f"\nlow-res {part} ({n_targets} test taxels), after {args.budget} movements:")
        print(f"  {'method':>10}  {'exact':>12}  {'MRE (cm)':>13}  {'unreached':>9}  touched")
        for method in methods:
            e = summary[method][part]
            print(
                f"  {method:>10}  {e['exact']:5.1f} +- {e['exact_sd']:<4.1f}  "
                f"{e['mre_cm']:5.2f} +- {e['mre_cm_sd']:<5.2f}  {e['unreached']:9.1f}  "
                f"{100 * e['touched']:5.1f} %"
            )
        print("  learning curve, exact (mean over trials) at each tenth of the budget:")
        for method in methods:
            curves = [r["rows"] for r in results if r["method"] == method and r["part"] == part]
            means = [
                sum(c[k]["reached_exact"] for c in curves) / len(curves)
                for k in range(len(curves[0]))
            ]
            print(f"  {method:>10}  " + " ".join(f"{m:4.1f}" for m in means))
    print(f"\n{seconds:.0f} s wall on {args.workers} workers (machine shared with other jobs)")
    print(json.dumps(_finite(summary)))


if __name__ == "__main__":
    main()
