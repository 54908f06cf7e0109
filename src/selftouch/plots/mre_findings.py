"""The paper's MRE findings: RMB and DGB + DO highest, the others similar, flat over time, and
DGB's falling on high-res skin (rules in :mod:`~selftouch.plots.paper_rules`)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .analysis import one_sample_test, welch_test
from .compare import Draft, best_of, fmt_p, make_draft, samples
from .load import Experiment, Results
from .paper_rules import RULES

__all__ = [
    "mre_rmb_do_highest",
    "mre_others_similar",
    "mre_change",
    "mre_flat_over_time",
    "dgb_mre_falls_high_res",
]


def _is_mre_high(e: Experiment) -> bool:
    """RMB or DGB + DO: the strategies the paper says have the highest MRE."""
    return e.is_motor_babbling or (e.is_dgb and e.is_direct_optimization)


def mre_rmb_do_highest(results: Results, setting: str, basis: str) -> list[Draft]:
    """MRE finding 1: RMB and DGB + DO each have a higher final MRE than every other strategy."""
    exps = results.experiments_of(setting)
    high = [e for e in exps if _is_mre_high(e)]
    other = [e for e in exps if not _is_mre_high(e)]
    if not high or not other:
        return []
    s = samples(results, exps, "mre_cm", basis)
    if not s.comparable:
        return []
    tests = [welch_test(s[h.name], s[o.name], alternative="greater") for h in high for o in other]
    ps = [t.p for t in tests]
    p = max(ps) if all(np.isfinite(ps)) else np.nan
    top = best_of(s, other, higher=True)
    low = min(s.mean(h.name) for h in high)
    stat = low - s.mean(top.name)
    evidence = (
        "final MRE "
        + ", ".join(f"{h.strategy_label} {s.mean(h.name):.2f}" for h in high)
        + " vs the others "
        + ", ".join(f"{o.strategy_label} {s.mean(o.name):.2f}" for o in other)
        + " cm"
    )
    n = min(s.n(e.name) for e in exps)
    return [
        make_draft(
            RULES["mre-rmb-do-highest"],
            high[0].task_label,
            setting,
            basis,
            s,
            stat,
            p,
            bool(np.isfinite(stat) and stat > 0),
            n,
            evidence,
            exps,
        )
    ]


def mre_others_similar(results: Results, setting: str, basis: str) -> list[Draft]:
    """MRE finding 2: the strategies other than RMB and DGB + DO have similar final MREs."""
    other = [e for e in results.experiments_of(setting) if not _is_mre_high(e)]
    if len(other) < 2:
        return []
    s = samples(results, other, "mre_cm", basis)
    if not s.comparable:
        return []
    pairs = [(a, b) for i, a in enumerate(other) for b in other[i + 1 :]]
    ps = [welch_test(s[a.name], s[b.name]).p for a, b in pairs]
    finite = [p for p in ps if np.isfinite(p)]
    p = min(1.0, len(pairs) * min(finite)) if finite else np.nan
    means = {e.name: s.mean(e.name) for e in other}
    spread = float(np.nanmax(list(means.values())) - np.nanmin(list(means.values())))
    evidence = (
        "final MRE "
        + ", ".join(f"{e.strategy_label} {means[e.name]:.2f}" for e in other)
        + f" cm; smallest pairwise p {fmt_p(min(finite) if finite else np.nan)} (uncorrected)"
    )
    n = min(s.n(e.name) for e in other)
    return [
        make_draft(
            RULES["mre-others-similar"],
            other[0].task_label,
            setting,
            basis,
            s,
            spread,
            p,
            bool(np.isfinite(spread) and spread > 0),
            n,
            evidence,
            other,
        )
    ]


def mre_change(results: Results, experiment: Experiment) -> tuple[np.ndarray, np.ndarray]:
    """Per trial, the MRE (cm) at its first checkpoint where it reached something and at its
    last checkpoint (NaN where none)."""
    m = results.metrics[results.metrics["experiment"] == experiment.name]
    first, last = [], []
    for _, g in m.sort_values("iteration").groupby("trial", sort=True):
        values = g["mre_cm"].to_numpy(dtype=float)
        finite = values[np.isfinite(values)]
        first.append(finite[0] if finite.size else np.nan)
        last.append(values[-1] if values.size else np.nan)
    return np.array(first), np.array(last)


def _mre_trend(
    results: Results, setting: str, rule_id: str, keep: Callable[[Experiment], bool]
) -> list[Draft]:
    """One draft per experiment kept: the change of a trial's MRE from first to last checkpoint."""
    rule = RULES[rule_id]
    out = []
    for e in results.experiments_of(setting):
        if not keep(e):
            continue
        first, last = mre_change(results, e)
        change = last - first
        s = samples(results, [e], "mre_cm", "iterations")
        if rule.kind == "absence":
            test = one_sample_test(change, 0.0)
            support = bool(np.isfinite(test.effect) and test.effect != 0)
        else:
            test = one_sample_test(change, 0.0, alternative="less")
            support = bool(np.isfinite(test.effect) and test.effect < 0)
        evidence = (
            f"{e.strategy_label}: MRE {np.nanmean(first):.2f} cm at the first checkpoint, "
            f"{np.nanmean(last):.2f} cm at the last (change {np.nanmean(change):+.2f} cm)"
            if np.isfinite(change).any()
            else f"{e.strategy_label}: no trial reached anything at two checkpoints"
        )
        out.append(
            make_draft(
                rule,
                f"{e.task_label}: {e.strategy_label}",
                setting,
                "iterations",
                s,
                test.effect,
                test.p,
                support,
                int(np.isfinite(change).sum()),
                evidence,
                [e],
            )
        )
    return out


def mre_flat_over_time(results: Results, setting: str, basis: str) -> list[Draft]:
    """MRE finding 3: per strategy, a trial's MRE does not clearly change over the run."""
    if basis != "iterations":
        return []
    return _mre_trend(
        results,
        setting,
        "mre-flat-over-time",
        lambda e: not e.is_motor_babbling and not (e.is_dgb and e.is_high_res),
    )


def dgb_mre_falls_high_res(results: Results, setting: str, basis: str) -> list[Draft]:
    """MRE finding 4: on high-res skin, DGB's MRE falls from the first to the last checkpoint."""
    if basis != "iterations":
        return []
    return _mre_trend(
        results,
        setting,
        "dgb-mre-falls-high-res",
        lambda e: e.is_dgb and e.is_high_res and not e.is_direct_optimization,
    )
