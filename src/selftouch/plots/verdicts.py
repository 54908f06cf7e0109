"""Every finding of a report: the paper's on each setting, the ablation, whole-body and
sensitivity studies', Holm-corrected together (one family), with their verdicts."""

from __future__ import annotations

from .ablations import ablation_findings
from .compare import BASES, Draft, Finding, finalize, merge_equal_bases, runs_paper_strategies
from .findings import (
    dgb_lowest_mre_high_res,
    dgb_most_taxels,
    do_no_clear_gain,
    goal_babbling_more_touches,
    head_better_than_torso,
    rmb_few_touches,
    sides_hardest,
)
from .load import Results
from .mre_findings import (
    dgb_mre_falls_high_res,
    mre_flat_over_time,
    mre_others_similar,
    mre_rmb_do_highest,
)
from .sensitivity import is_sensitivity_experiment, sensitivity_findings
from .whole_body_findings import whole_body_findings

__all__ = ["paper_findings", "all_findings"]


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
    tuned = sensitivity_findings(results)
    rest = results.without(lambda e: is_sensitivity_experiment(results, e))
    drafts = [*paper_findings(rest), *ablation_findings(rest), *whole_body_findings(rest)]
    return finalize(merge_equal_bases([*tuned, *drafts]))
