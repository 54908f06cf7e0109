"""The paper's findings, each a function with its rule stated as data, checked on saved results.

The paper (Gama et al. 2020) finds: RMB generates almost no touches; goal babbling touches far
more; DGB reaches the most taxels, with a clear MRE decrease on high-res skin; DO brings no clear
gain; reaching the head works better than the torso; the hardest taxels are on the sides of the
torso. On the MRE it adds: RMB and DGB + DO have the highest MRE, the others' are similar, the
MRE stays flat over time, and on high-res skin DGB's MRE falls clearly. Each function below returns one :class:`~selftouch.plots.compare.Draft` per comparison and
basis (equal iterations, equal movements); :func:`all_findings` adds the ablation studies' findings
(:mod:`selftouch.plots.ablations`) and the whole-body study's
(:mod:`selftouch.plots.whole_body_findings`) and the sensitivity study's
(:mod:`selftouch.plots.sensitivity`: findings 3 and 4 at tuned noise), corrects every p-value of the report together (Holm)
and gives the verdicts.

The paper's findings are checked on every setting whose experiments run the paper's strategies
(no strategy override such as an equal inverse noise); under a motor-noise or collision-rule
variant they are checked again per level, which shows whether each verdict still holds there.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable

import numpy as np
import pandas as pd

from .analysis import one_sample_test, spearman_test, welch_test
from .compare import (
    BASES,
    Draft,
    Finding,
    Rule,
    best_of,
    finalize,
    fmt_p,
    make_draft,
    merge_equal_bases,
    per_trial_denominators,
    runs_paper_strategies,
    samples,
)
from .data import taxel_exact_rates, tests_at_movements
from .labels import setting_label, variant_key
from .load import Experiment, Results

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
    "mre_rmb_do_highest",
    "mre_others_similar",
    "mre_flat_over_time",
    "dgb_mre_falls_high_res",
    "paper_findings",
    "all_findings",
]

#: A test taxel is on the side ("outer column") when its |u| is at least this fraction of the
#: largest |u| of the part's test taxels.
OUTER_FRACTION = 2 / 3

#: The paper's findings as data (id -> rule).
RULES: dict[str, Rule] = {
    r.id: r
    for r in (
        Rule(
            "rmb-few-touches",
            "RMB generates almost no touches",
            "paper",
            "effect",
            "RMB touches per 100 movements (or iterations)",
            "RMB's mean number of touching movements per 100 movements (per 100 iterations on "
            "the iterations basis) is below 10; one-sample t-test against 10.",
            threshold=10.0,
        ),
        Rule(
            "goal-more-touches",
            "Goal babbling touches far more than RMB",
            "paper",
            "effect",
            "smallest ratio of a goal-babbling strategy's mean touches to RMB's",
            "Every goal-babbling strategy without DO (RGB, DGB, SAGG-RIAC) makes more touching "
            "movements in total than RMB; p = the largest of the one-sided Welch t-tests "
            "(each strategy against RMB; an intersection-union test).",
        ),
        Rule(
            "dgb-most-taxels",
            "DGB reaches the most taxels (best coverage)",
            "paper",
            "effect",
            "best DGB minus best other strategy, test taxels reached exactly",
            "Among the strategies without DO, the best DGB variant reaches more test taxels "
            "exactly (by each target's best try) than the best other strategy; one-sided Welch "
            "t-test.",
        ),
        Rule(
            "dgb-lowest-mre-high-res",
            "DGB lowers the MRE most on high-res skin",
            "paper",
            "effect",
            "best DGB minus best other strategy, final MRE (cm)",
            "On high-res skin, among the strategies without DO, the best DGB variant has a lower "
            "mean MRE than the best other strategy; one-sided Welch t-test.",
        ),
        Rule(
            "do-no-clear-gain",
            "DO brings no clear gain",
            "paper",
            "absence",
            "X + DO minus X, test taxels reached exactly",
            "X + DO against the same strategy X without DO: a clear gain is significantly more "
            "test taxels reached exactly or a significantly lower MRE (one-sided Welch t-tests; "
            "p = twice the smaller, Bonferroni over the two measures); the finding holds unless "
            "the gain is significant.",
        ),
        Rule(
            "head-better-than-torso",
            "Reaching the head works better than the torso",
            "paper",
            "effect",
            "head minus torso exact rate",
            "Per strategy (motor babbling left out: it reaches almost nothing) and resolution, the exact rate (the fraction of evaluation tries that "
            "touch the target taxel itself) is higher on the head than on the torso; one-sided "
            "Welch t-test. (MRE in cm is not compared across parts: their projections differ in "
            "scale.)",
        ),
        Rule(
            "sides-hardest",
            "The hardest taxels are on the sides of the torso",
            "paper",
            "effect",
            "Spearman rho of a taxel's exact rate against its |u|",
            "Per torso setting, pooled over every strategy but motor babbling: each test taxel's "
            "exact rate over all trials and tries falls with its lateral position |u| (Spearman "
            "rho < 0, one-sided); the outer columns are the taxels with |u| >= 2/3 of the largest. "
            "Taxels the shipped reachability table marks never touched (taxels.csv reachable = "
            "false: no posture at rest and no movement of a large noisy search touched them; "
            "benchmarks/reachability.py) are left out and listed: a geometric impossibility is "
            "not a learning difficulty.",
        ),
        Rule(
            "mre-rmb-do-highest",
            "RMB and DGB + DO have the highest MRE",
            "paper",
            "effect",
            "lower of RMB's and DGB + DO's mean final MRE minus the highest other (cm)",
            "Per setting, RMB and DGB + DO (those of the two that ran) each have a higher mean "
            "MRE than every other strategy; p = the largest of the one-sided Welch t-tests "
            "(each of them against each other strategy; an intersection-union test).",
        ),
        Rule(
            "mre-others-similar",
            "The other strategies' MRE are similar",
            "paper",
            "absence",
            "largest minus smallest mean final MRE of the others (cm)",
            "Per setting, the strategies other than RMB and DGB + DO (RGB, DGB 15x15, DGB 32x32, "
            "RGB + DO): a clear difference is a significant two-sided Welch t-test between any "
            "two of them (p = the smallest, times the number of pairs: Bonferroni); the finding "
            "holds unless a difference is significant.",
        ),
        Rule(
            "mre-flat-over-time",
            "The MRE stays flat over time",
            "paper",
            "absence",
            "mean change of a trial's MRE from its first to its last checkpoint (cm)",
            "Per setting and strategy (motor babbling left out: it reaches almost nothing; DGB on "
            "high-res skin left out: the paper says its MRE falls), each trial's MRE at its last "
            "checkpoint minus at its first checkpoint where it reached something: a clear change "
            "is a significant two-sided one-sample t-test of the changes against 0; the finding "
            "holds unless the change is significant. Checked on the iterations basis only: a "
            "trend within one experiment does not depend on the basis.",
        ),
        Rule(
            "dgb-mre-falls-high-res",
            "On high-res skin DGB's MRE falls clearly",
            "paper",
            "effect",
            "mean change of a trial's MRE from its first to its last checkpoint (cm)",
            "Per high-res setting and DGB variant (without DO), each trial's MRE at its last "
            "checkpoint minus at its first checkpoint where it reached something is below 0; "
            "one-sided one-sample t-test. Checked on the iterations basis only.",
        ),
    )
}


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


def paper_findings(results: Results) -> list[Draft]:
    """Every paper finding on every setting that runs the paper's strategies, on both bases.

    Deep-RL experiments (``study rl``) are left out: the paper's findings are about its own
    strategies; the RL comparison is :func:`selftouch.plots.ablations.goal_babbling_vs_rl`.
    """
    results = results.without(lambda e: e.is_rl)
    drafts: list[Draft] = []
    per_setting = (
        rmb_few_touches,
        goal_babbling_more_touches,
        dgb_most_taxels,
        dgb_lowest_mre_high_res,
        do_no_clear_gain,
        sides_hardest,
        mre_rmb_do_highest,
        mre_others_similar,
        mre_flat_over_time,
        dgb_mre_falls_high_res,
    )
    for func in per_setting:
        for setting in results.settings:
            if runs_paper_strategies(results, setting):
                for basis in BASES:
                    drafts.extend(func(results, setting, basis))
    for basis in BASES:
        drafts.extend(head_better_than_torso(results, basis))
    return drafts


def all_findings(results: Results) -> list[Finding]:
    """The paper's, the ablation studies' and the whole-body study's findings, Holm-corrected
    together (one family), with verdicts."""
    from .ablations import ablation_findings
    from .sensitivity import is_sensitivity_experiment, sensitivity_findings
    from .whole_body_findings import whole_body_findings

    tuned = sensitivity_findings(results)
    rest = results.without(lambda e: is_sensitivity_experiment(results, e))
    drafts = [*paper_findings(rest), *ablation_findings(rest), *whole_body_findings(rest)]
    return finalize(merge_equal_bases([*tuned, *drafts]))
