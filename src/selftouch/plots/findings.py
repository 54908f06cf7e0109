"""The paper's findings, each a function with its rule stated as data, checked on saved results.

The paper (Gama et al. 2020) finds: RMB generates almost no touches; goal babbling touches far
more; DGB reaches the most taxels, with a clear MRE decrease on high-res skin; DO brings no clear
gain; reaching the head works better than the torso; the hardest taxels are on the sides of the
torso. On the MRE it adds: RMB and DGB + DO have the highest MRE, the others' are similar, the
MRE stays flat over time, and on high-res skin DGB's MRE falls clearly. Each function returns one :class:`~selftouch.plots.compare.Draft` per comparison and
basis (equal iterations, equal movements). The rules are data (:mod:`~selftouch.plots.paper_rules`);
this module checks the touch, coverage, DO, head and side claims, :mod:`~selftouch.plots.mre_findings`
the MRE claims, and :mod:`~selftouch.plots.verdicts` gathers them with the ablation, whole-body
and sensitivity studies' findings, corrects every p-value of the report together (Holm) and gives
the verdicts.

The paper's findings are checked on every setting whose experiments run the paper's strategies
(no strategy override such as an equal inverse noise); under a motor-noise or collision-rule
variant they are checked again per level, which shows whether each verdict still holds there.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pandas as pd

from .analysis import one_sample_test, spearman_test, welch_test
from .compare import (
    Draft,
    best_of,
    fmt_p,
    make_draft,
    per_trial_denominators,
    runs_paper_strategies,
    samples,
)
from .data import taxel_exact_rates, tests_at_movements
from .labels import setting_label, variant_key
from .load import Experiment, Results
from .paper_rules import OUTER_FRACTION, RULES

__all__ = [
    "RULES",
    "OUTER_FRACTION",
    "rmb_few_touches",
    "goal_babbling_more_touches",
    "dgb_most_taxels",
    "dgb_lowest_mre_high_res",
    "do_no_clear_gain",
    "head_better_than_torso",
    "sides_hardest",
]


def rmb_few_touches(results: Results, setting: str, basis: str) -> list[Draft]:
    """Finding 1: RMB touches in fewer than 10 of 100 movements."""
    exps = results.experiments_of(setting)
    rmb = [e for e in exps if e.is_motor_babbling]
    goal = [e for e in exps if e.is_goal_babbling]
    rule = RULES["rmb-few-touches"]
    unit = "iterations" if basis == "iterations" else "movements"
    out = []
    for e in rmb:
        s = samples(results, [e, *goal], "cumulative_touches", basis, origin=0.0)
        if not s.comparable:
            continue
        denom = per_trial_denominators(results, [e, *goal], basis, s.movements)
        rate = {x.name: 100 * s[x.name] / denom[x.name] for x in [e, *goal]}
        test = one_sample_test(rate[e.name], rule.threshold or 0.0, alternative="less")
        mean = float(np.nanmean(rate[e.name])) if rate[e.name].size else np.nan
        others = ", ".join(f"{g.strategy_label} {np.nanmean(rate[g.name]):.1f}" for g in goal)
        evidence = (
            f"{e.strategy_label} touches in {mean:.2f} of 100 {unit} (rule: < {rule.threshold:g})"
            + (f"; {others}" if others else "")
        )
        out.append(
            make_draft(
                rule,
                e.task_label,
                setting,
                basis,
                s,
                mean,
                test.p,
                bool(mean < (rule.threshold or 0.0)),
                s.n(e.name),
                evidence,
                [e],
            )
        )
    return out


def goal_babbling_more_touches(results: Results, setting: str, basis: str) -> list[Draft]:
    """Finding 2: every goal-babbling strategy touches more than RMB."""
    exps = results.experiments_of(setting)
    rmb = [e for e in exps if e.is_motor_babbling]
    goal = [e for e in exps if e.is_goal_babbling]
    out = []
    for r in rmb:
        if not goal:
            break
        s = samples(results, [r, *goal], "cumulative_touches", basis, origin=0.0)
        if not s.comparable:
            continue
        tests = {g.name: welch_test(s[g.name], s[r.name], alternative="greater") for g in goal}
        base = s.mean(r.name)
        ratios = {g.name: s.mean(g.name) / base if base > 0 else np.inf for g in goal}
        ps = [t.p for t in tests.values()]
        p = max(ps) if all(np.isfinite(ps)) else np.nan  # untestable if any part is
        support = all(s.mean(g.name) > base for g in goal)
        parts = "; ".join(
            f"{g.strategy_label} {s.mean(g.name):.0f} ({ratios[g.name]:.1f}x, p {fmt_p(tests[g.name].p)})"
            for g in goal
        )
        evidence = f"total touches: {r.strategy_label} {base:.1f} vs {parts}"
        n = min(s.n(x.name) for x in [r, *goal])
        out.append(
            make_draft(
                RULES["goal-more-touches"],
                r.task_label,
                setting,
                basis,
                s,
                min(ratios.values()),
                p,
                support,
                n,
                evidence,
                [r, *goal],
            )
        )
    return out


def dgb_most_taxels(results: Results, setting: str, basis: str) -> list[Draft]:
    """Finding 3a: among the strategies without DO, a DGB variant reaches the most taxels exactly."""
    exps = [e for e in results.experiments_of(setting) if not e.is_direct_optimization]
    dgb = [e for e in exps if e.is_dgb]
    other = [e for e in exps if not e.is_dgb]
    if not dgb or not other:
        return []
    s = samples(results, exps, "reached_exact", basis)
    if not s.comparable:
        return []
    a, b = best_of(s, dgb, higher=True), best_of(s, other, higher=True)
    t = welch_test(s[a.name], s[b.name], alternative="greater")
    cov = samples(results, [a, b], "coverage_error_cm", basis, movements=s.movements)
    nt = int(results.metrics.loc[results.metrics["setting"] == setting, "n_targets"].max())
    evidence = (
        f"test taxels reached exactly of {nt}: {a.strategy_label} {s.mean(a.name):.1f} vs best other "
        f"{b.strategy_label} {s.mean(b.name):.1f}; coverage error {cov.mean(a.name):.2f} vs "
        f"{cov.mean(b.name):.2f} cm"
    )
    n = min(s.n(a.name), s.n(b.name))
    return [
        make_draft(
            RULES["dgb-most-taxels"],
            a.task_label,
            setting,
            basis,
            s,
            t.effect,
            t.p,
            t.effect > 0,
            n,
            evidence,
            [a, b],
        )
    ]


def dgb_lowest_mre_high_res(results: Results, setting: str, basis: str) -> list[Draft]:
    """Finding 3b: on high-res skin, a DGB variant has the lowest MRE among strategies without DO."""
    exps = [e for e in results.experiments_of(setting) if not e.is_direct_optimization]
    if not exps or not exps[0].is_high_res:
        return []
    dgb = [e for e in exps if e.is_dgb]
    other = [e for e in exps if not e.is_dgb]
    if not dgb or not other:
        return []
    s = samples(results, exps, "mre_cm", basis)
    if not s.comparable:
        return []
    a, b = best_of(s, dgb, higher=False), best_of(s, other, higher=False)
    t = welch_test(s[a.name], s[b.name], alternative="less")
    evidence = (
        f"final MRE {a.strategy_label} {s.mean(a.name):.2f} cm vs best other {b.strategy_label} "
        f"{s.mean(b.name):.2f} cm"
    )
    n = min(s.n(a.name), s.n(b.name))
    return [
        make_draft(
            RULES["dgb-lowest-mre-high-res"],
            a.task_label,
            setting,
            basis,
            s,
            t.effect,
            t.p,
            t.effect < 0,
            n,
            evidence,
            [a, b],
        )
    ]


def do_no_clear_gain(results: Results, setting: str, basis: str) -> list[Draft]:
    """Finding 4: X + DO does not clearly beat X (more taxels exactly, or a lower MRE)."""
    exps = results.experiments_of(setting)
    out = []
    for d in (e for e in exps if e.is_direct_optimization):
        base = next(
            (e for e in exps if not e.is_direct_optimization and e.without_do == d.without_do), None
        )
        if base is None:
            continue
        pair = [d, base]
        s = samples(results, pair, "reached_exact", basis)
        if not s.comparable:
            out.append(
                make_draft(
                    RULES["do-no-clear-gain"],
                    f"{d.task_label}: {d.strategy_label} vs {base.strategy_label}",
                    setting,
                    basis,
                    s,
                    np.nan,
                    np.nan,
                    False,
                    0,
                    s.reason,
                    pair,
                )
            )
            continue
        mre = samples(results, pair, "mre_cm", basis, movements=s.movements)
        t_exact = welch_test(s[d.name], s[base.name], alternative="greater")
        t_mre = welch_test(mre[d.name], mre[base.name], alternative="less")
        ps = [p for p in (t_exact.p, t_mre.p) if np.isfinite(p)]
        p = min(1.0, 2 * min(ps)) if ps else np.nan
        support = t_exact.effect > 0 or t_mre.effect < 0
        moves = samples(results, pair, "movements", "iterations")
        ratio = moves.mean(d.name) / moves.mean(base.name) if moves.mean(base.name) > 0 else np.nan
        evidence = (
            f"exact {s.mean(d.name):.1f} vs {s.mean(base.name):.1f} (p {fmt_p(t_exact.p)}); MRE "
            f"{mre.mean(d.name):.2f} vs {mre.mean(base.name):.2f} cm (p {fmt_p(t_mre.p)}); "
            f"{d.strategy_label} makes {ratio:.1f}x the movements per trial"
        )
        n = min(s.n(d.name), s.n(base.name))
        out.append(
            make_draft(
                RULES["do-no-clear-gain"],
                f"{d.task_label}: {d.strategy_label} vs {base.strategy_label}",
                setting,
                basis,
                s,
                t_exact.effect,
                p,
                support,
                n,
                evidence,
                pair,
            )
        )
    return out


def head_better_than_torso(results: Results, basis: str) -> list[Draft]:
    """Finding 5: per strategy and resolution, the head's exact rate beats the torso's."""
    groups: dict[tuple, dict[str, Experiment]] = defaultdict(dict)
    for e in results.experiments:
        if (
            e.part in ("head", "torso")
            and not e.is_motor_babbling
            and runs_paper_strategies(results, e.setting)
        ):
            key = (e.body, e.hand, e.resolution, variant_key(e.variant), e.strategy)
            groups[key][str(e.part)] = e
    out = []
    for key, parts in groups.items():
        if set(parts) != {"head", "torso"}:
            continue
        head, torso = parts["head"], parts["torso"]
        s = samples(results, [head, torso], "exact_rate", basis)
        label = setting_label({**head.config, "part": "head vs torso"}) + f": {head.strategy_label}"
        if not s.comparable:
            continue
        t = welch_test(s[head.name], s[torso.name], alternative="greater")
        mre = samples(results, [head, torso], "mre_cm", basis, movements=s.movements)
        evidence = (
            f"exact rate head {s.mean(head.name):.2f} vs torso {s.mean(torso.name):.2f}; MRE "
            f"{mre.mean(head.name):.2f} vs {mre.mean(torso.name):.2f} cm"
        )
        n = min(s.n(head.name), s.n(torso.name))
        out.append(
            make_draft(
                RULES["head-better-than-torso"],
                label,
                "/".join(map(str, key)),
                basis,
                s,
                t.effect,
                t.p,
                t.effect > 0,
                n,
                evidence,
                [head, torso],
            )
        )
    return out


def sides_hardest(results: Results, setting: str, basis: str) -> list[Draft]:
    """Finding 6: on the torso, a test taxel's exact rate falls with its lateral position |u|."""
    exps = [
        e for e in results.experiments_of(setting) if e.part == "torso" and not e.is_motor_babbling
    ]
    if not exps:
        return []
    s = samples(results, exps, "movements", basis, origin=0.0)
    if not s.comparable:
        return []
    parts = []
    for e in exps:
        if basis == "iterations":
            t = results.tests[results.tests["experiment"] == e.name]
            t = t[t["iteration"] == t.groupby("trial")["iteration"].transform("max")]
        else:
            t = tests_at_movements(results, e, float(s.movements or 0))
        parts.append(t)
    tests = pd.concat(parts, ignore_index=True)
    rates = taxel_exact_rates(tests, results.taxels_of(exps[0]))
    unreachable = rates[rates["reachable"].fillna(True).eq(False)]
    kept = rates[~rates.index.isin(unreachable.index)]
    test = spearman_test(kept["abs_u"], kept["exact_rate"], alternative="less")
    limit = OUTER_FRACTION * float(rates["abs_u"].max())
    outer, inner = kept[kept["abs_u"] >= limit], kept[kept["abs_u"] < limit]
    un = (
        "; never touched (reachability table): taxels "
        + ", ".join(
            f"{int(r.target)} (|u| {100 * r.abs_u:.1f} cm)" for r in unreachable.itertuples()
        )
        + " (left out)"
        if len(unreachable)
        else ("; reachability unknown" if rates["reachable"].isna().all() else "")
    )
    evidence = (
        f"exact rate outer columns (|u| >= {100 * limit:.1f} cm, {len(outer)} taxels) "
        f"{outer['exact_rate'].mean():.2f} vs inner ({len(inner)}) {inner['exact_rate'].mean():.2f}; "
        f"Spearman rho {test.statistic:.2f} over {len(kept)} taxels{un}"
    )
    n = min(len(e.trials) for e in exps)
    label = exps[0].task_label + " (pooled: " + ", ".join(e.strategy_label for e in exps) + ")"
    return [
        make_draft(
            RULES["sides-hardest"],
            label,
            setting,
            basis,
            s,
            test.statistic,
            test.p,
            bool(test.statistic < 0),
            n,
            evidence,
            exps,
        )
    ]
