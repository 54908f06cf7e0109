"""Are faster physical-mode settings distinguishable from the default under the body's motor noise?

Usage: nice -n 5 python benchmarks/physical_variants.py [--targets 300] [--draws 8]
       [--resolution low|high] [--permutations 5000] [--seed 1] [--variants NAME ...]

Why: issue 7 asks for a faster physical mode with "outcomes unchanged" (same taxel or both none on
>= 99 % of 1000 targets at noise 0). That criterion sits at the simulator's own floor: moving each
target by 1e-12 rad leaves only ~99.2 % agreement with itself (``bench_reach.py``), so exact
per-target agreement cannot tell a different protocol from a different rounding. This benchmark
asks the question that can be answered: with the default execution noise
(``BodyConfig.motor_noise``, 0.01 rad), does a candidate setting give each target the same
*distribution* of outcomes as the default body?

Protocol: ``--targets`` N fixed targets drawn as in ``bench_reach.targets`` (uniform +- 0.5 rad
around the torso home posture, seed ``--seed``), right arm, ``--resolution`` skin, collision rule
``hand``. Each target is executed ``--draws`` K times, each time with its own generator
``numpy.random.default_rng((set_seed, target, draw))`` (fixed seeds, independent per set):

- ``reference``: the default body (``BodyConfig`` defaults), draw set A;
- ``reference (2nd draws)``: the same body with an independent draw set B: the sampling floor;
- each variant in ``VARIANTS`` (its own independent draw set), e.g. ``rest_wait=0.15``, or
  ``prune``: the task's pruned model (``BodyConfig.prune``, the default; bit-identical movements). Not run unless
  named: ``prune+sleep`` (also MuJoCo's island sleep) and ``prune+head`` (also without the head
  and its skin, which the moving hand can touch: not contact-preserving), for the record.

An outcome is the touched (part, taxel) or "none". Figures per set:

- ``mean TV``: mean over targets of the total-variation distance between the set's K outcomes and
  the reference's K outcomes for that target (0: same empirical distribution, 1: disjoint). With
  K = 8 even two identical distributions give a positive TV; the floor row (B vs A) shows how much.
- ``p``: one-sided stratified permutation test (``--permutations`` relabellings, seeded) of "the set's
  outcomes and the reference's are exchangeable within every target"; the statistic is the mean TV,
  so a small p means the mean TV exceeds what sampling alone gives. The floor row's p is a check of
  the test (it should not be small). Raw p per variant, no multiplicity correction; ``null``: the
  mean TV averaged over the relabellings (what sampling alone gives for that pair of sets).
- ``touch %``: movements that touched a taxel; ``distinct``: mean number of distinct taxels touched
  per target over its K draws.
- ``hist r`` / ``hist TV``: study level, the per-taxel touch frequencies over all N*K movements:
  Pearson correlation with the reference's over the taxels either set touched, and the TV between
  the two touched-taxel histograms (each normalised over its touches).
- ``settled %``, ``warn``, ``steps``: stability: movements that came to rest before the timeout,
  movements in which MuJoCo raised any warning (read from the body's workspace), mean physics steps.
- ``moves/s``: per core, from the CPU time (``time.process_time``) of the ``Body.reach`` calls
  only, the median over the K rounds. The sets run interleaved: round k runs every set's draw k on
  25 targets, then the next 25, in an order rotated each time. ``speedup``: median over rounds of
  the reference's CPU time over the set's in the same round (the floor row shows its spread).

The LAST line printed is one JSON object ``{variant: {"mean_tv", "floor_tv", "p", "touch_rate",
"moves_per_s", "speedup", "hist_r", "hist_tv"}, ..., "n_targets": N, "draws": K, "resolution": ...}``;
``"reference"`` holds the default body's own touch rate and speed with the floor's TV and p (its
second draws against it), ``"reference_2nd_draws"`` the floor row itself.
About 65 s per resolution at the defaults on one core of the loaded 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from selftouch.simulation import Body, BodyConfig

#: candidate settings: name -> (BodyConfig overrides, seed of its draw set)
VARIANTS: dict[str, tuple[dict[str, float], int]] = {
    "rest_wait=0.15": ({"rest_wait": 0.15}, 201),
    "rest_wait=0.1": ({"rest_wait": 0.1}, 202),
    "timestep=0.01": ({"timestep": 0.01}, 203),
    "timestep=0.01+rest_wait=0.15": ({"timestep": 0.01, "rest_wait": 0.15}, 204),
    "poll_interval=0.05": ({"poll_interval": 0.05}, 205),
    # settle_speed is metres per poll: halving it keeps the rest threshold's speed (0.05 m/s)
    "poll_interval=0.05+settle_speed=0.0025": (
        {"poll_interval": 0.05, "settle_speed": 0.0025},
        206,
    ),
    # the task's pruned model (simulation.model.kept_geoms) against the full one
    "prune": ({"prune": True}, 207),
    # not adopted, measured for the record: MuJoCo's island sleep on the pruned model; the issue's
    # prune that also drops the head and its skin (which the moving hand CAN touch)
    "prune+sleep": ({"prune": True, "sleep": True}, 208),
    "prune+head": ({"prune": True, "drop_head": True}, 209),
}
DEFAULT_VARIANTS = tuple(v for v in VARIANTS if v not in ("prune+sleep", "prune+head"))
REFERENCE_SEED, FLOOR_SEED = 101, 102
REFERENCE, FLOOR = "reference", "reference (2nd draws)"
JSON_KEYS = {FLOOR: "reference_2nd_draws"}
NONE = -1  # outcome code of "no taxel touched"
CHUNK = 25  # targets per interleaved slice: every set runs each slice before the next one


# ----------------------------------------------------------------------------- statistics
def local_codes(pooled: np.ndarray) -> np.ndarray:
    """``(n, m)`` integer labels renumbered per row to 0..m-1 (equal labels, equal codes)."""
    pooled = np.asarray(pooled)
    n = pooled.shape[0]
    order = np.argsort(pooled, axis=1, kind="stable")
    ranked = np.take_along_axis(pooled, order, axis=1)
    rank = np.concatenate(
        [np.zeros((n, 1), dtype=int), np.cumsum(ranked[:, 1:] != ranked[:, :-1], axis=1)], axis=1
    )
    out = np.empty_like(rank)
    np.put_along_axis(out, order, rank, axis=1)
    return out


def _split_tv(local: np.ndarray, k: int) -> np.ndarray:
    """Per-row TV between the first ``k`` columns and the rest of row-local codes."""
    n, m = local.shape
    flat = local + m * np.arange(n)[:, None]
    first = np.bincount(flat[:, :k].ravel(), minlength=n * m).reshape(n, m) / k
    rest = np.bincount(flat[:, k:].ravel(), minlength=n * m).reshape(n, m) / (m - k)
    return 0.5 * np.abs(first - rest).sum(axis=1)


def row_tv(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(n,)`` total-variation distance between the empirical distributions of each row pair."""
    a, b = np.asarray(a), np.asarray(b)
    if a.ndim != 2 or b.ndim != 2 or a.shape[0] != b.shape[0]:
        raise ValueError(f"a and b must be (n, k) arrays with equal n. Got {a.shape}, {b.shape}.")
    return _split_tv(local_codes(np.concatenate([a, b], axis=1)), a.shape[1])


@dataclass(frozen=True, kw_only=True)
class PermutationResult:
    """A stratified permutation test of the mean per-row TV."""

    mean_tv: float
    null_mean: float
    p: float


def permutation_test(
    a: np.ndarray, b: np.ndarray, *, n_perm: int, rng: np.random.Generator
) -> PermutationResult:
    """One-sided test of "a's and b's outcomes are exchangeable within each row" by the mean TV."""
    a, b = np.asarray(a), np.asarray(b)
    local = local_codes(np.concatenate([a, b], axis=1))
    k = a.shape[1]
    observed = float(_split_tv(local, k).mean())
    null = np.array([_split_tv(rng.permuted(local, axis=1), k).mean() for _ in range(n_perm)])
    exceed = int(np.count_nonzero(null >= observed - 1e-12))
    return PermutationResult(
        mean_tv=observed, null_mean=float(null.mean()), p=(1 + exceed) / (1 + n_perm)
    )


def histogram_agreement(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Pearson r and TV between the touched-taxel histograms of two outcome-code arrays."""
    a, b = np.ravel(a), np.ravel(b)
    a, b = a[a != NONE], b[b != NONE]
    taxels = np.union1d(a, b)
    if taxels.size == 0:
        return float("nan"), 0.0
    ha = np.array([np.count_nonzero(a == t) for t in taxels], dtype=float)
    hb = np.array([np.count_nonzero(b == t) for t in taxels], dtype=float)
    r = float(np.corrcoef(ha, hb)[0, 1]) if taxels.size > 1 else float("nan")
    pa = ha / max(ha.sum(), 1.0)
    pb = hb / max(hb.sum(), 1.0)
    return r, float(0.5 * np.abs(pa - pb).sum())


def distinct_taxels(codes: np.ndarray) -> float:
    """Mean over rows of the number of distinct touched taxels (``NONE`` not counted)."""
    return float(np.mean([np.unique(row[row != NONE]).size for row in np.asarray(codes)]))


# ----------------------------------------------------------------------------- simulation
@dataclass
class DrawSet:
    """The outcomes, timings and stability counts of one body on all targets x draws."""

    body: Body
    seed: int
    codes: np.ndarray
    seconds: list[float] = field(default_factory=list)
    settled: int = 0
    warned: int = 0
    steps: int = 0


def outcome_codes(body: Body) -> dict[str, int]:
    """Offset of each skin part in one global taxel numbering."""
    offsets, total = {}, 0
    for name, part in body.skin.items():
        offsets[name] = total
        total += part.n_taxels
    return offsets


def run_chunk(
    draw_set: DrawSet, qs: np.ndarray, rows: range, draw: int, offsets: dict[str, int]
) -> None:
    """Execute draw ``draw`` of the targets ``rows``; record codes, CPU time and stability."""
    body = draw_set.body
    rngs = [np.random.default_rng((draw_set.seed, i, draw)) for i in rows]
    data = body._workspace()  # the thread's MjData: its warnings, reset by every movement
    elapsed = 0.0
    for i, rng in zip(rows, rngs, strict=True):
        start = time.process_time()
        out = body.reach(qs[i], mode="physical", rng=rng)
        elapsed += time.process_time() - start
        draw_set.codes[i, draw] = NONE if out.part is None else offsets[out.part] + out.taxel
        draw_set.settled += out.settled
        draw_set.steps += out.steps
        draw_set.warned += bool(np.any(data.warning.number))
    while len(draw_set.seconds) <= draw:
        draw_set.seconds.append(0.0)
    draw_set.seconds[draw] += elapsed


def make_body(config: BodyConfig, *, sleep: bool = False, drop_head: bool = False) -> Body:
    """A body of ``config``; ``sleep``: MuJoCo's island sleep on; ``drop_head``: no head geoms."""
    if not drop_head:
        body = Body(config)
    else:
        from unittest import mock

        from selftouch.simulation import body as body_module
        from selftouch.simulation.model import build_spec

        def without_head(robot, options):  # type: ignore[no-untyped-def]
            spec = build_spec(robot, options)
            for geom in list(spec.geoms):
                if geom.name == "head_body" or geom.name.startswith("skin_head_"):
                    spec.delete(geom)
            return spec.compile()

        with mock.patch.object(body_module, "build_model", without_head):
            body = Body(config)
    if sleep:
        body.model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    return body


def variant_body(resolution: str, overrides: dict) -> Body:
    """The right-arm body of ``resolution`` with a variant's overrides (``VARIANTS``)."""
    overrides = dict(overrides)
    sleep, drop_head = overrides.pop("sleep", False), overrides.pop("drop_head", False)
    config = BodyConfig(resolution=resolution, actuated=("right",), **overrides)  # type: ignore[arg-type]
    return make_body(config, sleep=sleep, drop_head=drop_head)


def run_interleaved(sets: dict[str, DrawSet], qs: np.ndarray, k: int) -> None:
    """Run every set's K draws on all targets, interleaved by slices of ``CHUNK`` targets."""
    n = len(qs)
    offsets = outcome_codes(next(iter(sets.values())).body)
    names = list(sets)
    chunks = [range(c, min(c + CHUNK, n)) for c in range(0, n, CHUNK)]
    for draw in range(k):
        for c, rows in enumerate(chunks):
            for j in range(len(names)):
                name = names[(j + draw + c) % len(names)]
                run_chunk(sets[name], qs, rows, draw, offsets)


def outcome_test(
    resolution: str, variant: str, *, n: int, k: int, n_perm: int, seed: int = 1
) -> dict[str, float]:
    """The variant against the default body and the sampling floor, as in ``main`` (fewer sets).

    Returns ``mean_tv``, ``floor_tv``, ``p`` (the variant), ``floor_p`` and the CPU ``speedup``.
    """
    overrides, variant_seed = VARIANTS[variant]
    reference = Body(BodyConfig(resolution=resolution, actuated=("right",)))  # type: ignore[arg-type]
    qs = targets(reference, n, seed)
    sets = {
        REFERENCE: DrawSet(body=reference, seed=REFERENCE_SEED, codes=np.zeros((n, k), int)),
        FLOOR: DrawSet(body=reference, seed=FLOOR_SEED, codes=np.zeros((n, k), int)),
        variant: DrawSet(
            body=variant_body(resolution, overrides),
            seed=variant_seed,
            codes=np.zeros((n, k), int),
        ),
    }
    run_interleaved(sets, qs, k)
    ref = sets[REFERENCE]
    floor = permutation_test(
        ref.codes, sets[FLOOR].codes, n_perm=n_perm, rng=np.random.default_rng(0)
    )
    test = permutation_test(
        ref.codes, sets[variant].codes, n_perm=n_perm, rng=np.random.default_rng(variant_seed)
    )
    speedup = statistics.median(
        tr / t for tr, t in zip(ref.seconds, sets[variant].seconds, strict=True)
    )
    return {
        "mean_tv": test.mean_tv,
        "floor_tv": floor.mean_tv,
        "p": test.p,
        "floor_p": floor.p,
        "speedup": speedup,
    }


def targets(body: Body, n: int, seed: int) -> np.ndarray:
    """The targets of ``bench_reach.py``: uniform within +- 0.5 rad of the torso home posture."""
    from bench_reach import targets as bench_targets

    return bench_targets(body, n, seed)


def main() -> None:
    """Run every set interleaved, then print the table and the JSON line."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--targets", type=int, default=300)
    parser.add_argument("--draws", type=int, default=8)
    parser.add_argument("--resolution", choices=("low", "high"), default="low")
    parser.add_argument("--permutations", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=1, help="seed of the targets")
    parser.add_argument(
        "--variants", nargs="*", choices=tuple(VARIANTS), default=list(DEFAULT_VARIANTS)
    )
    args = parser.parse_args()
    n, k = args.targets, args.draws
    reference = Body(BodyConfig(resolution=args.resolution, actuated=("right",)))
    qs = targets(reference, n, args.seed)
    sets = {
        REFERENCE: DrawSet(body=reference, seed=REFERENCE_SEED, codes=np.zeros((n, k), int)),
        FLOOR: DrawSet(body=reference, seed=FLOOR_SEED, codes=np.zeros((n, k), int)),
    }
    for name in args.variants:
        overrides, seed = VARIANTS[name]
        body = variant_body(args.resolution, overrides)
        sets[name] = DrawSet(body=body, seed=seed, codes=np.zeros((n, k), int))
    wall = time.perf_counter()
    run_interleaved(sets, qs, k)
    print(
        f"{args.resolution}-res, {n} targets x {k} draws, motor noise "
        f"{reference.config.motor_noise} rad, {len(sets) * n * k} movements in "
        f"{time.perf_counter() - wall:.0f} s"
    )

    ref = sets[REFERENCE]
    floor = permutation_test(
        ref.codes, sets[FLOOR].codes, n_perm=args.permutations, rng=np.random.default_rng(0)
    )
    header = (
        f"{'set':>40} {'mean TV':>7} {'floor':>6} {'null':>6} {'p':>7} {'touch %':>7} "
        f"{'distinct':>8} {'hist r':>6} {'hist TV':>7} {'settled %':>9} {'warn':>4} "
        f"{'steps':>6} {'moves/s':>7} {'speedup':>7}"
    )
    print(header)
    result: dict[str, object] = {}
    for name, s in sets.items():
        touch = float(np.mean(s.codes != NONE))
        rate = statistics.median(n / t for t in s.seconds)
        speedup = statistics.median(tr / t for tr, t in zip(ref.seconds, s.seconds, strict=True))
        stability = (
            f"{100 * s.settled / (n * k):9.1f} {s.warned:4d} {s.steps / (n * k):6.1f} "
            f"{rate:7.0f} {speedup:7.2f}"
        )
        if name == REFERENCE:
            test, r, hist_tv = floor, 1.0, 0.0
            print(
                f"{name:>40} {'':>7} {floor.mean_tv:6.3f} {'':>6} {'':>7} {100 * touch:7.1f} "
                f"{distinct_taxels(s.codes):8.2f} {'':>6} {'':>7} {stability}"
            )
        else:
            if name == FLOOR:
                test = floor
            else:
                test = permutation_test(
                    ref.codes, s.codes, n_perm=args.permutations, rng=np.random.default_rng(s.seed)
                )
            r, hist_tv = histogram_agreement(ref.codes, s.codes)
            print(
                f"{name:>40} {test.mean_tv:7.3f} {floor.mean_tv:6.3f} {test.null_mean:6.3f} "
                f"{test.p:7.4f} {100 * touch:7.1f} {distinct_taxels(s.codes):8.2f} {r:6.3f} "
                f"{hist_tv:7.3f} {stability}"
            )
        result[JSON_KEYS.get(name, name)] = {
            "mean_tv": round(test.mean_tv, 4),
            "floor_tv": round(floor.mean_tv, 4),
            "p": round(test.p, 4),
            "touch_rate": round(touch, 4),
            "moves_per_s": round(rate, 1),
            "speedup": round(speedup, 3),
            "hist_r": round(r, 4),
            "hist_tv": round(hist_tv, 4),
        }
    result.update(n_targets=n, draws=k, resolution=args.resolution)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
