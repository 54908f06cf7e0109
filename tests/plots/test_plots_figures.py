"""Every figure is drawn from saved results, written as PNG and PDF, and is not blank."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from synthetic_results import UNREACHABLE_TORSO

from selftouch.plots import (
    classify_targets,
    final_tests,
    load_results,
    mean_ci,
    plot_interest_maps,
    plot_mre,
    plot_observation_space,
    plot_results,
    plot_summary,
    plot_taxel_difficulty,
    plot_touches,
    plot_variant_effect,
    save_figure,
    strategy_styles,
)
from selftouch.plots.labels import FAST_MODE_NOTE, STAND_IN_TEST_SETS
from selftouch.plots.spaces import C_EXACT, C_UNREACHABLE, C_UNREACHED, UNREACHABLE_LABEL


@pytest.fixture(scope="module")
def results(study_dir: Path):
    return load_results(study_dir)


def _pixels_near(png: Path, colour: str, tol: float = 0.08) -> int:
    img = matplotlib.image.imread(png)[..., :3]
    return int((np.abs(img - np.array(to_rgb(colour))).max(axis=-1) < tol).sum())


def _check_written(paths: list[Path]) -> Path:
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    png, pdf = paths
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 5_000
    img = matplotlib.image.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 700  # 200 dpi
    assert img[..., :3].std() > 0.05  # not blank
    assert not list(png.parent.glob(".*.tmp"))  # atomic writes leave no temporary file
    return png


def _texts(fig: Figure) -> str:
    return " ".join(t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text")))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "draw"),
    [
        ("mre", lambda r: plot_mre(r)),
        ("mre_movements", lambda r: plot_mre(r, x="movements")),
        ("touches", plot_touches),
        ("summary", plot_summary),
    ],
)
def test_curve_and_summary_figures(results, tmp_path: Path, name: str, draw) -> None:
    fig = draw(results)
    png = _check_written(save_figure(fig, tmp_path / name))
    styles = strategy_styles(results.strategies)
    for strategy in results.strategies:  # every strategy's colour is drawn
        assert _pixels_near(png, styles[strategy]["color"]) > 50, strategy
    if name.startswith("mre"):
        ax = fig.axes[0]
        assert ax.get_ylabel() == "Mean reaching error (cm)"
        assert ax.get_xlabel().startswith("Iterations" if name == "mre" else "Movements")
        assert len(fig.axes) == 2  # one panel per setting
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert labels == ["RMB", "RGB", "DGB 32x32", "95 % CI over trials (bands)"]
        # the CI swatch is the bands' own colours and opacity, one piece per strategy
        from matplotlib.colors import to_rgba
        from matplotlib.patches import Rectangle

        from selftouch.plots.figures import BAND_ALPHA

        swatch = {
            tuple(np.round(r.get_facecolor(), 3))
            for r in fig.legends[0].findobj(Rectangle)
            if r.get_facecolor()[3] < 0.5
        }
        bands = {tuple(np.round(to_rgba(s["color"], BAND_ALPHA), 3)) for s in styles.values()}
        assert swatch == bands


def test_mre_curve_is_the_mean_over_trials(results) -> None:
    fig = plot_mre(results)
    line = fig.axes[0].get_lines()[1]  # low-res, RGB
    m = results.metrics
    want = m[m["experiment"] == "right-torso-low__rgb"].groupby("iteration")["mre_cm"].mean()
    np.testing.assert_allclose(line.get_xdata(), want.index)
    np.testing.assert_allclose(line.get_ydata(), want.to_numpy())


@pytest.mark.slow
def test_observation_space_figures(results, tmp_path: Path) -> None:
    for setting in results.settings:
        fig = plot_observation_space(results, setting)
        assert sum(ax.get_visible() for ax in fig.axes) == 3  # one panel per strategy
        ax = fig.axes[0]
        assert ax.get_xlabel() == "u (cm)" and ax.get_aspect() == 1.0
        png = _check_written(save_figure(fig, tmp_path / f"obs_{setting}"))
        assert _pixels_near(png, C_UNREACHED) > 20  # RMB leaves taxels unreached
        assert _pixels_near(png, C_EXACT) > 20  # DGB reaches taxels exactly
        assert _pixels_near(png, C_UNREACHABLE, tol=0.03) > 20  # outer taxels no posture reaches
        assert "circle radius = mean error / 5" in _texts(fig)
    # high-res panels draw all 250 taxels in black
    fig = plot_observation_space(results, "right-torso-high")
    assert [c for c in fig.axes[2].collections if len(c.get_offsets()) == 250]
    fig = plot_observation_space(results, "right-torso-low")  # low-res: no extra black layer
    black = [
        c
        for c in fig.axes[2].collections
        if len(c.get_offsets())
        and len(c.get_facecolor())
        and tuple(c.get_facecolor()[0][:3]) == (0.0, 0.0, 0.0)
    ]
    assert black == []


def test_unreachable_taxels_are_marked(results) -> None:
    fig = plot_observation_space(results, "right-torso-low")
    squares = [c for c in fig.axes[1].collections if len(c.get_offsets()) == len(UNREACHABLE_TORSO)]
    tax = results.taxels_of(results.experiment("right-torso-low__rgb"))
    want = tax.set_index("taxel").loc[list(UNREACHABLE_TORSO), ["u", "v"]].to_numpy() * 100
    assert squares and np.allclose(np.asarray(squares[-1].get_offsets()), want)
    assert UNREACHABLE_LABEL in _texts(fig) and "reachability table" in UNREACHABLE_LABEL


def test_observation_space_names_its_60_percent_count(results) -> None:
    """'exact' is the mean per trial elsewhere; the >= 60 % count is 'reliably exact'."""
    fig = plot_observation_space(results, "right-torso-low")
    texts = _texts(fig)
    assert "reliably exact (exact in >= 60 % of trials)" in texts
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles and all("\nreliably exact " in t for t in titles)
    assert not any("\nexact " in t for t in titles)


def test_stand_in_labels(tmp_path: Path, make_study) -> None:
    study = make_study(
        tmp_path / "s", n_trials=2, settings=("right-head-high",), strategies=("rgb",), mode="fast"
    )
    r = load_results(study)
    fig = plot_observation_space(r, "right-head-high")
    text = _texts(fig)
    assert STAND_IN_TEST_SETS[("head", "high")] in text.replace("\n", " ")
    assert FAST_MODE_NOTE in text.replace("\n", " ")
    assert FAST_MODE_NOTE in _texts(plot_mre(r)).replace("\n", " ")


@pytest.mark.slow
def test_taxel_difficulty(results, tmp_path: Path) -> None:
    fig = plot_taxel_difficulty(results, "right-torso-low")
    assert fig is not None and sum(ax.get_visible() for ax in fig.axes) == 2  # RMB left out
    ax = fig.axes[0]
    assert ax.get_title() == "RGB" and ax.get_xlabel().startswith("|u| (cm)")
    points = np.asarray(ax.collections[0].get_offsets())
    assert len(points) == 25 - len(UNREACHABLE_TORSO)
    _check_written(save_figure(fig, tmp_path / "taxels"))


@pytest.mark.slow
def test_variant_effect(results, tmp_path: Path, make_study) -> None:
    assert plot_variant_effect(results) is None  # no motor-noise levels in this study
    levels = ({"motor_noise": 0.0}, {"motor_noise": 0.005}, {"motor_noise": 0.02})
    study = make_study(
        tmp_path / "m",
        n_trials=2,
        settings=("right-torso-low",),
        strategies=("rgb", "dgb-32x32"),
        variants=levels,
    )
    r = load_results(study)
    fig = plot_variant_effect(r, "motor_noise")
    ax = fig.axes[0]
    assert ax.get_ylabel().startswith("Exact rate") and ax.get_xlabel() == "motor noise (rad)"
    rgb = ax.get_lines()[0]
    np.testing.assert_allclose(rgb.get_xdata(), [0.0, 0.005, 0.02])
    f = r.metrics[r.metrics["iteration"] == 1000]
    want = [
        f.loc[f["experiment"] == e.name, "exact_rate"].mean()
        for e in r.experiments
        if e.strategy == "rgb"
    ]
    np.testing.assert_allclose(rgb.get_ydata(), want)
    _check_written(save_figure(fig, tmp_path / "motor"))


@pytest.mark.slow
def test_interest_maps(results, tmp_path: Path) -> None:
    fig = plot_interest_maps(results, "right-torso-low")
    assert fig is not None
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles[:3] == ["iteration 100", "iteration 500", "iteration 1000"]
    mesh = fig.axes[0].collections[0]
    low = results.experiment("right-torso-low__dgb-32x32")
    want = np.mean([d["maps"][0] for d in results.interest(low)], axis=0)
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(32, 32), want.T)
    assert fig.axes[-1].get_ylabel().startswith("interest")  # the shared colour bar
    _check_written(save_figure(fig, tmp_path / "interest"))
    fig = plot_interest_maps(results, "right-torso-low", checkpoints=[200, 900])
    assert [ax.get_title() for ax in fig.axes[:2]] == ["iteration 200", "iteration 900"]
    only_rmb = load_results(results.experiment("right-torso-low__rmb").path)
    assert plot_interest_maps(only_rmb) is None


def _tests(outcomes: dict[int, list[list[tuple[int, float]]]]) -> pd.DataFrame:
    """tests.csv rows: per target, per trial, the (reached, error) of each try."""
    rows = []
    for target, per_trial in outcomes.items():
        for trial, tries in enumerate(per_trial):
            for k, (reached, err) in enumerate(tries):
                rows.append(
                    {
                        "trial": trial,
                        "iteration": 1000,
                        "target": target,
                        "try": k,
                        "target_u": 0.01 * target,
                        "target_v": 0.0,
                        "reached": reached,
                        "error_m": err if reached >= 0 else np.nan,
                    }
                )
    return pd.DataFrame(rows)


MISS = (-1, np.nan)


def test_sixty_percent_rule_uses_the_mean_error() -> None:
    outcomes = {
        0: [[(0, 0.0), MISS]] * 6 + [[MISS, MISS]] * 4,  # reached in exactly 60 %: shown, exact
        1: [[(0, 0.0)]] * 5 + [[MISS]] * 5,  # 50 %: unreached, error hidden
        # 70 %: 3 trials with error 0.02, 4 exact -> mean 0.06 / 7: "error" (the median says 0)
        2: [[(3, 0.02)]] * 3 + [[(2, 0.0)]] * 4 + [[MISS]] * 3,
        3: [[(4, 0.03)]] * 8 + [[MISS]] * 2,  # 80 %, mean error 0.03
        4: [[MISS, MISS]] * 10,
        # the best try counts: a miss and an exact try make an exact trial
        5: [[MISS, (5, 0.0)], [(4, 0.05), (5, 0.0)]] * 5,
        # exact in 7 of 10 trials (>= 60 %) despite a mean error > 0: exact (the noise-robust
        # rule; the paper's average of 0 would call it "error")
        6: [[(6, 0.0)]] * 7 + [[(5, 0.01)]] * 3,
    }
    c = classify_targets(_tests(outcomes)).set_index("target")
    assert c["status"].to_dict() == {
        0: "exact",
        1: "unreached",
        2: "error",
        3: "error",
        4: "unreached",
        5: "exact",
        6: "exact",
    }
    assert c.loc[6, "error_m"] == pytest.approx(0.003)
    np.testing.assert_allclose(c["fraction"], [0.6, 0.5, 0.7, 0.8, 0.0, 1.0, 1.0])
    assert np.isnan(c.loc[1, "error_m"]) and np.isnan(c.loc[4, "error_m"])
    assert c.loc[2, "error_m"] == pytest.approx(0.06 / 7)
    assert c.loc[3, "error_m"] == pytest.approx(0.03)
    assert c.loc[2, "n_exact"] == 4 and c.loc[5, "n_exact"] == 10
    median = classify_targets(_tests(outcomes), statistic="median").set_index("target")
    assert median.loc[2, "status"] == "exact"  # the robust variant differs: the rule matters


def test_circle_radius_is_mean_error_over_five(results) -> None:
    fig = plot_observation_space(results, "right-torso-low")
    ax = fig.axes[1]  # RGB
    radii = sorted(p.get_radius() for p in ax.patches if hasattr(p, "get_radius"))
    c = classify_targets(final_tests(results, results.experiment("right-torso-low__rgb")))
    want = sorted(c.loc[c["status"] == "error", "error_m"] * 100 / 5)
    np.testing.assert_allclose(radii, want)
    assert radii


def test_mean_ci() -> None:
    ci = mean_ci([1.0, 2.0, 3.0, np.nan])
    assert (ci.mean, ci.n, ci.sd) == (2.0, 3, 1.0)
    assert ci.half == pytest.approx(4.302652729911275 * 1.0 / np.sqrt(3))
    assert np.isnan(mean_ci([5.0]).half)
    boot = mean_ci([1.0, 2.0, 3.0, 4.0], method="bootstrap")
    assert boot.low < 2.5 < boot.high and boot.method == "bootstrap"


@pytest.mark.slow
def test_plot_results_draws_every_figure(study_dir: Path) -> None:
    paths = plot_results(study_dir, formats=("png",))  # both formats: _check_written above
    stems = sorted({p.stem for p in paths})
    settings = ["right-torso-low", "right-torso-high"]
    want = ["mre_vs_iterations", "mre_vs_movements", "touches", "summary"]
    want += [f"{kind}_{s}" for s in settings for kind in ("observation", "interest", "taxels")]
    assert stems == sorted(want)
    assert len(paths) == len(stems) and all(p.suffix == ".png" for p in paths)
    assert all(p.parent == study_dir / "figures" and p.is_file() for p in paths)
