"""The machinery of the findings: rules as data, per-trial samples at equal iterations or movements,
Holm's correction across a report and the verdicts.

A finding function (:mod:`selftouch.plots.findings`, :mod:`selftouch.plots.ablations`) returns
:class:`Draft` rows (raw one-sided p-values, whether the data point the claimed way, the smallest
group size); :func:`finalize` corrects the p-values of all rows of a report together and turns
each draft into a :class:`Finding` with its verdict.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
import pandas as pd

from .analysis import equal_movements, holm, value_at
from .load import STRATEGY_OVERRIDES, Experiment, Results

__all__ = [
    "ALPHA",
    "MIN_TRIALS",
    "BASES",
    "BASIS_TEXT",
    "COMMON_RULE",
    "Rule",
    "Draft",
    "Finding",
    "Samples",
    "samples",
    "finalize",
    "merge_equal_bases",
    "make_draft",
    "notes_of",
    "per_trial_denominators",
    "best_of",
    "runs_paper_strategies",
    "fmt_p",
    "VERDICTS",
]

#: Significance level of the verdicts (on Holm-corrected p-values).
ALPHA = 0.05
#: Fewer complete trials than this in any compared group: verdict "too few trials".
MIN_TRIALS = 5
#: The two bases every finding is computed on.
BASES = ("iterations", "movements")
#: Every verdict a finding can get.
VERDICTS = ("holds", "holds (not significant)", "does not hold", "too few trials", "not comparable")

BASIS_TEXT = {
    "iterations": "Compared at the last checkpoint (equal iterations).",
    "movements": (
        "Compared at equal movements: each trial's metric is interpolated linearly against its "
        "movements and read at the largest movement count every compared trial reached."
    ),
}
COMMON_RULE = (
    f"p-values are one-sided for the claimed direction and Holm-corrected across all findings of "
    f"the report; significant when the corrected p < {ALPHA}; fewer than {MIN_TRIALS} complete "
    f"trials in a compared group gives 'too few trials'."
)


@dataclass(frozen=True)
class Rule:
    """A finding's rule, as data.

    Attributes:
        id: stable key, e.g. ``"rmb-few-touches"``.
        claim: the claim checked, e.g. ``"RMB generates almost no touches"``.
        source: ``"paper"`` (one of the paper's findings) or the ablation study's name.
        kind: ``"effect"`` (the claim says there is a difference: holds when the data point the
            claimed way and p < alpha) or ``"absence"`` (the claim says there is no clear gain:
            does not hold only when a gain is significant).
        statistic: what the ``statistic`` column holds.
        text: the rule in words (the basis sentence and :data:`COMMON_RULE` are added).
        threshold: a number the rule uses (e.g. touches per 100), or None.
    """

    id: str
    claim: str
    source: str
    kind: Literal["effect", "absence"]
    statistic: str
    text: str
    threshold: float | None = None

    def describe(self, basis: str) -> str:
        """The full rule text on a basis."""
        return f"{self.text} {BASIS_TEXT[basis]}"


@dataclass(frozen=True)
class Draft:
    """A finding computed on the data, before the report-wide correction.

    Attributes:
        rule: the rule applied.
        setting: the human label of what was compared: ``group``, plus ``"; " + variant``.
        group: that label without the variant (the same for every level of an ablation).
        variant: the variant shared by the experiments compared (``""`` when none, or when the
            comparison is across variants).
        basis: ``"iterations"`` or ``"movements"``.
        compared_at: where, e.g. ``"iteration 1000"`` or ``"2480 movements"``.
        statistic: the rule's statistic on the data.
        p_raw: the uncorrected one-sided p-value (NaN when untestable).
        support: the data point the way the claim says (for ``"absence"`` rules: a gain shows).
        n: trials in the smallest compared group.
        evidence: the numbers behind it, one sentence.
        notes: stand-in notes of the experiments involved.
        comparable: False when the groups share no movement count.
    """

    rule: Rule
    setting: str
    group: str
    variant: str
    basis: str
    compared_at: str
    statistic: float
    p_raw: float
    support: bool
    n: int
    evidence: str
    notes: tuple[str, ...] = ()
    comparable: bool = True
    setting_key: str = ""


@dataclass(frozen=True)
class Finding:
    """A claim checked on the data: one row of the findings table (``report --format json``)."""

    id: str
    finding: str
    source: str
    setting: str
    group: str
    variant: str
    basis: str
    compared_at: str
    verdict: str
    rule: str
    statistic_name: str
    statistic: float
    p: float
    p_raw: float
    n: int
    evidence: str
    notes: tuple[str, ...] = field(default_factory=tuple)
    setting_key: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Plain data (NaN as None), the JSON report's record."""

        def clean(x: Any) -> Any:
            return None if isinstance(x, float) and not np.isfinite(x) else x

        return {
            "id": self.id,
            "finding": self.finding,
            "source": self.source,
            "setting": self.setting,
            "group": self.group,
            "variant": self.variant,
            "basis": self.basis,
            "compared_at": self.compared_at,
            "verdict": self.verdict,
            "rule": self.rule,
            "statistic_name": self.statistic_name,
            "statistic": clean(float(self.statistic)),
            "p": clean(float(self.p)),
            "p_raw": clean(float(self.p_raw)),
            "n": int(self.n),
            "evidence": self.evidence,
            "notes": list(self.notes),
        }


def fmt_p(p: float) -> str:
    """``"< 0.001"``, ``"0.042"`` or ``"n/a"``."""
    if not np.isfinite(p):
        return "n/a"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


@dataclass(frozen=True)
class Samples:
    """Per-trial values of one measure for several experiments at one comparison point.

    Attributes:
        values: experiment name -> the per-trial values (NaN where a trial has none).
        compared_at: e.g. ``"iteration 1000"`` or ``"2480 movements"``; ``""`` if not comparable.
        movements: the movement count compared at (None on the iterations basis or when the
            curves share no movement count).
        reason: why the experiments are not comparable (``""`` when they are).
    """

    values: dict[str, np.ndarray]
    compared_at: str
    movements: float | None
    reason: str = ""

    @property
    def comparable(self) -> bool:
        """Whether every experiment has values at the comparison point."""
        return bool(self.compared_at)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]

    def mean(self, name: str) -> float:
        """Mean of the finite values of one experiment (NaN when none)."""
        v = self.values[name]
        v = v[np.isfinite(v)]
        return float(v.mean()) if v.size else float("nan")

    def n(self, name: str) -> int:
        """Trials with a finite value."""
        return int(np.isfinite(self.values[name]).sum())


def _final_rows(results: Results, experiment: Experiment) -> pd.DataFrame:
    m = results.metrics[results.metrics["experiment"] == experiment.name]
    last = m.groupby("trial")["iteration"].transform("max")
    return m[m["iteration"] == last].sort_values("trial")


def samples(
    results: Results,
    experiments: Sequence[Experiment],
    measure: str,
    basis: str,
    *,
    origin: float | None = None,
    movements: float | None = None,
) -> Samples:
    """Per-trial values of ``measure`` (a ``metrics.csv`` column) for ``experiments``.

    Args:
        results: the loaded results.
        experiments: the compared experiments.
        measure: the column.
        basis: ``"iterations"`` (each trial's last checkpoint) or ``"movements"`` (interpolated at
            the largest movement count every trial of every experiment reached).
        origin: the measure's value at 0 movements, if known (0 for cumulative counts).
        movements: compare at this movement count instead of the largest common one.
    """
    if basis == "iterations":
        values = {
            e.name: _final_rows(results, e)[measure].to_numpy(dtype=float) for e in experiments
        }
        its = sorted({int(i) for e in experiments for i in _final_rows(results, e)["iteration"]})
        where = f"iteration {its[0]}" if len(its) == 1 else f"iterations {its[0]}-{its[-1]}"
        return Samples(values, where, None)
    if basis != "movements":
        raise ValueError(f"basis must be 'iterations' or 'movements'; got {basis!r}.")
    m = results.metrics
    curves = {
        e.name: [g for _, g in m[m["experiment"] == e.name].groupby("trial", sort=True)]
        for e in experiments
    }
    at = movements
    if at is None:
        at = equal_movements([c for cs in curves.values() for c in cs], origin=origin is not None)
    if at is None:
        first = {n: max(float(c["movements"].min()) for c in cs) for n, cs in curves.items() if cs}
        last = {n: min(float(c["movements"].max()) for c in cs) for n, cs in curves.items() if cs}
        late, early = max(first, key=first.__getitem__), min(last, key=last.__getitem__)
        label = {e.name: e.strategy_label for e in experiments}
        reason = (
            f"no common movement count: {label[late]}'s first checkpoint is at {first[late]:.0f} "
            f"movements, after {label[early]}'s last at {last[early]:.0f}; evaluate more often "
            "(a smaller eval_every) to compare them at equal movements"
        )
        return Samples({e.name: np.full(0, np.nan) for e in experiments}, "", None, reason)
    values = {
        name: np.array([value_at(c, measure, at, origin=origin) for c in cs])
        for name, cs in curves.items()
    }
    return Samples(values, f"{at:.0f} movements", float(at))


def make_draft(
    rule: Rule,
    setting: str,
    key: str,
    basis: str,
    s: Samples | None,
    statistic: float,
    p: float,
    support: bool,
    n: int,
    evidence: str,
    experiments: Sequence[Experiment],
) -> Draft:
    """A :class:`Draft` of ``rule`` compared at ``s`` (None: not comparable).

    ``setting`` is the label without the variant; the variant shared by ``experiments`` (if they
    share one) is appended, and their stand-in notes are collected.
    """
    variants = {e.variant_label for e in experiments}
    variant = variants.pop() if len(variants) == 1 else ""
    return Draft(
        rule=rule,
        setting=f"{setting}; {variant}" if variant else setting,
        group=setting,
        variant=variant,
        basis=basis,
        compared_at=s.compared_at if s is not None else "",
        statistic=statistic,
        p_raw=p,
        support=support,
        n=n,
        evidence=evidence,
        notes=notes_of(experiments),
        comparable=s is not None and s.comparable,
        setting_key=key,
    )


def per_trial_denominators(
    results: Results, exps: Sequence[Experiment], basis: str, movements: float | None
) -> dict[str, np.ndarray]:
    """Per trial, the iterations (iterations basis) or the movement count compared at."""
    m = results.metrics
    out = {}
    for e in exps:
        rows = m[m["experiment"] == e.name]
        if basis == "iterations":
            out[e.name] = rows.groupby("trial")["iteration"].max().sort_index().to_numpy(float)
        else:
            out[e.name] = np.full(rows["trial"].nunique(), float(movements or np.nan))
    return out


def best_of(s: Samples, exps: Sequence[Experiment], *, higher: bool) -> Experiment:
    """The experiment with the highest (or lowest) mean; NaN means never win."""
    means = {e.name: s.mean(e.name) for e in exps}
    key = (lambda e: means[e.name]) if higher else (lambda e: -means[e.name])
    return max(exps, key=lambda e: np.nan_to_num(key(e), nan=-np.inf))


def runs_paper_strategies(results: Results, setting: str) -> bool:
    """Whether a setting runs the paper's strategies (no strategy override in its variant)."""
    exps = results.experiments_of(setting)
    return bool(exps) and not any(exps[0].config.get(f) is not None for f in STRATEGY_OVERRIDES)


def notes_of(experiments: Sequence[Experiment]) -> tuple[str, ...]:
    """The stand-in notes of the experiments involved, without repeats."""
    return tuple(dict.fromkeys(n for e in experiments for n in e.notes))


def _verdict(draft: Draft, p: float) -> str:
    if not draft.comparable:
        return "not comparable"
    if draft.n < MIN_TRIALS:
        return "too few trials"
    significant = bool(np.isfinite(p) and p < ALPHA)
    if draft.rule.kind == "absence":
        return "does not hold" if draft.support and significant else "holds"
    if not draft.support:
        return "does not hold"
    return "holds" if significant else "holds (not significant)"


def merge_equal_bases(drafts: Sequence[Draft]) -> list[Draft]:
    """The drafts with each movements-basis draft that repeats its iterations-basis twin dropped.

    When every compared strategy makes one movement per iteration, "at equal movements" is the
    very comparison made "at equal iterations" (same point, numbers and test): it is reported
    once, on the iterations basis, its ``compared_at`` naming both, and counted once in Holm's
    correction.
    """

    def key(d: Draft) -> tuple[Any, ...]:
        same_p = "nan" if not np.isfinite(d.p_raw) else d.p_raw
        same_stat = "nan" if not np.isfinite(d.statistic) else d.statistic
        text = d.evidence.replace("movements", "iterations").replace("movement", "iteration")
        return (d.rule.id, d.setting, text, same_p, same_stat, d.n, d.support)

    twins = {key(d): d for d in drafts if d.basis == "iterations"}
    merged: dict[int, Draft] = {}
    out: list[Draft] = []
    for d in drafts:
        twin = twins.get(key(d)) if d.basis == "movements" else None
        if twin is not None and id(twin) not in merged:
            merged[id(twin)] = d
            continue
        out.append(d)
    return [
        replace(d, compared_at=f"{d.compared_at} = {merged[id(d)].compared_at}")
        if id(d) in merged
        else d
        for d in out
    ]


def finalize(drafts: Sequence[Draft]) -> list[Finding]:
    """Holm-correct the p-values of all testable drafts together and give each its verdict.

    Drafts with too few trials or no common comparison point keep their raw p but get no
    corrected one and do not count in the correction.
    """
    testable = [d.comparable and d.n >= MIN_TRIALS for d in drafts]
    raw = np.array([d.p_raw if ok else np.nan for d, ok in zip(drafts, testable, strict=True)])
    adjusted = holm(raw) if len(raw) else raw
    out = []
    for d, p in zip(drafts, adjusted, strict=True):
        out.append(
            Finding(
                id=d.rule.id,
                finding=d.rule.claim,
                source=d.rule.source,
                setting=d.setting,
                group=d.group,
                variant=d.variant,
                basis=d.basis,
                compared_at=d.compared_at,
                verdict=_verdict(d, float(p)),
                rule=f"{d.rule.describe(d.basis)} {COMMON_RULE}",
                statistic_name=d.rule.statistic,
                statistic=float(d.statistic),
                p=float(p),
                p_raw=float(d.p_raw),
                n=int(d.n),
                evidence=d.evidence,
                notes=d.notes,
                setting_key=d.setting_key,
            )
        )
    return out
