"""Movements per second of the simulated body, and the physical mode's agreement with its reference.

Usage: python benchmarks/bench_reach.py [--repeats 3] [--prune-targets 200] [--prune-repeats 5]
       [--test-targets 150] [--test-draws 4] [--permutations 2000]

Speed: the default body (the original's hand-only collision rule, default motor noise from a
seeded generator), right arm, both motion modes x both skin resolutions, on targets drawn around
the torso home posture (+- 0.5 rad, the babbling distribution, where about a third of the movements
touch the skin); also the physical mode with ``collisions="all"``. Each figure is the median over
``--repeats`` runs on one core.

Agreement: the physical mode with ``collisions="all"`` and no noise, on the 1000 fixed targets of
``benchmarks/data/physical_reference.json`` (written by ``reference_outcomes.py`` from commit
8b2bd19): the fraction of targets with the same touched taxel, or no touch in both. For scale, the
same body with each target moved by 1e-12 rad (a floating-point-sized change) agrees with itself
on about 99 %: the physical outcome amplifies the last bit.

Pruned against full (the same task version: the pruned model moves bit for bit like the full one): the task's pruned model
(``BodyConfig.prune``, ``simulation.model.kept_geoms``) and the full one, same default body
otherwise (hand rule, default noise, right arm), physical mode, ``--prune-targets`` targets per
pass, ``--prune-repeats`` passes; the two alternate every 25 targets in this process (which runs
first alternates too), each round with the same seeded generator for both.
``pruned_speedup_<res>``: median over the rounds of the full model's CPU time over the pruned
one's (a ratio of neighbouring measurements, so it survives a loaded machine); then MuJoCo's own
timers per stage of the step for both models (``broadphase_share_<res>``, ``kinematics_share_<res>``
of the pruned one);
``pruned_identical_<res>``: fraction of the movements whose outcome (part, taxel, final posture's
bits) the two models give alike. Then the outcome test of ``physical_variants.py`` (its ``prune``
variant against the default body, each with its own draws, and the sampling floor), with
``--test-targets`` targets x ``--test-draws`` draws: ``pruned_p_<res>``, ``pruned_tv_<res>`` and
``floor_tv_<res>``, ``floor_p_<res>``.

The LAST line printed is one JSON object: ``{"fast_low", "fast_high", "physical_low",
"physical_high", "physical_all_low", "physical_all_high"}`` (moves/s), ``"agreement_low"``,
``"agreement_high"`` (fractions) and the pruned-vs-full keys above. The original system needed 0.4 s (low-res) to 5 s (high-res)
per movement.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import mujoco
import numpy as np

from selftouch.simulation import Body, BodyConfig

REFERENCE = Path(__file__).parent / "data" / "physical_reference.json"


def targets(body: Body, n: int, seed: int) -> np.ndarray:
    """``(n, n_joints)`` targets uniform within +- 0.5 rad of the torso home posture."""
    rng = np.random.default_rng(seed)
    q = body.home("torso") + rng.uniform(-0.5, 0.5, size=(n, body.n_joints))
    return np.clip(q, body.low, body.high)


def rate(body: Body, qs: np.ndarray, mode: str) -> tuple[float, float]:
    """Movements per second of one pass over ``qs``, and the fraction that touched."""
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    outcomes = [body.reach(q, mode=mode, rng=rng) for q in qs]  # type: ignore[arg-type]
    return len(qs) / (time.perf_counter() - start), float(np.mean([o.touched for o in outcomes]))


def pruned_against_full(resolution: str, n: int, repeats: int) -> tuple[list[float], float]:
    """Per round of 25 targets, full CPU time / pruned CPU time; and the fraction of equal outcomes.

    The two models alternate every 25 targets (``repeats`` passes over the ``n`` targets, the
    first model of a round alternating too), so a load change on a shared machine falls on both.
    """
    full, pruned = (
        Body(BodyConfig(resolution=resolution, actuated=("right",), prune=p))  # type: ignore[arg-type]
        for p in (False, True)
    )
    qs = targets(full, n, seed=2)
    ratios, same, total = [], 0, 0
    for r in range(repeats):
        for k, start in enumerate(range(0, n, 25)):
            chunk = qs[start : start + 25]
            seconds, found = {}, {}
            for body in (full, pruned) if (r + k) % 2 == 0 else (pruned, full):
                rng = np.random.default_rng([r, k])
                begin = time.process_time()
                found[body] = [body.reach(q, mode="physical", rng=rng) for q in chunk]
                seconds[body] = time.process_time() - begin
            ratios.append(seconds[full] / seconds[pruned])
            for a, b in zip(found[full], found[pruned], strict=True):
                same += (a.part, a.taxel) == (b.part, b.taxel) and np.array_equal(
                    a.final_q, b.final_q
                )
                total += 1
    return ratios, same / total


#: MuJoCo's timers of a physical step, as the shares ``step_shares`` prints.
_TIMERS = {
    "broadphase": mujoco.mjtTimer.mjTIMER_COL_BROAD,
    "narrowphase": mujoco.mjtTimer.mjTIMER_COL_NARROW,
    "kinematics": mujoco.mjtTimer.mjTIMER_POS_KINEMATICS,
    "velocity": mujoco.mjtTimer.mjTIMER_VELOCITY,
    "constraint": mujoco.mjtTimer.mjTIMER_CONSTRAINT,
}


def step_shares(body: Body, qs: np.ndarray) -> dict[str, float]:
    """Shares of MuJoCo's step time (its own timers, summed over the movements to ``qs``)."""
    totals = dict.fromkeys([*_TIMERS, "step"], 0.0)
    rng = np.random.default_rng(0)
    for q in qs:
        body.reach(q, mode="physical", rng=rng)
        data = body._workspace()  # the thread's MjData the movement ran in (reset per movement)
        totals["step"] += data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration
        for name, timer in _TIMERS.items():
            totals[name] += data.timer[timer].duration
    return {name: totals[name] / totals["step"] for name in _TIMERS}


def agreement(resolution: str) -> float:
    """Fraction of the reference targets where the physical mode gives the reference outcome."""
    from reference_outcomes import digest, reference_body, reference_targets

    stored = json.loads(REFERENCE.read_text())["outcomes"][resolution]
    body = reference_body(resolution)
    qs = reference_targets(body)
    if digest(qs) != stored["targets_sha256"]:
        raise SystemExit(f"The reference targets changed (numpy's stream?); see {REFERENCE}.")
    now = [[o.part, o.taxel] for o in (body.reach(q, mode="physical") for q in qs)]
    return float(np.mean([a == b for a, b in zip(now, stored["part_taxel"], strict=True)]))


def main() -> None:
    """Run the benchmark and print the table and the JSON line."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--prune-targets", type=int, default=200)
    parser.add_argument("--prune-repeats", type=int, default=5)
    parser.add_argument("--test-targets", type=int, default=150)
    parser.add_argument("--test-draws", type=int, default=4)
    parser.add_argument("--permutations", type=int, default=2000)
    parser.add_argument("--prune-only", action="store_true", help="only the pruned-vs-full figures")
    args = parser.parse_args()
    sizes = {"fast": 3000, "physical": 600}
    result: dict[str, float] = {}
    print(
        f"{'mode':>9} {'rule':>5} {'skin':>5} {'moves/s (median)':>17} {'runs':>24} {'touch %':>8}"
    )
    cases = [] if args.prune_only else [("fast", "hand"), ("physical", "hand"), ("physical", "all")]
    for mode, rule in cases:
        for resolution in ("low", "high"):
            body = Body(BodyConfig(resolution=resolution, actuated=("right",), collisions=rule))
            qs = targets(body, sizes[mode], seed=1)
            runs, touched = zip(*(rate(body, qs, mode) for _ in range(args.repeats)), strict=True)
            key = f"{mode}_{resolution}" if rule == "hand" else f"{mode}_all_{resolution}"
            result[key] = round(statistics.median(runs), 1)
            print(
                f"{mode:>9} {rule:>5} {resolution:>5} {statistics.median(runs):17.0f} "
                f"{' '.join(f'{r:.0f}' for r in runs):>24} {100 * touched[0]:8.1f}"
            )
    if not args.prune_only:
        print(
            f"high-res / low-res cost ratio: fast {result['fast_low'] / result['fast_high']:.2f}, "
            f"physical {result['physical_low'] / result['physical_high']:.2f}"
        )
        for resolution in ("low", "high"):
            result[f"agreement_{resolution}"] = round(agreement(resolution), 4)
            print(
                f"physical, collisions='all', no noise vs the reference (8b2bd19), "
                f"{resolution}-res, 1000 targets: same outcome "
                f"{100 * result[f'agreement_{resolution}']:.1f} %"
            )
    from physical_variants import outcome_test

    for resolution in ("low", "high"):
        ratios, identical = pruned_against_full(resolution, args.prune_targets, args.prune_repeats)
        result[f"pruned_speedup_{resolution}"] = round(statistics.median(ratios), 3)
        result[f"pruned_identical_{resolution}"] = round(identical, 4)
        print(
            f"pruned vs full model, physical, {resolution}-res, {args.prune_targets} targets x "
            f"{args.prune_repeats} passes, {len(ratios)} interleaved rounds of 25: speed-up "
            f"{statistics.median(ratios):.3f} (quartiles "
            f"{' '.join(f'{q:.2f}' for q in statistics.quantiles(ratios, n=4))}), identical outcomes "
            f"{100 * identical:.1f} %"
        )
        for prune in (False, True):
            body = Body(BodyConfig(resolution=resolution, actuated=("right",), prune=prune))  # type: ignore[arg-type]
            shares = step_shares(body, targets(body, 100, seed=3))
            moving = int(np.count_nonzero(body.model.body_weldid[body.model.geom_bodyid]))
            name = "pruned" if prune else "full"
            print(
                f"  {name} model: {body.model.ngeom} geoms ({moving} moving); MuJoCo's step: "
                + ", ".join(f"{k} {100 * v:.0f} %" for k, v in shares.items())
            )
            if prune:
                for key in ("broadphase", "kinematics"):
                    result[f"{key}_share_{resolution}"] = round(shares[key], 3)
        test = outcome_test(
            resolution,
            "prune",
            n=args.test_targets,
            k=args.test_draws,
            n_perm=args.permutations,
        )
        for key, name in (("p", "pruned_p"), ("mean_tv", "pruned_tv")):
            result[f"{name}_{resolution}"] = round(test[key], 4)
        result[f"floor_tv_{resolution}"] = round(test["floor_tv"], 4)
        result[f"floor_p_{resolution}"] = round(test["floor_p"], 4)
        print(
            f"outcome test (physical_variants.py), {resolution}-res, {args.test_targets} targets x "
            f"{args.test_draws} draws: pruned mean TV {test['mean_tv']:.3f} p {test['p']:.3f}; "
            f"floor (2nd draws) TV {test['floor_tv']:.3f} p {test['floor_p']:.3f}"
        )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
