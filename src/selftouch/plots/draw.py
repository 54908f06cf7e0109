"""Drawing every figure of a results directory: which figures there are, and writing them."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

from matplotlib.figure import Figure

from .figures import plot_mre, plot_summary, plot_touches, plot_variant_effect, save_figure
from .load import Results, load_results
from .sensitivity import sensitivity_record
from .sensitivity_figures import sensitivity_figures
from .spaces import plot_interest_maps, plot_observation_space, plot_taxel_difficulty
from .whole_body_figures import whole_body_figures

__all__ = ["FIGURES_DIR", "figure_names", "plot_results"]

#: Sub-directory of a results directory that receives the figures.
FIGURES_DIR = "figures"


def _figures(r: Results) -> list[tuple[str, Callable[[], Figure | None]]]:
    """Every figure of these results: (file stem, drawing function), in drawing order."""
    out: list[tuple[str, Callable[[], Figure | None]]] = []
    if sensitivity_record(r) is not None:
        # tuning and fresh trials of one strategy share a setting: only the sweep figures
        return sensitivity_figures(r)
    if r.experiments:  # single-part experiments (whole-body ones have their own figures)
        out += [
            ("mre_vs_iterations", lambda: plot_mre(r, x="iterations")),
            ("mre_vs_movements", lambda: plot_mre(r, x="movements")),
            ("touches", lambda: plot_touches(r)),
            ("summary", lambda: plot_summary(r)),
        ]
    if any(isinstance(e.variant.get("motor_noise"), float | int) for e in r.experiments):
        out.append(("motor_noise", lambda: plot_variant_effect(r, "motor_noise")))
    for setting in r.settings:
        exps = r.experiments_of(setting)
        out.append((f"observation_{setting}", partial(plot_observation_space, r, setting)))
        if any(r.interest(e) for e in exps):
            out.append((f"interest_{setting}", partial(plot_interest_maps, r, setting)))
        if any(e.part == "torso" and not e.is_motor_babbling for e in exps):
            out.append((f"taxels_{setting}", partial(plot_taxel_difficulty, r, setting)))
    out.extend(whole_body_figures(r))
    return out


def figure_names(results: Results) -> list[str]:
    """The file stems of every figure :func:`plot_results` draws for these results."""
    return [name for name, _ in _figures(results)]


def plot_results(
    results_dir: Path | str,
    *,
    formats: Sequence[str] = ("png", "pdf"),
    results: Results | None = None,
) -> list[Path]:
    """Draw every figure of a study, experiment or trial directory into ``results_dir/figures/``.

    Figures: ``mre_vs_iterations``, ``mre_vs_movements``, ``touches``, ``summary`` and per
    setting ``observation_<setting>``, ``interest_<setting>`` (when a trial saved
    ``interest.npz``) and ``taxels_<setting>`` (torso: each test taxel's exact rate against |u|);
    per whole-body setting ``module_choices_<setting>``, ``module_exact_<setting>``,
    ``module_mre_<setting>``, ``module_exact_by_chosen_<setting>``,
    ``module_mre_by_chosen_<setting>`` and ``module_spaces_<setting>__<strategy>``
    (:mod:`selftouch.plots.whole_body_figures`). A sensitivity study gets ``sensitivity_<task>``
    only (:mod:`selftouch.plots.sensitivity_figures`).

    Args:
        results_dir: the results directory.
        formats: any of ``"png"`` (200 dpi) and ``"pdf"``.
        results: already loaded results of ``results_dir`` (skips reading them again).

    Returns:
        The paths written, in drawing order.

    Raises:
        ResultsError: ``results_dir`` does not exist or holds no complete trial.
    """
    results_dir = Path(results_dir)
    r = results if results is not None else load_results(results_dir)
    written: list[Path] = []
    for name, draw in _figures(r):
        fig = draw()
        if fig is not None:
            written.extend(save_figure(fig, results_dir / FIGURES_DIR / name, formats=formats))
    return written
