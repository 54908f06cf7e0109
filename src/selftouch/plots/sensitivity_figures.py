"""The sensitivity study's figure: final exact reaches and MRE against the inverse-model noise."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from .figures import strategy_styles
from .load import Results
from .sensitivity import is_sensitivity_experiment, sensitivity_record, tuning_table

__all__ = ["plot_sensitivity", "sensitivity_figures"]


def _draw_strategy(
    ax: Any,
    col: str,
    strategy: str,
    rows: pd.DataFrame,
    fresh: pd.DataFrame,
    style: dict,
    picked: Any,
    shift: float,
) -> None:
    """One strategy on one panel: its tuning curve and band, its range-ratio points, the chosen
    noise ringed and the fresh trials at it (stars)."""
    label = (rows["strategy_label"].tolist() or [strategy])[0]
    rad = rows[rows["unit"] == "rad"].sort_values("x")
    if not rad.empty:
        ax.plot(rad["x"], rad[col], color=style["color"], marker=style["marker"], label=label)
        ax.fill_between(
            rad["x"],
            rad[f"{col}_lo"],
            rad[f"{col}_hi"],
            color=style["color"],
            alpha=0.12,
            linewidth=0,
        )
    rr = rows[rows["unit"] == "range_ratio"]
    for r in rr.itertuples():
        ax.errorbar(
            [r.x * shift],
            [getattr(r, col)],
            yerr=_yerr(r, col),
            color=style["color"],
            marker=style["marker"],
            markerfacecolor="white",
            linestyle="none",
            capsize=2,
            linewidth=0.8,
        )
    if picked is None:
        return
    at = rows[np.isclose(rows["sigma"], float(picked["sigma"])) & (rows["unit"] == picked["unit"])]
    ax.scatter(
        at["x"],
        at[col],
        s=90,
        facecolors="none",
        edgecolors=style["color"],
        linewidths=1.2,
        zorder=5,
    )
    conf = fresh[
        np.isclose(fresh["sigma"], float(picked["sigma"])) & (fresh["unit"] == picked["unit"])
    ]
    for r in conf.itertuples():
        ax.errorbar(
            [r.x * shift * 1.12],
            [getattr(r, col)],
            yerr=_yerr(r, col),
            color=style["color"],
            marker="*",
            markersize=7,
            linestyle="none",
            capsize=2,
            linewidth=0.8,
            zorder=6,
        )


def _draw_direct_optimization(ax: Any, col: str, fresh: pd.DataFrame, styles: dict) -> None:
    """DO has no inverse noise: its fresh trials at CMA-ES's step, side by side."""
    do_rows = list(fresh[fresh["unit"].isna()].itertuples())
    for j, r in enumerate(do_rows):
        st = styles[r.strategy]
        ax.errorbar(
            [0.2 * 10 ** (0.05 * (j - (len(do_rows) - 1) / 2))],
            [getattr(r, col)],
            yerr=_yerr(r, col),
            color=st["color"],
            marker=st["marker"],
            markersize=6,
            linestyle="none",
            capsize=2,
            linewidth=0.9,
            label=f"{r.strategy_label} (fresh; CMA-ES step 0.2 rad)" if col == "exact" else None,
            zorder=6,
        )


def _finish_axes(ax: Any, tuning: pd.DataFrame, ticks: list[float], ylabel: str) -> None:
    """The scripts' values marked, the log noise axis and the labels."""
    for x, text in _script_marks(tuning):
        ax.axvline(x, color="0.45", linestyle=":", linewidth=0.8, zorder=0)
        ax.annotate(
            text,
            (x, 1.01),
            xycoords=("data", "axes fraction"),
            ha="center",
            va="bottom",
            fontsize=6.5,
            color="0.3",
        )
    ax.set_xscale("log")
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.set_ylim(bottom=0)
    ax.set_xlabel("inverse-model noise sigma (rad)")
    ax.set_ylabel(ylabel)


def _legend(fig: Figure, ax: Any) -> None:
    """The strategies' legend plus the marker kinds, under the panels."""
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], color="0.3", marker="o", markerfacecolor="white", linestyle="none"),
        Line2D(
            [], [], color="0.3", marker="o", markersize=9, markerfacecolor="none", linestyle="none"
        ),
        Line2D([], [], color="0.3", marker="*", markersize=7, linestyle="none"),
    ]
    labels += [
        "0.1 x joint range (at its mean in rad)",
        "chosen on tuning seeds",
        "chosen noise, fresh seeds",
    ]
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=6.5)


def plot_sensitivity(results: Results, task: str) -> Figure | None:
    """Exact reaches and MRE at the final checkpoint against the inverse-model noise, one task."""
    record = results.study.get("sensitivity") if results.study else None
    table = tuning_table(results)
    if table.empty or not isinstance(record, dict):
        return None
    table = table[table["task"] == task]
    tuning = table[table["phase"] == "tuning"]
    if tuning.empty:
        return None
    fresh = table[table["phase"] == "fresh"]
    choice = record.get("choice", {})
    strategies = list(dict.fromkeys([*tuning["strategy"], *fresh["strategy"]]))
    styles = strategy_styles(strategies)
    fig = Figure(figsize=(7.0, 2.9), layout="constrained")
    axes = fig.subplots(1, 2)
    n_tune = int(tuning["n"].min())
    n_fresh = int(fresh["n"].min()) if not fresh.empty else 0
    ticks = sorted({float(x) for x in tuning.loc[tuning["unit"] == "rad", "x"]})
    for ax, (col, ylabel) in zip(
        axes, (("exact", "test taxels reached exactly"), ("mre", "MRE (cm)")), strict=True
    ):
        offsets = np.linspace(-0.04, 0.04, max(len(strategies), 1))
        for i, strategy in enumerate(strategies):
            _draw_strategy(
                ax,
                col,
                strategy,
                tuning[tuning["strategy"] == strategy],
                fresh[fresh["strategy"] == strategy],
                styles[strategy],
                choice.get(f"{task}__{strategy}"),
                10 ** offsets[i],  # a small horizontal shift on the log axis, per strategy
            )
        _draw_direct_optimization(ax, col, fresh, styles)
        _finish_axes(ax, tuning, ticks, ylabel)
    label = tuning["task_label"].iloc[0]
    fig.suptitle(
        f"{label}: final checkpoint against the exploration noise\n"
        f"lines and bands: tuning seeds, mean and 95 % t-interval over {n_tune} trials; "
        f"stars: the chosen noise on fresh seeds ({n_fresh} trials)",
        fontsize=8,
    )
    _legend(fig, axes[0])
    return fig


def _yerr(r: Any, col: str) -> np.ndarray:
    mid, lo, hi = getattr(r, col), getattr(r, f"{col}_lo"), getattr(r, f"{col}_hi")
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return np.zeros((2, 1))
    return np.array([[mid - lo], [hi - mid]])


def _script_marks(tuning: pd.DataFrame) -> list[tuple[float, str]]:
    """The scripts' values on the x axis: DGB's 0.05 rad and RGB's 0.1 x joint range."""
    marks = []
    dgb = tuning[(tuning["unit"] == "rad") & np.isclose(tuning["sigma"], 0.05)]
    if not dgb.empty:
        marks.append((0.05, "DGB scripts"))
    rgb = tuning[(tuning["unit"] == "range_ratio") & np.isclose(tuning["sigma"], 0.1)]
    if not rgb.empty:
        marks.append((float(rgb["x"].iloc[0]), "RGB scripts"))
    return marks


def sensitivity_figures(results: Results) -> list[tuple[str, Any]]:
    """The sensitivity figures of these results: (file stem, drawing function)."""
    if sensitivity_record(results) is None:
        return []
    tasks = list(
        dict.fromkeys(e.task for e in results.experiments if is_sensitivity_experiment(results, e))
    )
    return [
        (f"sensitivity_{task}", (lambda t=task: plot_sensitivity(results, t))) for task in tasks
    ]
