"""Figures of the whole-body study, drawn from saved files only (:class:`WholeBodyResults`).

Per whole-body setting (:func:`whole_body_figures` lists them for :func:`~selftouch.plots.plot_results`):

- ``module_choices_<setting>``: the module-choice proportions over iterations, one stacked-area
  panel per strategy (the curriculum that emerges);
- ``module_exact_<setting>``, ``module_mre_<setting>``: per module (hand -> part) the test taxels
  reached exactly and the MRE against iterations (equal to movements: the modular agent makes
  one movement per iteration), mean and 95 % t interval over trials;
- ``module_exact_by_chosen_<setting>``, ``module_mre_by_chosen_<setting>``: the same against the
  iterations spent on the module;
- ``module_spaces_<setting>__<strategy>``: every module's goal space at the last checkpoint
  (the single-part observation-space rule, :func:`~selftouch.plots.data.classify_targets`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch

from .analysis import mean_ci
from .data import MIN_REACHED_FRACTION, subsample_goals
from .figures import OKABE_ITO, add_notes, band_legend, save_figure, style
from .load import Results, load_results
from .spaces import C_ERROR, C_EXACT, C_GOAL, C_UNREACHED
from .whole_body import WholeBodyResults, choice_shares, load_whole_body, module_targets

if TYPE_CHECKING:
    from matplotlib.typing import LineStyleType

__all__ = [
    "plot_module_curves",
    "plot_module_choices",
    "plot_module_spaces",
    "whole_body_figures",
    "write_whole_body_figures",
    "CURVES",
]

M_TO_CM = 100.0
#: Goals drawn per module panel of the space figure, at most.
MAX_GOALS_SHOWN = 1500
#: Module colours per hand, by the module's place among its hand's modules (Okabe & Ito 2008):
#: the right hand's in blues and green, the left hand's in oranges and purple.
_HAND_COLOURS = {
    "right": ("#0072B2", "#56B4E9", "#009E73"),
    "left": ("#D55E00", "#E69F00", "#CC79A7"),
}
_SELECTION_STYLE = {
    "amb": ("blue", "o", "-"),
    "random": ("orange", "s", "--"),
    "fixed": ("green", "^", "-."),
}
_SPARE_STYLE = [("purple", "D", ":"), ("black", "v", "-"), ("vermillion", "P", "--")]
_MEASURES = {
    "reached_exact": "test taxels reached exactly",
    "mre_cm": "MRE (cm)",
    "exact_rate": "tries reaching their target",
    "cumulative_touches": "touches of the part",
}
_X = {"iteration": "iteration (all modules)", "chosen": "iterations spent on the module"}
#: Measures known to be 0 at iteration 0 (nothing stored yet, nothing reached or touched).
_ZERO_AT_START = ("reached_exact", "exact_rate", "cumulative_touches")
#: The curve figures: file stem prefix -> (measure, x).
CURVES = {
    "module_exact": ("reached_exact", "iteration"),
    "module_mre": ("mre_cm", "iteration"),
    "module_exact_by_chosen": ("reached_exact", "chosen"),
    "module_mre_by_chosen": ("mre_cm", "chosen"),
}


def _strategy_styles(wb: WholeBodyResults) -> dict[str, tuple[str, str, str]]:
    out: dict[str, tuple[str, str, str]] = {}
    spare = iter(_SPARE_STYLE * 4)
    used: set[str] = set()
    for e in wb.experiments:
        colour, marker, line = _SELECTION_STYLE.get(e.selection) or next(spare)
        if e.selection in used:  # a second inner strategy of one policy: the next spare style
            colour, marker, line = next(spare)
        used.add(e.selection)
        out[e.strategy] = (OKABE_ITO[colour], marker, line)
    return out


def module_colours(modules: Sequence[str]) -> dict[str, str]:
    """A colour per module: a hue family per hand, one shade per module of the hand."""
    out: dict[str, str] = {}
    spare = iter(list(OKABE_ITO.values()) * 4)
    counts: dict[str, int] = {}
    for m in modules:
        hand = m.partition("-")[0]
        i = counts.get(hand, 0)
        counts[hand] = i + 1
        shades = _HAND_COLOURS.get(hand, ())
        out[m] = shades[i] if i < len(shades) else next(spare)
    return out


def _label(module: str) -> str:
    hand, _, part = module.partition("-")
    return f"{hand} hand \u2192 {part.replace('_', ' ')}"


def _grid(modules: Sequence[str]) -> list[list[str]]:
    """Rows of the panel grid: one per hand, its modules in order."""
    hands = list(dict.fromkeys(m.partition("-")[0] for m in modules))
    return [[m for m in modules if m.partition("-")[0] == h] for h in hands]


def _panels(
    fig: Figure, modules: Sequence[str], *, one_row: bool = False, **kwargs: Any
) -> list[tuple[Axes, str, int, int]]:
    """(axes, module, row, column) of every module panel (a row per hand, or all in ``one_row``)."""
    rows = [list(modules)] if one_row else _grid(modules)
    ncols = max(len(r) for r in rows)
    axes = fig.subplots(len(rows), ncols, squeeze=False, **kwargs)
    out = []
    for r, own in enumerate(rows):
        for c in range(ncols):
            if c < len(own):
                out.append((axes[r, c], own[c], r, c))
            else:
                axes[r, c].set_visible(False)
    return out


def _curve(df: pd.DataFrame, y: str, x: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid, mean and 95 % t half-width over trials of ``y`` against ``x``.

    Against iterations, a count that is 0 before the first movement (taxels reached exactly,
    touches) starts at (0, 0). Against ``chosen`` every trial is interpolated on a common grid;
    points reached by fewer than half of the trials (or than 2) are dropped (no single-trial
    tails).
    """
    if x == "iteration":
        table = df.pivot_table(index="trial", columns="iteration", values=y, aggfunc="first")
        if y in _ZERO_AT_START and 0 not in table.columns:
            table.insert(0, 0, 0.0)
        grid, values = table.columns.to_numpy(float), table.to_numpy(float)
    else:
        top = float(df[x].max())
        grid = np.linspace(0.0, top, 25) if top > 0 else np.zeros(1)
        values = np.array(
            [
                np.interp(
                    grid, g[x].to_numpy(float), g[y].to_numpy(float), left=np.nan, right=np.nan
                )
                for _, g in df.sort_values(x).groupby("trial")
            ]
        )
        need = min(len(values), max(2, int(np.ceil(len(values) / 2))))
        covered = np.isfinite(values).sum(axis=0) >= need
        grid, values = grid[covered], values[:, covered]
    cis = [mean_ci(values[:, j]) for j in range(values.shape[1])]
    return grid, np.array([c.mean for c in cis]), np.array([c.half for c in cis])


def _legend(fig: Figure, wb: WholeBodyResults) -> Any:
    styles = _strategy_styles(wb)
    handles: list[Any] = [
        Line2D(
            [],
            [],
            color=styles[s][0],
            marker=styles[s][1],
            linestyle=cast("LineStyleType", styles[s][2]),
            label=f"{wb.label_of(s)} (n = {wb.n_trials(s)})",
        )
        for s in wb.strategies
    ]
    colours = [styles[s][0] for s in wb.strategies]
    return band_legend(
        fig,
        handles,
        colours,
        "95 % CI over trials (bands)",
        alpha=0.15,
        loc="outside lower center",
        ncol=min(len(handles) + 1, 4),
    )


def plot_module_curves(
    wb: WholeBodyResults, *, measure: str = "reached_exact", x: str = "iteration"
) -> Figure:
    """One panel per module: ``measure`` against ``x`` per strategy, mean and 95 % CI over trials."""
    if measure not in _MEASURES or x not in _X:
        raise ValueError(
            f"measure must be one of {list(_MEASURES)} and x one of {list(_X)}; got "
            f"{measure!r}, {x!r}."
        )
    modules, m = wb.modules, wb.metrics
    styles = _strategy_styles(wb)
    with style():
        fig = Figure(figsize=(7.2, 2.0 * len(_grid(modules)) + 0.7), layout="constrained")
        panels = _panels(fig, modules, sharex=x == "iteration")
        for ax, module, row, col in panels:
            for i, strategy in enumerate(wb.strategies):
                df = m[(m["module"] == module) & (m["strategy"] == strategy)]
                if df.empty:
                    continue
                grid, mean, half = _curve(df, measure, x)
                colour, marker, line = styles[strategy]
                if x == "chosen":  # the trials' checkpoints as faint markers; the mean line
                    ax.scatter(
                        df[x], df[measure], s=7, color=colour, marker=marker, lw=0, alpha=0.4
                    )
                    ax.plot(grid, mean, color=colour, linestyle=line, lw=1.2)
                    ax.fill_between(grid, mean - half, mean + half, color=colour, alpha=0.15, lw=0)
                    continue
                if len(grid) == 1:  # one point per strategy: side by side, not on top
                    grid = grid * (1 + 0.02 * (i - (len(wb.strategies) - 1) / 2))
                ax.plot(grid, mean, color=colour, marker=marker, linestyle=line, ms=3, lw=1.2)
                if len(grid) > 1:
                    ax.fill_between(grid, mean - half, mean + half, color=colour, alpha=0.15, lw=0)
                else:  # one checkpoint: the interval as an error bar
                    ax.errorbar(grid, mean, yerr=half, color=colour, alpha=0.5, capsize=2, lw=0.8)
            n_targets = int(m.loc[m["module"] == module, "n_targets"].max())
            extra = f" ({n_targets} test taxels)" if measure == "reached_exact" else ""
            ax.set_title(_label(module) + extra)
            ax.set_ylim(bottom=0)
            if x == "iteration":
                ax.set_xlim(left=0)
            if measure == "reached_exact":  # the whole scale, unless the data stay far below it
                ax.set_ylim(top=min(n_targets, max(1.0, ax.get_ylim()[1])))
            if row == len(_grid(modules)) - 1 or x != "iteration":
                ax.set_xlabel(_X[x])
            if col == 0:
                ax.set_ylabel(_MEASURES[measure])
        fig.suptitle(f"{wb.label}: {_MEASURES[measure]} per module", fontsize=9, fontweight="bold")
        add_notes(fig, wb.notes, _legend(fig, wb))
    return fig


def plot_module_choices(wb: WholeBodyResults, *, bins: int | None = None) -> Figure:
    """Module-choice proportions over iterations, one stacked-area panel per strategy.

    Args:
        wb: the whole-body results of one setting.
        bins: iteration bins; default 40, fewer for short runs (at least 10 iterations a bin).
    """
    modules = wb.modules
    colours = module_colours(modules)
    strategies = [s for s in wb.strategies if not wb.choices[wb.choices["strategy"] == s].empty]
    ncols = min(3, max(1, len(strategies)))
    nrows = int(np.ceil(len(strategies) / ncols)) or 1
    with style():
        fig = Figure(figsize=(7.2, 2.2 * nrows + 0.9), layout="constrained")
        axes = fig.subplots(nrows, ncols, squeeze=False, sharey=True)
        n_bins = bins or int(np.clip(wb.choices["iteration"].max() // 10, 1, 40))
        for i, (ax, strategy) in enumerate(zip(axes.flat, strategies, strict=False)):
            ch = wb.choices[wb.choices["strategy"] == strategy]
            shares = choice_shares(ch, modules, bins=n_bins)
            # each bin drawn flat over its iterations (steps, not a line through bin centres)
            xs = np.column_stack([shares["start"] - 1, shares["end"]]).ravel().astype(float)
            ax.stackplot(
                xs,
                *[np.repeat(shares[mod].to_numpy(), 2) for mod in modules],
                colors=[colours[mod] for mod in modules],
                linewidth=0.0,
            )
            ax.set_xlim(0.0, float(xs.max()))
            ax.set_ylim(0, 1)
            ax.grid(False)
            ax.set_title(f"{wb.label_of(strategy)}, n = {ch['trial'].nunique()}")
            ax.set_xlabel("iteration")
            if i % ncols == 0:
                ax.set_ylabel("share of module choices")
        for ax in list(axes.flat)[len(strategies) :]:
            ax.set_visible(False)
        sizes = (
            sorted(set((shares["end"] - shares["start"] + 1).astype(int))) if strategies else [0]
        )
        size = f"{sizes[0]}" if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
        fig.suptitle(
            f"{wb.label}: module choices (mean share over trials, {size}-iteration bins)",
            fontsize=9,
            fontweight="bold",
        )
        handles = [Patch(facecolor=colours[m], label=_label(m)) for m in modules]
        legend = fig.legend(  # one column per hand
            handles=handles, loc="outside lower center", ncol=len(_grid(modules))
        )
        add_notes(fig, wb.notes, legend)
    return fig


def _frame(ax: Axes, points: np.ndarray) -> None:
    """Limits: the bounding box of ``points`` (cm) plus a margin of a quarter of its span."""
    if not len(points):
        return
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = np.maximum(0.25 * (hi - lo), 1.0)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])


def _space_panel(
    ax: Axes, wb: WholeBodyResults, strategy: str, module: str, t: pd.DataFrame, narrow: bool
) -> bool:
    """One module's goal space; returns whether it drew taxels that are not test taxels."""
    ax.set_aspect("equal", adjustable="box")
    ax.grid(False)
    ch = wb.choices
    goals = ch[(ch["strategy"] == strategy) & (ch["module"] == module)]
    goals = subsample_goals(goals.dropna(subset=["goal_u", "goal_v"]), MAX_GOALS_SHOWN)
    ax.scatter(
        M_TO_CM * goals["goal_u"],
        M_TO_CM * goals["goal_v"],
        s=2.0,
        color=C_GOAL,
        alpha=0.25,
        lw=0,
        rasterized=True,
        zorder=1,
    )
    tx = wb.taxels[wb.taxels["module"] == module] if wb.taxels is not None else None
    others = tx is not None and not tx["is_test"].astype(bool).all()
    if tx is not None and others:
        ax.scatter(M_TO_CM * tx["u"], M_TO_CM * tx["v"], s=1.5, color="black", lw=0, zorder=2)
    where = tx[["u", "v"]] if tx is not None and len(tx) else t[["target_u", "target_v"]]
    _frame(ax, M_TO_CM * where.to_numpy(dtype=float))
    for status, colour, size in (("exact", C_EXACT, 12), ("error", C_ERROR, 4)):
        sel = t[t["status"] == status]
        ax.scatter(
            M_TO_CM * sel["target_u"],
            M_TO_CM * sel["target_v"],
            s=size,
            color=colour,
            lw=0,
            zorder=5,
        )
    for row in t[t["status"] == "error"].itertuples():
        centre = (M_TO_CM * row.target_u, M_TO_CM * row.target_v)
        radius = M_TO_CM * row.error_m / 5
        ax.add_patch(Circle(centre, radius, fill=False, edgecolor=C_ERROR, lw=0.7, zorder=4))
    un = t[t["status"] == "unreached"]
    ax.scatter(
        M_TO_CM * un["target_u"],
        M_TO_CM * un["target_v"],
        s=14,
        color=C_UNREACHED,
        marker="x",
        lw=0.8,
        zorder=6,
    )
    exact = int((t["status"] == "exact").sum())
    err = t["error_m"].mean() * M_TO_CM
    sep = "\n" if narrow else ", "
    ax.set_title(
        f"{_label(module)}\nreliably exact {exact}/{len(t)}{sep}mean error "
        + ("n/a" if not np.isfinite(err) else f"{err:.1f} cm"),
    )
    return others


def _aspect(taxels: pd.DataFrame) -> float:
    """The smallest height / width of the modules' taxel bounding boxes."""
    g = taxels.groupby("module")
    span = (g[["u", "v"]].max() - g[["u", "v"]].min()).clip(lower=1e-9)
    return float((span["v"] / span["u"]).min()) if len(span) else 1.0


def plot_module_spaces(wb: WholeBodyResults, strategy: str) -> Figure:
    """Every module's goal space at the last checkpoint of ``strategy``: goals and test taxels."""
    e = wb.experiment(strategy)
    tests = wb.tests[wb.tests["strategy"] == strategy]
    if not tests.empty:
        tests = tests[tests["iteration"] == tests.groupby("trial")["iteration"].transform("max")]
    targets = module_targets(tests)
    modules = wb.modules
    # tall goal spaces (e.g. the toy's bands) side by side in one row
    aspect = _aspect(wb.taxels) if wb.taxels is not None else 1.0
    one_row = aspect > 1.5 and len(modules) <= 6
    rows = 1 if one_row else len(_grid(modules))
    height = min(0.75 * 7.2 / len(modules) * aspect, 4.2) + 1.3 if one_row else 2.5 * rows + 0.8
    with style():
        fig = Figure(figsize=(7.2, height), layout="constrained")
        any_others = False
        for ax, module, _, col in _panels(fig, modules, one_row=one_row):
            t = targets[targets["module"] == module]
            any_others |= _space_panel(ax, wb, strategy, module, t, len(modules) > 3 and one_row)
            ax.set_xlabel("u (cm)")
            if col == 0:
                ax.set_ylabel("v (cm)")
        handles = [Line2D([], [], color=C_GOAL, marker="o", ls="", ms=2.5, label="goal")]
        if any_others:
            handles.append(Line2D([], [], color="black", marker="o", ls="", ms=1.5, label="taxel"))
        handles += [
            Line2D([], [], color=C_EXACT, marker="o", ls="", ms=4, label="test taxel, exact"),
            Line2D(
                [],
                [],
                color=C_ERROR,
                marker="o",
                ls="",
                ms=2.5,
                markerfacecolor=C_ERROR,
                label="with error (circle: error/5)",
            ),
            Line2D(
                [],
                [],
                color=C_UNREACHED,
                marker="x",
                ls="",
                label=f"reached in < {MIN_REACHED_FRACTION:.0%} of trials",
            ),
        ]
        legend = fig.legend(handles=handles, loc="outside lower center", ncol=len(handles))
        iteration = int(tests["iteration"].max()) if not tests.empty else 0
        fig.suptitle(
            f"{wb.label}, {e.strategy_label}: goal spaces at iteration {iteration} "
            f"(n = {len(e.trials)} trials)",
            fontsize=9,
            fontweight="bold",
        )
        add_notes(fig, wb.notes, legend)
    return fig


class _Lazy:
    """The whole-body results of one setting, loaded on first use (shared by its figures)."""

    def __init__(self, results: Results, setting: str) -> None:
        self.results, self.setting = results, setting
        self._wb: WholeBodyResults | None = None

    def get(self) -> WholeBodyResults:
        if self._wb is None:
            self._wb = load_whole_body(self.results, setting=self.setting)
        return self._wb


def _choices(lazy: _Lazy) -> Figure:
    return plot_module_choices(lazy.get())


def _curves(lazy: _Lazy, measure: str, x: str) -> Figure:
    return plot_module_curves(lazy.get(), measure=measure, x=x)


def _spaces(lazy: _Lazy, strategy: str) -> Figure:
    return plot_module_spaces(lazy.get(), strategy)


def whole_body_figures(results: Results) -> list[tuple[str, Callable[[], Figure]]]:
    """Every whole-body figure of the results: (file stem, drawing function), in drawing order."""
    out: list[tuple[str, Callable[[], Figure]]] = []
    for setting in results.whole_body_settings:
        lazy = _Lazy(results, setting)
        out.append((f"module_choices_{setting}", partial(_choices, lazy)))
        for stem, (measure, x) in CURVES.items():
            out.append((f"{stem}_{setting}", partial(_curves, lazy, measure, x)))
        for e in results.whole_body_of(setting):
            stem = f"module_spaces_{setting}__{e.strategy}"
            out.append((stem, partial(_spaces, lazy, e.strategy)))
    return out


def write_whole_body_figures(
    source: Results | str | Path,
    out: str | Path | None = None,
    *,
    formats: Sequence[str] = ("png", "pdf"),
) -> list[Path]:
    """Draw every whole-body figure of a results directory into ``out`` (default its figures/)."""
    r = source if isinstance(source, Results) else load_results(source)
    out = Path(out) if out is not None else r.root / "figures"
    written: list[Path] = []
    for name, draw in whole_body_figures(r):
        written += save_figure(draw(), out / name, formats=formats)
    return written
