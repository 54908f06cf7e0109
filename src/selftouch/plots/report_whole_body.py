"""The report's whole-body sections: per setting the statements, the final table, the figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from .compare import Finding
from .load import Results
from .report_cells import image_src, pm, verdict_class
from .whole_body import load_whole_body, module_summary
from .whole_body_findings import RULES as WB_RULES

__all__ = ["whole_body_sections"]

_WHOLE_BODY_CAPTIONS = {
    "module_choices": "Module choices over iterations: per strategy, the share of each module "
    "(hand \u2192 part) among the choices of each iteration bin, mean over trials: the curriculum "
    "that emerges. AMB chooses in proportion to each module's interest (uniformly with "
    "probability eps, and while no module has an interest yet); random: uniform; fixed: one "
    "module at a time, the budget split evenly.",
    "module_exact": "Test taxels reached exactly per module (by each target's best try) against "
    "iterations (equal to movements: the modular agent makes one movement per iteration): mean "
    "over trials, band = 95 % t confidence interval.",
    "module_mre": "MRE per module (cm; targets no try reached left out) against iterations: mean "
    "over trials, band = 95 % t confidence interval.",
    "module_exact_by_chosen": "Test taxels reached exactly per module against the iterations "
    "spent on the module: faint markers are the trials' checkpoints, the line their mean (each "
    "trial interpolated linearly between its checkpoints; points fewer than half of the trials, "
    "or than 2, reach are not drawn), band = 95 % t confidence interval. A module also learns from the movements the "
    "other modules of its hand chose (one memory per hand), so it can improve before it is chosen.",
    "module_mre_by_chosen": "MRE per module (cm) against the iterations spent on the module "
    "(interpolated as above).",
    "module_spaces": "Goal spaces of every module at the last checkpoint (the rule of the "
    "observation-space figures): the module's goals blue (a subsample); test taxels reliably "
    "exact (exact in >= 60 % of the trials) green, with error orange with a circle of radius "
    "error/5, reached in < 60 % "
    "of trials red crosses; a taxel's error is the mean of its best-try error over the trials "
    "that reached some taxel. Frame: the module's taxels plus a quarter of their span (goals "
    "beyond it are not drawn).",
}


def _whole_body_table(summary: pd.DataFrame, labels: dict[str, str]) -> dict[str, Any]:
    head = [
        "strategy",
        "module",
        "trials",
        "test taxels",
        "reached exactly",
        "MRE (cm)",
        "share of iterations",
        "touches of the part",
    ]
    rows = []
    for _, row in summary.iterrows():
        rows.append(
            [
                labels.get(str(row["strategy"]), str(row["strategy"])),
                str(row["module"]),
                str(row["trials"]),
                str(row["n_targets"]),
                pm(row, "reached_exact", 1),
                pm(row, "mre_cm", 2),
                pm(row, "share", 2),
                pm(row, "cumulative_touches", 0),
            ]
        )
    return {"head": head, "rows": rows, "n_text": 2}


def whole_body_sections(
    r: Results, findings: list[Finding], refs: dict[str, str], fmt: str, out: Path, fig_dir: Path
) -> list[dict[str, Any]]:
    """One report section per whole-body setting: statements, final table, figures."""
    sections = []
    for setting in r.whole_body_settings:
        wb = load_whole_body(r, setting=setting)
        summary = module_summary(wb)
        labels = {e.strategy: e.strategy_label for e in wb.experiments}
        stems = [(k, f"{k}_{setting}") for k in _WHOLE_BODY_CAPTIONS if k != "module_spaces"]
        stems += [
            ("module_spaces", f"module_spaces_{setting}__{e.strategy}") for e in wb.experiments
        ]
        extra = (" Note: " + "; ".join(wb.notes) + ".") if wb.notes else ""
        figs = [
            {
                "name": stem,
                "caption": _WHOLE_BODY_CAPTIONS[key] + extra,
                "src": image_src(fig_dir / f"{stem}.png", fmt, out),
            }
            for key, stem in stems
            if (fig_dir / f"{stem}.png").is_file()
        ]
        statements = [  # the first modules, and AMB against the others over all parts
            {
                "claim": f.finding,
                "what": f.group.split(": ", 1)[-1],
                "verdict": f.verdict,
                "verdict_class": verdict_class(f.verdict),
                "evidence": f.evidence,
                "rule_ref": refs[f.id],
            }
            for f in findings
            if f.setting_key == setting
            and f.id in WB_RULES
            and (f.id == "whole-body-first-module" or f.group.endswith("all parts"))
        ]
        last = int(summary["iteration"].max()) if not summary.empty else 0
        repeats = {e.config.get("eval_repeats") for e in wb.experiments}
        sections.append(
            {
                "anchor": "whole-body-" + "".join(ch if ch.isalnum() else "-" for ch in setting),
                "title": f"Whole body: {wb.label}",
                "notes": wb.notes,
                "intro": (
                    f"{len(wb.modules)} modules (hand-part: {', '.join(wb.modules)}), every "
                    "one evaluated "
                    f"on its part's test taxels ({'/'.join(sorted(str(x) for x in repeats))} "
                    f"tries each). Final evaluation at iteration {last}: mean \u00b1 sd over "
                    "trials; reached exactly by each target's best try; share of iterations = "
                    "the fraction of the iterations that chose the module; touches of the part = "
                    "the movements of the module's hand that touched its part (whichever module "
                    "chose them). The modular agent makes one movement per iteration, so equal "
                    "iterations are equal movements. The findings on these experiments are in "
                    "the findings table (one Holm family with the others)."
                ),
                "statements": statements,
                "summary": _whole_body_table(summary, labels),
                "figures": figs,
            }
        )
    return sections
