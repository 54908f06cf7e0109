"""The whole-body study's findings: which module the agent turns to first, and whether AMB wins.

Each function returns :class:`~selftouch.plots.compare.Draft` rows like the paper's and the
ablation studies' findings; :func:`~selftouch.plots.verdicts.all_findings` corrects the p-values of
all of them together (one Holm family per report) and gives the verdicts, so a group with fewer
than :data:`~selftouch.plots.compare.MIN_TRIALS` complete trials gets "too few trials" here too.

The modular agent makes one movement per iteration (no direct optimization), so equal iterations
are equal movements: each finding is computed once, on the iterations basis.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import comb

import numpy as np

from .analysis import welch_test
from .compare import Draft, Rule
from .load import Results
from .whole_body import WholeBodyResults, final_exact, first_modules, load_whole_body, part_order

__all__ = [
    "RULES",
    "FIRST_FRACTION",
    "p_max_count",
    "first_module",
    "amb_more_taxels",
    "whole_body_drafts",
    "whole_body_findings",
]

#: The first module of a trial: the most frequent one among this fraction of its first
#: goal-babbling iterations.
FIRST_FRACTION = 0.1

_SAME_BASIS = (
    "The modular agent makes one movement per iteration, so equal iterations are equal movements."
)


@dataclass(frozen=True)
class _WindowRule(Rule):
    """A rule compared in a window of its own (its text says where), not at a checkpoint."""

    def describe(self, basis: str) -> str:
        """The rule text (no basis sentence: the window is in the text)."""
        return self.text


#: The whole-body findings as data (id -> rule).
RULES: dict[str, Rule] = {
    r.id: r
    for r in (
        _WindowRule(
            "whole-body-first-module",
            "The agent turns to one module first (more often than chance)",
            "whole-body",
            "effect",
            "fraction of trials whose first module is the most frequent first module",
            f"Per trial, the first module is the one chosen most often in the first "
            f"{100 * FIRST_FRACTION:g} % of the iterations after the first one that gave some module a "
            "non-zero interest (until then AMB chooses uniformly; bootstrap moves count, the "
            "choice is the policy's; ties: the first module in display order). The data point the "
            "claimed way when the most frequent first module comes first in more trials than "
            "chance gives in half of the repetitions of the study (p < 0.5); p = the exact "
            "probability that, with each trial's first module drawn uniformly from the m "
            "modules, some module comes first in at least as many trials (the maximum of a "
            "uniform multinomial). Checked for every module-selection policy but the fixed "
            "schedule (its order is set by design); the "
            f"random policy is the control. {_SAME_BASIS}",
        ),
        Rule(
            "whole-body-amb-more-taxels",
            "AMB module choice reaches more test taxels than random or fixed module choice",
            "whole-body",
            "effect",
            "AMB minus the other policy, test taxels reached exactly",
            "Per part (summed over the part's modules, both hands) and over all parts: test "
            "taxels reached exactly (by each target's best try) at the last checkpoint, AMB "
            "against each other module-selection policy running the same strategy inside the "
            f"modules; one-sided Welch t-test (AMB greater). {_SAME_BASIS}",
        ),
    )
}


def p_max_count(k: int, n: int, m: int) -> float:
    """P(the largest of the counts of ``n`` uniform draws over ``m`` categories is >= ``k``).

    Exact: the ways to spread ``n`` labelled trials over ``m`` modules with every count below
    ``k`` are counted category by category (``ways[t] = sum_j C(t, j) ways_before[t - j]``).
    """
    if n <= 0 or m <= 0 or k <= 0:
        return 1.0
    ways = [1] + [0] * n
    for _ in range(m):
        ways = [
            sum(comb(t, j) * ways[t - j] for j in range(min(t, k - 1) + 1)) for t in range(n + 1)
        ]
    return float(1 - Fraction(ways[n], m**n))


def _draft(
    wb: WholeBodyResults,
    rule: Rule,
    what: str,
    compared_at: str,
    statistic: float,
    p: float,
    support: bool,
    n: int,
    evidence: str,
) -> Draft:
    e = wb.experiments[0]
    group = f"{e.task_label}: {what}"
    return Draft(
        rule=rule,
        setting=f"{group}; {e.variant_label}" if e.variant_label else group,
        group=group,
        variant=e.variant_label,
        basis="iterations",
        compared_at=compared_at,
        statistic=statistic,
        p_raw=p,
        support=support,
        n=n,
        evidence=evidence,
        notes=tuple(wb.notes),
        setting_key=wb.setting,
    )


def _compared_at(iterations: np.ndarray) -> str:
    its = sorted({int(i) for i in iterations})
    if not its:
        return ""
    return f"iteration {its[0]}" if len(its) == 1 else f"iterations {its[0]}-{its[-1]}"


def first_module(wb: WholeBodyResults, *, fraction: float = FIRST_FRACTION) -> list[Draft]:
    """Per policy (not the fixed schedule): the module most trials turned to first."""
    first = first_modules(wb, fraction=fraction)
    m = len(wb.modules)
    drafts = []
    for strategy in wb.strategies:
        g = first[first["strategy"] == strategy]
        if wb.experiment(strategy).selection == "fixed" or g.empty or m < 2:
            continue
        counts = g["module"].value_counts()
        top = [x for x in wb.modules if counts.get(x, 0) == counts.max()][0]
        k, n = int(counts.max()), len(g)
        p = p_max_count(k, n, m)
        evidence = (
            f"{top} first in {k} of {n} trials ("
            + ", ".join(f"{x}: {int(counts[x])}" for x in wb.modules if x in counts)
            + f"; chance {1 / m:.2f} per module)"
        )
        drafts.append(
            _draft(
                wb,
                RULES["whole-body-first-module"],
                wb.label_of(strategy),
                f"first {100 * fraction:g} % of the informed choices",
                k / n,
                p,
                p < 0.5,
                n,
                evidence,
            )
        )
    return drafts


def amb_more_taxels(wb: WholeBodyResults) -> list[Draft]:
    """Per part and over all parts: AMB against each other policy with the same inner strategy."""
    final = final_exact(wb)
    drafts = []
    for amb in (e for e in wb.experiments if e.selection == "amb"):
        others = [
            e
            for e in wb.experiments
            if e.selection != "amb" and e.module_strategy == amb.module_strategy
        ]
        for other in others:
            parts = part_order(final.loc[final["part"] != "all parts", "part"].unique())
            for part in [*parts, "all parts"]:
                if part == "all parts" and len(parts) < 2:
                    continue  # one part: "all parts" would repeat it
                rows = final[final["part"] == part]
                a = rows[rows["strategy"] == amb.strategy]
                b = rows[rows["strategy"] == other.strategy]
                test = welch_test(a["reached_exact"], b["reached_exact"], alternative="greater")
                total = int(rows["n_targets"].max())
                evidence = (
                    f"mean {a['reached_exact'].mean():.1f} vs {b['reached_exact'].mean():.1f} of "
                    f"{total} test taxels"
                )
                drafts.append(
                    _draft(
                        wb,
                        RULES["whole-body-amb-more-taxels"],
                        f"{amb.strategy_label} vs {other.strategy_label}, {part.replace('_', ' ')}",
                        _compared_at(rows["iteration"].to_numpy()),
                        test.effect,
                        test.p,
                        bool(test.effect > 0),
                        min(test.n),
                        evidence,
                    )
                )
    return drafts


def whole_body_drafts(wb: WholeBodyResults, *, fraction: float = FIRST_FRACTION) -> list[Draft]:
    """Every whole-body finding of one setting (uncorrected)."""
    return [*first_module(wb, fraction=fraction), *amb_more_taxels(wb)]


def whole_body_findings(results: Results) -> list[Draft]:
    """Every whole-body finding of every whole-body setting of the results (uncorrected)."""
    drafts: list[Draft] = []
    for setting in results.whole_body_settings:
        drafts.extend(whole_body_drafts(load_whole_body(results, setting=setting)))
    return drafts
