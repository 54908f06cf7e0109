"""Figures in the observation space: what was reached, DGB's interest maps, taxel difficulty.

Drawn from saved results only (data work in :mod:`selftouch.plots.data`); axes in cm, equal aspect.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle

from selftouch import palette

from .data import (
    MIN_REACHED_FRACTION,
    classify_targets,
    final_tests,
    interest_means,
    subsample_goals,
    taxel_exact_rates,
)
from .figures import M_TO_CM, add_notes, as_results, grid_shape, strategy_styles, style
from .load import Experiment, Results

__all__ = [
    "plot_observation_space",
    "plot_interest_maps",
    "plot_taxel_difficulty",
    "C_EXACT",
    "C_ERROR",
    "C_UNREACHED",
    "C_UNREACHABLE",
    "UNREACHABLE_LABEL",
    "MAX_GOALS_SHOWN",
]

#: Goals drawn per panel of the observation-space plot (uniform subsample of all trials' goals).
MAX_GOALS_SHOWN = 2000

# selftouch.palette's roles (the same colours as show, replay and the gym render; the paper's were
# blue, magenta, red, grey): reliably exact, with error, unreached, goals, never touched.
C_EXACT = palette.HEX["touched"]
C_ERROR = palette.HEX["activated"]
C_UNREACHED = palette.HEX["unreached"]
C_GOAL = palette.HEX["goal"]
C_UNREACHABLE = palette.HEX["unreachable"]
#: Legend label of the taxels ``taxels.csv`` marks unreachable: the reachability table's "never".
UNREACHABLE_LABEL = "never touched (reachability table)"


def _marker(label: str, **kw) -> Line2D:
    return Line2D([], [], linestyle="none", label=label, **kw)


def plot_observation_space(
    results: Results | str | Path, setting: str | None = None, *, max_goals: int = MAX_GOALS_SHOWN
) -> Figure:
    """The observation space after the last iteration, one panel per strategy of a setting.

    The paper's rule: per trial a test taxel counts by its best try; a taxel's error is the mean
    of that error over the trials that reached some taxel, shown only when they are at least 60 %
    of the trials. Colours of :mod:`selftouch.palette`. Blue: goals (uniform subsample of all
    trials); green: *reliably exact*, the best try exact in at least 60 % of the trials (the
    paper: an average error of 0, which the body's noise makes almost impossible;
    :func:`~selftouch.plots.data.classify_targets`); this count is not "exact", the mean number of
    test taxels reached exactly per trial of the other figures and the report; orange: with error
    (circle of radius error/5); red: reached in fewer than 60 % of the trials; grey open squares:
    taxels the reachability table marks never touched (``taxels.csv`` reachable = false).
    High-res skins also show every taxel (black). Goal-space bounds dashed.

    Args:
        results: loaded results or a results directory.
        setting: the setting key; default the first one.
        max_goals: at most this many goals are drawn per panel.
    """
    r = as_results(results)
    setting = setting or r.settings[0]
    exps = r.experiments_of(setting)
    if not exps:
        raise KeyError(f"No setting {setting!r}. Available settings: {', '.join(r.settings)}.")
    with style():
        n = len(exps)
        bounds = [e.goal_bounds for e in exps if e.goal_bounds is not None]
        span = np.max([b[1] - b[0] for b in bounds], axis=0) if bounds else np.array([1.0, 0.6])
        aspect = float(span[1] / span[0])
        ncols = 1 if n == 1 else (3 if aspect > 1 and n >= 3 else 2)
        nrows = int(np.ceil(n / ncols))
        panel_w = min(3.5, 7.2 / ncols, 3.0 / aspect)
        fig = Figure(
            figsize=(max(panel_w * ncols, 6.0), nrows * (panel_w * aspect + 0.6) + 0.9),
            layout="constrained",
        )
        axes = fig.subplots(nrows, ncols, squeeze=False)
        goals = r.goals
        any_unreachable = False
        for ax, e in zip(axes.flat, exps, strict=False):
            g = goals[goals["experiment"] == e.name]
            any_unreachable |= _observation_panel(ax, r, e, g, max_goals, narrow=ncols > 2)
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        handles = _observation_legend(any_unreachable, any(e.is_high_res for e in exps))
        legend = fig.legend(handles=handles, loc="outside lower center", ncol=3)
        n_tests = int(r.tests.loc[r.tests["setting"] == setting, "target"].nunique())
        fig.suptitle(
            f"Observation space after the last iteration: {r.setting_label(setting)}  ({n_tests} test taxels)",
            fontsize=9,
            fontweight="bold",
        )
        add_notes(fig, r.notes_of(setting), legend)
        return fig


def _observation_legend(any_unreachable: bool, high_res: bool) -> list[Line2D]:
    """The legend of the observation-space figure (never-touched squares and all taxels only
    when drawn)."""
    handles = [
        _marker(
            "goals (subsample of all trials)",
            marker="o",
            markersize=2.5,
            color=C_GOAL,
            alpha=0.35,
        ),
        _marker(
            "reliably exact (exact in >= 60 % of trials)",
            marker="o",
            markersize=4,
            color=C_EXACT,
        ),
        _marker(
            "reached with error (circle radius = mean error / 5)",
            marker="o",
            markersize=5,
            color=C_ERROR,
            markerfacecolor="none",
            markeredgewidth=0.8,
        ),
        _marker(
            f"unreached (reached in < {100 * MIN_REACHED_FRACTION:.0f} % of trials)",
            marker="x",
            markersize=4.5,
            color=C_UNREACHED,
            markeredgewidth=1.3,
        ),
        Line2D([], [], linestyle="--", color="0.3", linewidth=0.8, label="goal-space bounds"),
    ]
    if any_unreachable:
        handles.append(
            _marker(
                UNREACHABLE_LABEL,
                marker="s",
                markersize=6,
                markerfacecolor="none",
                color=C_UNREACHABLE,
                markeredgewidth=1.0,
            )
        )
    if high_res:
        handles.insert(1, _marker("all taxels", marker=".", markersize=2.5, color="black"))
    return handles


def _draw_goals(ax: Axes, goals: pd.DataFrame, max_goals: int) -> None:
    """The strategy's goals (a subsample), or a note that motor babbling sets none."""
    g = subsample_goals(goals, max_goals)
    if len(g):
        ax.scatter(
            g["goal_u"] * M_TO_CM,
            g["goal_v"] * M_TO_CM,
            s=1.2,
            color=C_GOAL,
            alpha=0.2,
            linewidths=0,
            rasterized=True,
            zorder=1,
        )
    else:
        ax.text(
            0.5,
            0.05,
            "no goals (motor babbling)",
            transform=ax.transAxes,
            ha="center",
            va="bottom",
            fontsize=6.5,
            color="0.3",
        )


def _draw_goal_box(ax: Axes, bounds: tuple[np.ndarray, np.ndarray]) -> None:
    """The goal-space bounds, dashed."""
    lo, hi = bounds[0] * M_TO_CM, bounds[1] * M_TO_CM
    ax.add_patch(
        Rectangle(
            (lo[0], lo[1]),
            hi[0] - lo[0],
            hi[1] - lo[1],
            fill=False,
            linestyle="--",
            linewidth=0.8,
            edgecolor="0.3",
            zorder=2,
        )
    )


def _draw_targets(ax: Axes, cls: pd.DataFrame) -> None:
    """Test taxels by their final status: exact, with error (ringed by error / 5), unreached."""
    for status, colour, size in (("exact", C_EXACT, 10), ("error", C_ERROR, 3)):
        sel = cls[cls["status"] == status]
        ax.scatter(
            sel["target_u"] * M_TO_CM,
            sel["target_v"] * M_TO_CM,
            s=size,
            color=colour,
            linewidths=0,
            zorder=5,
        )
    for row in cls[cls["status"] == "error"].itertuples():
        ax.add_patch(
            Circle(
                (row.target_u * M_TO_CM, row.target_v * M_TO_CM),
                row.error_m * M_TO_CM / 5,
                fill=False,
                edgecolor=C_ERROR,
                linewidth=0.7,
                zorder=4,
            )
        )
    sel = cls[cls["status"] == "unreached"]
    ax.scatter(
        sel["target_u"] * M_TO_CM,
        sel["target_v"] * M_TO_CM,
        s=12,
        marker="x",
        color=C_UNREACHED,
        linewidths=1.1,
        zorder=6,
    )


def _draw_unreachable(ax: Axes, tax: pd.DataFrame) -> bool:
    """Test taxels never touched (reachability table) as open squares; whether there were any."""
    unreachable = (
        tax[tax["is_test"].astype(bool) & tax["reachable"].fillna(True).eq(False)]
        if not tax.empty
        else tax
    )
    if len(unreachable):
        ax.scatter(
            unreachable["u"] * M_TO_CM,
            unreachable["v"] * M_TO_CM,
            s=42,
            marker="s",
            facecolors="none",
            edgecolors=C_UNREACHABLE,
            linewidths=0.9,
            zorder=7,
        )
    return bool(len(unreachable))


def _observation_panel(
    ax: Axes, r: Results, e: Experiment, goals: pd.DataFrame, max_goals: int, narrow: bool
) -> bool:
    """Draw one strategy's panel; returns whether it marked a taxel never touched (reachability table)."""
    ax.set_aspect("equal")
    ax.grid(False)
    _draw_goals(ax, goals, max_goals)
    bounds = e.goal_bounds
    if bounds is not None:
        _draw_goal_box(ax, bounds)
    tax = r.taxels_of(e)
    if e.is_high_res and not tax.empty:
        ax.scatter(
            tax["u"] * M_TO_CM, tax["v"] * M_TO_CM, s=0.8, color="black", linewidths=0, zorder=3
        )
    final = final_tests(r, e)
    cls = classify_targets(final)
    counts = cls["status"].value_counts()
    _draw_targets(ax, cls)
    marked = _draw_unreachable(ax, tax)
    if bounds is not None:
        pad = 0.03 * (bounds[1] - bounds[0]) * M_TO_CM
        ax.set_xlim(bounds[0][0] * M_TO_CM - pad[0], bounds[1][0] * M_TO_CM + pad[0])
        ax.set_ylim(bounds[0][1] * M_TO_CM - pad[1], bounds[1][1] * M_TO_CM + pad[1])
    n_trials = int(final["trial"].nunique())
    it = int(final["iteration"].max()) if not final.empty else 0
    ax.set_title(
        f"{e.strategy_label}  ({n_trials} trials, it. {it})\nreliably exact "
        f"{counts.get('exact', 0)} \u00b7 "
        f"error {counts.get('error', 0)} \u00b7 unreached {counts.get('unreached', 0)}",
        fontsize=7.5 if narrow else 8,
    )
    ax.set_xlabel("u (cm)")
    ax.set_ylabel("v (cm)")
    return marked


def plot_interest_maps(
    results: Results | str | Path,
    setting: str | None = None,
    *,
    checkpoints: Sequence[int] | None = None,
) -> Figure | None:
    """Mean interest map over trials of every DGB strategy of a setting at a few checkpoints.

    One row per DGB strategy, one column per checkpoint (default: the first, middle and last saved
    iterations), one shared colour bar; taxels overlaid (white). ``maps[k, i, j]`` is cell ``i``
    along u and cell ``j`` along v.

    Returns:
        The figure, or None when no experiment of the setting saved ``interest.npz``.
    """
    r = as_results(results)
    setting = setting or r.settings[0]
    cps, rows = interest_means(r, setting, checkpoints)
    if not rows:
        return None
    with style():
        vmax = (
            max(
                (float(np.nanmax(m)) for _, means, _, _ in rows for m, _ in means.values()),
                default=1.0,
            )
            or 1.0
        )
        ncols, nrows = len(cps), len(rows)
        low, high = rows[0][2], rows[0][3]
        aspect = float((high[1] - low[1]) / (high[0] - low[0]))
        width = min(2.5 * ncols + 0.8, 7.2)
        panel_w = (width - 1.4) / ncols  # the colour bar takes about 1.4 in
        fig = Figure(figsize=(width, nrows * (panel_w * aspect + 0.35) + 0.6), layout="constrained")
        axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
        mesh = None
        n_shown: set[int] = set()
        for i, (e, means, lo_m, hi_m) in enumerate(rows):
            tax = r.taxels_of(e)
            lo, hi = lo_m * M_TO_CM, hi_m * M_TO_CM
            for j, c in enumerate(cps):
                ax = axes[i, j]
                ax.grid(False)
                ax.set_aspect("equal")
                if c not in means:
                    ax.set_axis_off()
                    continue
                m, n_used = means[c]
                ue = np.linspace(lo[0], hi[0], m.shape[0] + 1)
                ve = np.linspace(lo[1], hi[1], m.shape[1] + 1)
                mesh = ax.pcolormesh(
                    ue, ve, m.T, vmin=0, vmax=vmax, cmap="viridis", rasterized=True
                )
                if not tax.empty:
                    ax.scatter(
                        tax["u"] * M_TO_CM,
                        tax["v"] * M_TO_CM,
                        s=1.5,
                        color="white",
                        linewidths=0,
                        alpha=0.8,
                    )
                n_shown.add(n_used)
                if i == 0:
                    ax.set_title(f"iteration {c}")
                if i == nrows - 1:
                    ax.set_xlabel("u (cm)")
                if j == 0:
                    ax.set_ylabel(f"{e.strategy_label}\nv (cm)")
        if mesh is not None:
            fig.colorbar(mesh, ax=axes, shrink=0.8, aspect=15, label="interest (|progress|)")
        shown = sorted(n_shown)
        n_txt = str(shown[0]) if len(shown) == 1 else f"{shown[0]}-{shown[-1]}"
        fig.suptitle(
            f"DGB interest maps, mean of {n_txt} trials: {r.setting_label(setting)} (white: taxels)",
            fontsize=9,
            fontweight="bold",
        )
        add_notes(fig, r.notes_of(setting))
        return fig


def plot_taxel_difficulty(
    results: Results | str | Path, setting: str | None = None
) -> Figure | None:
    """Each test taxel's exact rate (all trials and tries, last checkpoint) against its |u|.

    One panel per strategy except motor babbling; taxels never touched (reachability table) are
    drawn as grey open squares. This is the data of the finding "the hardest taxels are on the sides".

    Returns:
        The figure, or None when the setting has no strategy but motor babbling.
    """
    r = as_results(results)
    setting = setting or r.settings[0]
    exps = [e for e in r.experiments_of(setting) if not e.is_motor_babbling]
    if not exps:
        return None
    with style():
        nrows, ncols = grid_shape(len(exps))
        fig = Figure(figsize=(min(2.5 * ncols, 7.2), 2.1 * nrows + 0.6), layout="constrained")
        axes = fig.subplots(nrows, ncols, squeeze=False, sharey=True)
        styles = strategy_styles(r.strategies)
        for ax, e in zip(axes.flat, exps, strict=False):
            rates = taxel_exact_rates(final_tests(r, e), r.taxels_of(e))
            bad = rates["reachable"].fillna(True).eq(False)
            ok = rates[~bad]
            ax.scatter(
                ok["abs_u"] * M_TO_CM,
                ok["exact_rate"],
                s=14,
                color=styles[e.strategy]["color"],
                edgecolors="black",
                linewidths=0.3,
                zorder=3,
            )
            ax.scatter(
                rates.loc[bad, "abs_u"] * M_TO_CM,
                rates.loc[bad, "exact_rate"],
                s=30,
                marker="s",
                facecolors="none",
                edgecolors=C_UNREACHABLE,
                linewidths=0.9,
                zorder=4,
            )
            ax.set_title(e.strategy_label)
            ax.set_ylim(-0.03, 1.03)
            ax.set_xlabel("|u| (cm): distance from the midline")
        for ax in axes[:, 0]:
            ax.set_ylabel("exact rate")
        for ax in list(axes.flat)[len(exps) :]:
            ax.set_visible(False)
        legend = fig.legend(
            handles=[
                _marker(
                    "test taxel", marker="o", markersize=4, color="0.5", markeredgecolor="black"
                ),
                _marker(
                    UNREACHABLE_LABEL,
                    marker="s",
                    markersize=6,
                    markerfacecolor="none",
                    color=C_UNREACHABLE,
                ),
            ],
            loc="outside lower center",
            ncol=2,
        )
        fig.suptitle(
            f"Exact rate of each test taxel against its lateral position: {r.setting_label(setting)}",
            fontsize=9,
            fontweight="bold",
        )
        add_notes(fig, r.notes_of(setting), legend)
        return fig
