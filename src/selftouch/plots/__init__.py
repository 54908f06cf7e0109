"""Figures, findings and reports of a study, made from the results on disk (``docs/results-format.md``).

Quick use::

    from selftouch.plots import plot_results, write_report
    plot_results(Path("results/2024-..."))          # -> results/.../figures/*.png, *.pdf
    write_report(Path("results/2024-..."), "html")  # -> results/.../report.html (self-contained)

Modules, one concept each: :mod:`~selftouch.plots.load` (reading), :mod:`~selftouch.plots.data`
(data work behind the figures), :mod:`~selftouch.plots.analysis` (statistics),
:mod:`~selftouch.plots.findings` and :mod:`~selftouch.plots.ablations` (the claims checked, each
with its rule), :mod:`~selftouch.plots.figures` and :mod:`~selftouch.plots.spaces` (drawing),
:mod:`~selftouch.plots.tables` (the report's tables) and :mod:`~selftouch.plots.report`
(rendering with jinja2 templates). Whole-body experiments have their own:
:mod:`~selftouch.plots.whole_body` (their data per setting), :mod:`~selftouch.plots.whole_body_figures`
and :mod:`~selftouch.plots.whole_body_findings`.
"""

from __future__ import annotations

import importlib
from typing import Any

#: Public name -> the submodule that defines it. Names are imported on first use, so the command
#: line can build its parser (``selftouch.cli``) without importing matplotlib.
_EXPORTS = {
    **dict.fromkeys(("bootstrap_ci", "holm", "mean_ci", "welch_test"), "analysis"),
    **dict.fromkeys(
        ("MIN_REACHED_FRACTION", "classify_targets", "final_metrics", "final_tests"), "data"
    ),
    **dict.fromkeys(("FIGURES_DIR", "figure_names", "plot_results"), "draw"),
    **dict.fromkeys(
        (
            "STYLE",
            "plot_mre",
            "plot_summary",
            "plot_touches",
            "plot_variant_effect",
            "save_figure",
            "strategy_styles",
        ),
        "figures",
    ),
    "all_findings": "verdicts",
    **dict.fromkeys(("Experiment", "Results", "ResultsError", "load_results"), "load"),
    "write_report": "report",
    **dict.fromkeys(
        ("plot_interest_maps", "plot_observation_space", "plot_taxel_difficulty"), "spaces"
    ),
    **dict.fromkeys(("WholeBodyResults", "load_whole_body"), "whole_body"),
    **dict.fromkeys(
        ("plot_module_choices", "plot_module_curves", "plot_module_spaces"), "whole_body_figures"
    ),
}

__all__ = [
    "plot_results",
    "write_report",
    "load_results",
    "all_findings",
    "Results",
    "Experiment",
    "ResultsError",
    "plot_mre",
    "plot_touches",
    "plot_observation_space",
    "plot_interest_maps",
    "plot_taxel_difficulty",
    "plot_summary",
    "plot_variant_effect",
    "save_figure",
    "classify_targets",
    "final_tests",
    "final_metrics",
    "mean_ci",
    "bootstrap_ci",
    "welch_test",
    "holm",
    "strategy_styles",
    "STYLE",
    "MIN_REACHED_FRACTION",
    "FIGURES_DIR",
    "figure_names",
    "WholeBodyResults",
    "load_whole_body",
    "plot_module_choices",
    "plot_module_curves",
    "plot_module_spaces",
]


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'selftouch.plots' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"selftouch.plots.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
