"""The paper's curves and the summary figure, drawn from saved results only.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (safe in worker
processes and without a display); :func:`save_figure` writes it as PNG (200 dpi) and/or PDF. The
data work lives in :mod:`selftouch.plots.data`; the observation-space, interest-map and taxel
figures in :mod:`selftouch.plots.spaces`. Lengths are stored in m and shown in cm.
"""

from __future__ import annotations

import contextlib
import textwrap
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from selftouch.atomic import atomic_file

from .analysis import mean_ci
from .data import SUBSAMPLE_SEED, all_notes, curve, final_metrics
from .load import Results, load_results

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.typing import LineStyleType

__all__ = [
    "STYLE",
    "strategy_styles",
    "plot_mre",
    "plot_touches",
    "plot_summary",
    "plot_variant_effect",
    "save_figure",
    "add_notes",
]

M_TO_CM = 100.0

#: Matplotlib settings shared by every figure.
STYLE: dict[str, object] = {
    "font.family": "DejaVu Sans",
    "font.size": 8,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "xtick.labelsize": 7.5,
    "ytick.labelsize": 7.5,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.5,
    "axes.linewidth": 0.7,
    "lines.linewidth": 1.4,
    "lines.markersize": 3.5,
    "savefig.dpi": 200,
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "image.cmap": "viridis",
}

# Okabe & Ito (2008) colour-blind-safe palette.
OKABE_ITO = {
    "orange": "#E69F00",
    "sky": "#56B4E9",
    "green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "purple": "#CC79A7",
    "black": "#000000",
}
_FIXED = {
    "rmb": ("orange", "o", "-"),
    "rgb": ("sky", "s", "-"),
    "dgb-15x15": ("green", "^", "-"),
    "dgb-32x32": ("blue", "D", "-"),
    "rmb-home": ("yellow", "o", ":"),
    "rgb-do": ("vermillion", "v", "--"),
    "dgb-do": ("purple", "<", "--"),
    "rgb-do-scripts": ("vermillion", "v", ":"),
    "dgb-do-scripts": ("purple", "<", ":"),
    "sac-her": ("black", "X", "-."),
    "ppo": ("yellow", "P", "-."),
}
_SPARE = ["purple", "vermillion", "green", "black", "yellow", "sky", "orange", "blue"]
_SPARE_MARKERS = ["P", "X", "*", "h", "p", "8"]


@contextlib.contextmanager
def style() -> Iterator[None]:
    """Matplotlib's settings for these figures (:data:`STYLE`)."""
    with mpl.rc_context(STYLE):  # type: ignore[arg-type]  # stubs want Literal rcParams keys
        yield


def strategy_styles(strategies: Sequence[str]) -> dict[str, dict[str, str]]:
    """Colour, marker and line style of each strategy; the paper's strategies keep fixed colours."""
    out: dict[str, dict[str, str]] = {}
    used = {_FIXED[s][0] for s in strategies if s in _FIXED}
    spare = [c for c in _SPARE if c not in used] or _SPARE
    i = 0
    for s in strategies:
        if s in _FIXED:
            colour, marker, ls = _FIXED[s]
        else:
            colour = spare[i % len(spare)]
            marker = _SPARE_MARKERS[i % len(_SPARE_MARKERS)]
            ls = "--" if "-do" in s else "-."
            i += 1
        out[s] = {"color": OKABE_ITO[colour], "marker": marker, "linestyle": ls}
    return out


def as_results(results: Results | str | Path) -> Results:
    """Loaded results, loading a directory when given one."""
    return results if isinstance(results, Results) else load_results(results)


def grid_shape(n: int) -> tuple[int, int]:
    """Rows and columns of a panel grid for ``n`` panels (at most 3 columns)."""
    if n <= 3:
        return 1, max(n, 1)
    if n == 4:
        return 2, 2
    return int(np.ceil(n / 3)), 3


def empty_figure(message: str) -> Figure:
    """A small figure that says why there is nothing to draw."""
    fig = Figure(figsize=(4, 2), layout="constrained")
    ax = fig.add_subplot()
    ax.set_axis_off()
    ax.text(0.5, 0.5, message, ha="center", va="center", transform=ax.transAxes)
    return fig


def add_notes(fig: Figure, notes: Sequence[str], legend: Legend | None = None) -> None:
    """Stand-in notes (fast mode, a stand-in test set) in small italics: the title of the
    figure's bottom ``legend`` if given, else under the figure."""
    if not notes:
        return
    width = max(40, int(fig.get_figwidth() * 17))  # about the characters a line holds at 7 pt
    text = "\n".join(textwrap.wrap("Note: " + "; ".join(notes), width))
    if legend is not None:
        legend.set_title(text, prop=FontProperties(size=7, style="italic"))
        legend.get_title().set_color("0.25")
    else:
        fig.supxlabel(text, fontsize=7, style="italic", color="0.25")


#: Opacity of the confidence bands around the curves (and of their legend swatch).
BAND_ALPHA = 0.13


def band_legend(
    fig: Figure,
    handles: list[Any],
    colours: Sequence[Any],
    label: str,
    *,
    alpha: float = BAND_ALPHA,
    **kwargs: Any,
) -> Any:
    """``fig.legend`` of ``handles`` plus one entry for the bands: a swatch of each band's colour."""
    from matplotlib.legend_handler import HandlerTuple

    swatch: Any = tuple(Patch(facecolor=c, alpha=alpha, linewidth=0) for c in colours)
    labels = [h.get_label() for h in handles] + [label]
    return fig.legend(
        [*handles, swatch],  # a tuple handle: HandlerTuple draws its patches side by side
        labels,
        handler_map={tuple: HandlerTuple(ndivide=None, pad=0)},
        **kwargs,
    )


def _strategy_legend(fig: Figure, results: Results, present: Sequence[str], *, band: bool) -> None:
    styles = strategy_styles(results.strategies)
    label = {e.strategy: e.strategy_label for e in results.experiments}
    handles: list[Artist] = [
        Line2D(
            [],
            [],
            color=styles[s]["color"],
            marker=styles[s]["marker"],
            linestyle=cast("LineStyleType", styles[s]["linestyle"]),
            label=label[s],
        )
        for s in results.strategies
        if s in present
    ]
    n = len(handles) + band
    ncol = n if n <= 5 else int(np.ceil(n / 2))
    if not band:
        fig.legend(handles=handles, loc="outside upper center", ncol=ncol)
        return
    colours = [styles[s]["color"] for s in results.strategies if s in present]
    band_legend(
        fig, handles, colours, "95 % CI over trials (bands)", loc="outside upper center", ncol=ncol
    )


def _curve_figure(results: Results, y: str, ylabel: str, *, x: str, xlabel: str) -> Figure:
    m = results.metrics
    settings = results.settings
    nrows, ncols = grid_shape(len(settings))
    fig = Figure(figsize=(min(3.4 * ncols, 7.2), 2.5 * nrows + 0.45), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    styles = strategy_styles(results.strategies)
    present: set[str] = set()
    final = m.groupby("experiment")[x].max()
    log_x = x == "movements" and bool(final.max() > 5 * max(final.min(), 1))
    for ax, setting in zip(axes.flat, settings, strict=False):
        for e in results.experiments_of(setting):
            c = curve(m[m["experiment"] == e.name], y, x)
            if c["mean"].notna().sum() == 0:
                continue
            st = styles[e.strategy]
            ax.plot(
                c["x"],
                c["mean"],
                color=st["color"],
                marker=st["marker"],
                linestyle=st["linestyle"],
                markersize=3,
                label=e.strategy_label,
            )
            ax.fill_between(
                c["x"], c["low"], c["high"], color=st["color"], alpha=BAND_ALPHA, linewidth=0
            )
            present.add(e.strategy)
        n_trials = m[m["setting"] == setting].groupby("experiment")["trial"].nunique()
        lo, hi = n_trials.min(), n_trials.max()
        ax.set_title(
            f"{results.setting_label(setting)}\n(n = {lo if lo == hi else f'{lo}-{hi}'} trials)"
        )
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if log_x:
            ax.set_xscale("log")
        ax.set_ylim(bottom=0)
    for ax in list(axes.flat)[len(settings) :]:
        ax.set_visible(False)
    _strategy_legend(fig, results, sorted(present), band=True)
    fig.get_layout_engine().set(h_pad=0.06, w_pad=0.06)  # type: ignore[union-attr, call-arg]
    add_notes(fig, all_notes(results))
    return fig


def plot_mre(results: Results | str | Path, *, x: str = "iterations") -> Figure:
    """Mean reaching error (cm) against iterations (or movements): mean and 95 % CI over trials.

    One line per strategy, one panel per setting (hand x part x resolution, and variant).

    Args:
        results: loaded results or a results directory.
        x: ``"iterations"`` or ``"movements"`` (the mean number of movements at each checkpoint).
    """
    if x not in ("iterations", "movements"):
        raise ValueError(f"x must be 'iterations' or 'movements'; got {x!r}.")
    r = as_results(results)
    with style():
        return _curve_figure(
            r,
            "mre_cm",
            "Mean reaching error (cm)",
            x="iteration" if x == "iterations" else "movements",
            xlabel="Iterations" if x == "iterations" else "Movements (mean over trials)",
        )


def plot_touches(results: Results | str | Path) -> Figure:
    """Touching movements per 100 iterations (per evaluation interval), mean and 95 % CI."""
    r = as_results(results)
    with style():
        return _curve_figure(
            r, "touches_per_100", "Touches per 100 iterations", x="iteration", xlabel="Iterations"
        )


#: (column, axis label) of the summary figure.
SUMMARY_COLUMNS = (
    ("mre_cm", "Final MRE (cm)"),
    ("reached_exact", "Test taxels reached exactly"),
    ("exact_rate", "Exact rate (of all tries)"),
    ("cumulative_touches", "Touches (total)"),
)


def plot_variant_effect(results: Results | str | Path, field: str = "motor_noise") -> Figure | None:
    """Final exact rate and MRE against a numeric variant field (e.g. the motor noise, rad).

    One row per task, one line per strategy (mean and 95 % t interval over trials at the last
    checkpoint). Returns None when no experiments differ in ``field``.
    """
    r = as_results(results)
    exps = [e for e in r.experiments if isinstance(e.variant.get(field), int | float)]
    if len({e.variant[field] for e in exps}) < 2:
        return None
    f = final_metrics(r)
    tasks = list(dict.fromkeys(e.task for e in exps))
    styles = strategy_styles(r.strategies)
    columns = (("exact_rate", "Exact rate (of all tries)"), ("mre_cm", "Final MRE (cm)"))
    with style():
        fig = Figure(figsize=(7.2, 2.3 * len(tasks) + 0.6), layout="constrained")
        axes = fig.subplots(len(tasks), len(columns), squeeze=False)
        present: set[str] = set()
        for i, task in enumerate(tasks):
            for j, (y, label) in enumerate(columns):
                ax = axes[i, j]
                for strategy in r.strategies:
                    mine = sorted(
                        (e for e in exps if e.task == task and e.strategy == strategy),
                        key=lambda e: e.variant[field],
                    )
                    if len(mine) < 2:
                        continue
                    cis = [mean_ci(f.loc[f["experiment"] == e.name, y]) for e in mine]
                    x = [float(e.variant[field]) for e in mine]
                    st = styles[strategy]
                    ax.plot(
                        x,
                        [c.mean for c in cis],
                        color=st["color"],
                        marker=st["marker"],
                        linestyle=st["linestyle"],
                        markersize=3,
                    )
                    ax.fill_between(
                        x,
                        [c.low for c in cis],
                        [c.high for c in cis],
                        color=st["color"],
                        alpha=0.13,
                        linewidth=0,
                    )
                    present.add(strategy)
                levels = sorted({float(e.variant[field]) for e in exps if e.task == task})
                ax.set_xticks(levels, [f"{v:g}" for v in levels])
                ax.set_xlabel(field.replace("_", " ") + (" (rad)" if "noise" in field else ""))
                ax.set_ylabel(label)
                ax.set_ylim(bottom=0)
            axes[i, 0].set_title(
                mine[0].task_label if (mine := [e for e in exps if e.task == task]) else task,
                loc="left",
                fontweight="bold",
            )
        _strategy_legend(fig, r, sorted(present), band=True)
        add_notes(fig, all_notes(r))
        return fig


def _summary_panel(
    ax: Axes,
    data: list[np.ndarray],
    pos: np.ndarray,
    colours: list[Any],
    rng: np.random.Generator,
) -> None:
    """One panel of the summary: per strategy a box plot, every trial as a jittered dot (from
    ``rng``) and the mean as a white diamond; "n/a" where no trial has a value."""
    keep = [k for k, d in enumerate(data) if d.size]
    if keep:
        bp = ax.boxplot(
            [data[k] for k in keep],
            positions=pos[keep],
            widths=0.6,
            orientation="horizontal",
            patch_artist=True,
            showfliers=False,
            medianprops={"color": "black", "linewidth": 1},
        )
        for patch, k in zip(bp["boxes"], keep, strict=True):
            patch.set_facecolor(colours[k])
            patch.set_alpha(0.45)
    for k, d in enumerate(data):
        if not d.size:
            ax.text(0, k, " n/a", ha="left", va="center", fontsize=7)
            continue
        colour = colours[k]
        ax.scatter(
            d,
            k + rng.uniform(-0.13, 0.13, size=d.size),
            s=7,
            color=colour,
            edgecolors="black",
            linewidths=0.3,
            zorder=3,
        )
        ax.scatter(
            [d.mean()],
            [k],
            marker="D",
            s=14,
            color="white",
            edgecolors="black",
            linewidths=0.6,
            zorder=4,
        )


def plot_summary(results: Results | str | Path) -> Figure:
    """Final MRE, test taxels reached exactly, exact rate and total touches per strategy.

    One row per setting; horizontal box plots over trials (box: quartiles, line: median, whiskers:
    the farthest trials within 1.5 x the interquartile range of the box, Tukey's rule) with every
    trial as a dot and the mean as a white diamond.
    """
    r = as_results(results)
    f = final_metrics(r)
    with style():
        settings = r.settings
        n_strat = max(len(r.experiments_of(s)) for s in settings)
        fig = Figure(
            figsize=(7.2, len(settings) * (0.3 * n_strat + 0.8) + 0.6), layout="constrained"
        )
        axes = fig.subplots(len(settings), len(SUMMARY_COLUMNS), squeeze=False)
        styles = strategy_styles(r.strategies)
        rng = np.random.default_rng(SUBSAMPLE_SEED)
        for i, setting in enumerate(settings):
            exps = r.experiments_of(setting)[::-1]  # first strategy on top
            pos = np.arange(len(exps))
            for j, (y, lab) in enumerate(SUMMARY_COLUMNS):
                ax = axes[i, j]
                ax.grid(axis="y", visible=False)
                data = [f.loc[f["experiment"] == e.name, y].dropna().to_numpy() for e in exps]
                _summary_panel(ax, data, pos, [styles[e.strategy]["color"] for e in exps], rng)
                ax.set_yticks(pos, [e.strategy_label for e in exps] if j == 0 else [])
                ax.set_ylim(-0.6, len(exps) - 0.4)
                ax.set_xlim(left=0)
                if y == "reached_exact":
                    nt = f.loc[f["setting"] == setting, "n_targets"].max()
                    ax.axvline(nt, color="0.4", linestyle=":", linewidth=0.8)
                    ax.set_xlim(0, nt * 1.06)
                if y == "exact_rate":
                    ax.set_xlim(0, 1.03)
                ax.set_xlabel(lab)
            axes[i, 0].set_title(r.setting_label(setting), loc="left", fontweight="bold")
        fig.suptitle(
            "Final evaluation per trial\n(box: quartiles, line: median; whiskers: the farthest "
            "trials within 1.5 x IQR of the box; \u25c7 mean; dots: trials)",
            fontsize=9,
            fontweight="bold",
        )
        add_notes(fig, all_notes(r))
        return fig


def save_figure(
    fig: Figure, stem: str | Path, *, formats: Sequence[str] = ("png", "pdf"), dpi: int = 200
) -> list[Path]:
    """Write ``fig`` to ``stem.png`` / ``stem.pdf`` atomically (temporary name, then rename).

    Returns:
        The written paths.
    """
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    out = []
    with style():
        for fmt in formats:
            if fmt not in ("png", "pdf"):
                raise ValueError(f"format must be 'png' or 'pdf'; got {fmt!r}.")
            path = stem.with_name(f"{stem.name}.{fmt}")
            with atomic_file(path) as handle:  # unique temporary name, never through a link
                fig.savefig(
                    handle,
                    format=fmt,
                    dpi=dpi,
                    bbox_inches="tight",
                    pad_inches=0.03,
                    metadata={"Creator": "selftouch"} if fmt == "pdf" else None,
                )
            out.append(path)
    return out
