"""The report of a results directory: Markdown, self-contained HTML, or the findings as JSON.

This module only arranges what the other modules computed (findings, tables, figures) into a
view and renders it with the jinja2 templates in ``selftouch/plots/templates/``. The HTML report
embeds its figures as data URIs and needs no other file; the Markdown report links them
relatively. Both start with a table of contents and the findings table.
"""

from __future__ import annotations

import datetime as _dt
import json
import re
from pathlib import Path
from typing import Any

import jinja2
import numpy as np
import pandas as pd

from selftouch.atomic import atomic_write

from .analysis import BOOTSTRAP_SEED, N_RESAMPLES
from .compare import BASIS_TEXT, COMMON_RULE, Finding, fmt_p
from .data import all_notes
from .draw import FIGURES_DIR, figure_names, plot_results
from .load import Results, load_results
from .report_cells import image_src, pm, verdict_class
from .report_whole_body import whole_body_sections
from .sensitivity import sensitivity_sections
from .tables import SUMMARY_COLUMNS, strategy_tests, summary_table
from .verdicts import all_findings

__all__ = ["write_report", "report_context", "render", "findings_json", "FORMATS"]

#: Report formats and their file suffixes.
FORMATS = ("md", "html", "json")

_FIG_CAPTIONS = {
    "mre_vs_iterations": "Mean reaching error in the observation space (cm) against iterations: "
    "mean over trials, band = 95 % t confidence interval; one panel per setting. Per target the "
    "best of its evaluation tries counts; targets no try reached are left out.",
    "mre_vs_movements": "Mean reaching error (cm) against movements (mean over trials at each "
    "checkpoint; DO executes several movements per iteration).",
    "touches": "Touching movements per 100 iterations (per evaluation interval), mean and 95 % CI.",
    "motor_noise": "Final exact rate and MRE against the execution (motor) noise of the body: "
    "mean and 95 % t confidence interval over trials at the last checkpoint, one row per task.",
    "summary": "Final evaluation per trial: MRE, test taxels reached exactly (by each target's "
    "best try), exact rate (fraction of all tries touching the target taxel itself), total "
    "touches. Box: quartiles, line: median, whiskers: the farthest trials within 1.5 x the "
    "interquartile range of the box; diamond: mean; dots: the trials.",
}
_SETTING_CAPTIONS = {
    "observation": "Observation space after the last iteration (goals blue; test taxels reliably "
    "exact, i.e. whose best try is exact in >= 60 % of the trials, green (this count is not the "
    "mean 'exact' per trial of the other figures), with error orange with a circle of radius "
    "error/5, reached in < 60 % of trials red; taxels the reachability table marks never touched: "
    "grey open squares; all taxels black on high-res skin; the colours of docs/experiments.md). "
    "A taxel's error is the mean of its best-try error over the trials that reached some taxel "
    "(the paper's average error).",
    "interest": "DGB interest maps, mean over trials, at three checkpoints.",
    "taxels": "Exact rate of every test taxel (all trials and tries at the last checkpoint) "
    "against its distance |u| from the midline; grey open squares: never touched (reachability "
    "table).",
}


def _fmt(x: Any, nd: int) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{nd}f}"


def _finding_rows(findings: list[Finding], refs: dict[str, str]) -> list[dict[str, Any]]:
    return [
        {
            "finding": f.finding,
            "setting": f.setting,
            "basis": f.basis,
            "compared_at": f.compared_at or "n/a",
            "verdict": f.verdict,
            "verdict_class": verdict_class(f.verdict),
            "statistic": "n/a" if not np.isfinite(f.statistic) else f"{f.statistic:.3g}",
            "statistic_name": f.statistic_name,
            "p": fmt_p(f.p),
            "p_raw": fmt_p(f.p_raw),
            "n": f.n,
            "evidence": f.evidence,
            "notes": list(f.notes),
            "rule_ref": refs[f.id],
        }
        for f in findings
    ]


def _rules(findings: list[Finding]) -> list[dict[str, str]]:
    from .ablations import RULES as ABLATION_RULES
    from .paper_rules import RULES as PAPER_RULES
    from .sensitivity import RULES as SENSITIVITY_RULES
    from .whole_body_findings import RULES as WHOLE_BODY_RULES

    rules = {**PAPER_RULES, **ABLATION_RULES, **WHOLE_BODY_RULES, **SENSITIVITY_RULES}
    used = list(dict.fromkeys(f.id for f in findings))
    return [
        {
            "ref": f"R{i + 1}",
            "id": k,
            "claim": rules[k].claim,
            "text": rules[k].text,
            "source": rules[k].source,
        }
        for i, k in enumerate(used)
    ]


def _robustness(findings: list[Finding]) -> list[dict[str, Any]]:
    """Per paper finding: its verdict at every variant level (motor noise, collision rule, ...)."""
    paper = [f for f in findings if f.source == "paper" and f.variant]
    tables = []
    for basis in ("iterations", "movements"):
        rows = [f for f in paper if f.basis == basis]
        variants = list(dict.fromkeys(f.variant for f in rows))
        if not rows:
            continue
        cells: dict[tuple[str, str], dict[str, str]] = {}
        for f in rows:
            cells.setdefault((f.finding, f.group), {})[f.variant] = f.verdict
        tables.append(
            {
                "basis": basis,
                "head": ["finding", "setting", *variants],
                "rows": [[k[0], k[1], *(v.get(x, "") for x in variants)] for k, v in cells.items()],
            }
        )
    return tables


def _ci(row: pd.Series, col: str, nd: int) -> str:
    lo, hi = row.get(f"{col}_ci_low", np.nan), row.get(f"{col}_ci_high", np.nan)
    return "n/a" if not np.isfinite(lo) else f"[{lo:.{nd}f}, {hi:.{nd}f}]"


def _summary(tab: pd.DataFrame) -> dict[str, Any]:
    head = ["strategy", "trials"]
    for c, lab, _ in SUMMARY_COLUMNS:
        head.append(lab)
        if c in ("mre_cm", "reached_exact"):
            head.append(f"{lab} 95 % CI")
    rows = []
    for _, row in tab.iterrows():
        cells = [str(row["label"]), str(row["trials"])]
        for c, _, nd in SUMMARY_COLUMNS:
            cells.append(pm(row, c, nd))
            if c in ("mre_cm", "reached_exact"):
                cells.append(_ci(row, c, nd))
        rows.append(cells)
    return {"head": head, "rows": rows, "n_text": 1}


def _tests(tests: pd.DataFrame) -> dict[str, Any]:
    head = ["metric", "best", "vs", "mean best", "mean other", "difference", "t", "p (two-sided)"]
    rows = []
    for _, t in tests.iterrows():
        nd = 2 if t["metric"] == "mre_cm" else 1
        metric = "final MRE (cm)" if t["metric"] == "mre_cm" else "test taxels reached exactly"
        rows.append(
            [
                metric,
                t["best_label"],
                t["label"],
                _fmt(t["best_mean"], nd),
                _fmt(t["mean"], nd),
                _fmt(t["mean_diff"], nd),
                _fmt(t["t"], 2),
                fmt_p(t["p"]),
            ]
        )
    return {"head": head, "rows": rows, "n_text": 3}


def _provenance(r: Results) -> list[str]:
    items = [
        f"study {k}: {v}"
        for k, v in r.study.items()
        if isinstance(v, str | int | float) and k != "hash"
    ]
    skipped = r.skipped_counts
    kinds = f"{len(r.experiments)} experiment(s)"
    if r.whole_body:
        kinds = f"{len(r.experiments)} single-part and {len(r.whole_body)} whole-body experiment(s)"
    items.append(
        f"{kinds}, {r.n_trials} complete trial(s)"
        + "".join(f", {n} {status} trial(s) skipped" for status, n in sorted(skipped.items()))
    )
    modes = sorted({str(e.mode) for e in [*r.experiments, *r.whole_body]})
    items.append("motion mode: " + ", ".join(modes))
    versions = trial_versions(r)
    if len(versions) > 1:
        items.append(
            "the trials were run by different versions: "
            + "; ".join(f"{v}: {', '.join(trials)}" for v, trials in versions.items())
        )
    return items


def trial_versions(r: Results) -> dict[str, list[str]]:
    """``"selftouch X (MuJoCo Y)"`` -> the complete trials (``experiment/trial-NNN``) it ran."""
    from selftouch.experiments import results as results_format

    found: dict[str, list[str]] = {}
    pairs = [(e, r.metrics) for e in r.experiments] + [(e, r.modules) for e in r.whole_body]
    for e, frame in pairs:
        trials = sorted(set(frame.loc[frame["experiment"] == e.name, "trial"].astype(int)))
        for trial in trials:
            where = results_format.trial_dir(e.path, trial)
            try:
                versions = results_format.read_meta(where).get("versions") or {}
            except results_format.ResultsError:
                versions = {}
            if not isinstance(versions, dict):
                versions = {}
            key = (
                f"selftouch {versions.get('selftouch', '?')} (MuJoCo {versions.get('mujoco', '?')})"
            )
            found.setdefault(key, []).append(f"{e.name}/{where.name}")
    return dict(sorted(found.items()))


def report_context(results: Results, fmt: str, out: Path, fig_dir: Path) -> dict[str, Any]:
    """Everything the templates show, as plain data (strings, lists, dicts)."""
    from selftouch import __version__

    r = results
    findings = all_findings(r)
    rules = _rules(findings)
    refs = {x["id"]: x["ref"] for x in rules}
    figures = [
        {"name": n, "caption": c, "src": image_src(fig_dir / f"{n}.png", fmt, out)}
        for n, c in _FIG_CAPTIONS.items()
        if (fig_dir / f"{n}.png").is_file()
    ]
    sections = []
    # a sensitivity study: one section per task (its settings mix tuning and fresh trials)
    for s in sensitivity_sections(r):
        png = fig_dir / f"{s.pop('figure')}.png"
        s["tests"] = _tests(s["tests"])
        caption = "Exact reaches and MRE at the final checkpoint against the inverse-model noise."
        s["figures"] = [{"name": png.stem, "caption": caption, "src": image_src(png, fmt, out)}]
        s["figures"] = s["figures"] if png.is_file() else []
        sections.append(s)
    for setting in [] if sections else r.settings:
        tab = summary_table(r, setting)
        notes = r.notes_of(setting)
        sec_figs = []
        for prefix, cap in _SETTING_CAPTIONS.items():
            p = fig_dir / f"{prefix}_{setting}.png"
            if p.is_file():
                extra = (" Note: " + "; ".join(notes) + ".") if notes else ""
                sec_figs.append(
                    {"name": p.stem, "caption": cap + extra, "src": image_src(p, fmt, out)}
                )
        sections.append(
            {
                "anchor": "setting-" + "".join(ch if ch.isalnum() else "-" for ch in setting),
                "title": f"Setting: {r.setting_label(setting)}",
                "notes": notes,
                "intro": (
                    f"Final evaluation at iteration {_fmt(tab['iteration'].max(), 0)} over "
                    f"{_fmt(tab['n_targets'].max(), 0)} test taxels, "
                    f"{_fmt(tab['eval_repeats'].max(), 0)} tries each; mean \u00b1 sd over trials; "
                    f"95 % CI = percentile bootstrap of the mean ({N_RESAMPLES} resamples, numpy "
                    f"Generator seeded {BOOTSTRAP_SEED}). exact / with error / unreached count each "
                    "target by its best try; the exact and touch rates are over all tries."
                ),
                "summary": _summary(tab),
                "tests": _tests(strategy_tests(r, setting)),
                "figures": sec_figs,
            }
        )
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return {
        "title": f"selftouch report: {r.root.resolve().name}",
        "intro": (
            f"Generated {now} by selftouch {__version__} from the results in {r.root}. Every "
            "number below is computed from the saved files (docs/results-format.md)."
        ),
        "provenance": _provenance(r),
        "notes": all_notes(r),
        "findings": _finding_rows(findings, refs),
        "rules": rules,
        "basis_text": BASIS_TEXT,
        "common_rule": COMMON_RULE,
        "robustness": _robustness(findings),
        "figures": figures,
        "sections": sections,
        "whole_body": whole_body_sections(r, findings, refs, fmt, out, fig_dir),
        "warnings": list(r.warnings),
    }


#: In the Markdown report, a ``<`` that could open an HTML tag, comment or declaration.
_TAG_START = re.compile(r"<(?=[A-Za-z/!?])")


def _md_safe(value: Any) -> Any:
    """A Markdown expression's text with raw HTML made inert (``<script>`` -> ``&lt;script>``)."""
    return _TAG_START.sub("&lt;", value) if isinstance(value, str) else value


def _environment(fmt: str = "html") -> jinja2.Environment:
    env = jinja2.Environment(
        finalize=_md_safe if fmt == "md" else None,
        loader=jinja2.PackageLoader("selftouch.plots", "templates"),
        autoescape=jinja2.select_autoescape(enabled_extensions=("html", "html.j2")),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined,
    )
    env.filters["md"] = lambda s: str(s).replace("|", "\\|").replace("\n", " ")
    return env


def render(context: dict[str, Any], fmt: str) -> str:
    """The report text of a context from :func:`report_context` (``fmt`` ``"md"`` or ``"html"``)."""
    return _environment(fmt).get_template(f"report.{fmt}.j2").render(**context)


def findings_json(results: Results) -> str:
    """The findings as a JSON list of records (``finding, setting, verdict, rule, statistic, p, n``, ...)."""
    records = [f.to_dict() for f in all_findings(results)]
    versions = trial_versions(results)
    if len(versions) > 1:  # only then: the findings of a one-version study are the list above
        records.append({"finding": "mixed-versions", "trials_by_version": versions})
    return json.dumps(records, indent=2, allow_nan=False) + "\n"


def write_report(
    results_dir: Path | str,
    format: str = "md",  # noqa: A002  (the CLI's word)
    *,
    out: Path | str | None = None,
    redraw: bool = False,
    results: Results | None = None,
) -> Path:
    """Write the report of a results directory.

    Args:
        results_dir: a study, experiment or trial directory.
        format: ``"md"`` (Markdown, figures linked), ``"html"`` (self-contained: figures embedded)
            or ``"json"`` (the findings as data; no figures drawn).
        out: the report file; default ``results_dir/report.<format>``.
        redraw: redraw the figures even when ``results_dir/figures/`` already has them.
        results: already loaded results of ``results_dir``.

    Returns:
        The path of the report.

    Raises:
        ResultsError: ``results_dir`` does not exist or holds no complete trial.
        ValueError: unknown ``format``.
    """
    if format not in FORMATS:
        raise ValueError(f"format must be one of {list(FORMATS)}; got {format!r}.")
    results_dir = Path(results_dir)
    r = results if results is not None else load_results(results_dir)
    out_path = Path(out) if out is not None else results_dir / f"report.{format}"
    if format == "json":
        text = findings_json(r)
    else:
        fig_dir = results_dir / FIGURES_DIR
        if redraw or not all((fig_dir / f"{n}.png").is_file() for n in figure_names(r)):
            plot_results(results_dir, formats=("png", "pdf"), results=r)
        text = render(report_context(r, format, out_path, fig_dir), format)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(out_path, text.encode("utf-8"))  # unique temporary name, never through a link
    return out_path
