"""Reading results directories through the results-format module."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from synthetic_results import UNREACHABLE_TORSO

from selftouch.experiments import results as results_format
from selftouch.plots import ResultsError, load_results, plot_results
from selftouch.plots.labels import strategy_label, strategy_sort_key, variant_key, variant_label


def test_study_is_read_with_complete_trials_only(study_dir: Path) -> None:
    r = load_results(study_dir)
    assert r.kind == "study"
    assert r.settings == ["right-torso-low", "right-torso-high"]
    assert r.strategies == ["rmb", "rgb", "dgb-32x32"]
    assert len(r.experiments) == 6
    for e in r.experiments:
        assert e.trials == ("trial-000", "trial-001", "trial-002")
    assert r.skipped_counts == {"incomplete": 6}  # one unfinished trial per experiment
    assert sum(w.startswith("skipped unfinished trial ") for w in r.warnings) == 6
    # metrics: 6 experiments x 3 trials x 10 checkpoints, with the tag columns
    m = r.metrics
    assert len(m) == 6 * 3 * 10
    assert {"experiment", "setting", "strategy", "trial", "mre_cm", "touches_per_100"} <= set(m)
    assert set(results_format.METRICS_COLUMNS) <= set(m)
    assert sorted(m["trial"].unique()) == [0, 1, 2]
    e = r.experiment("right-torso-low__rgb")
    raw = pd.read_csv(e.path / "trial-001" / "metrics.csv")
    got = m[(m["experiment"] == e.name) & (m["trial"] == 1)].reset_index(drop=True)
    np.testing.assert_allclose(got["mre_cm"], raw["mre_cm"])
    np.testing.assert_allclose(got["touches_per_100"], raw["touches"])  # 100-iteration intervals


def test_tests_taxels_goals_and_space(study_dir: Path) -> None:
    r = load_results(study_dir)
    low = r.experiment("right-torso-low__dgb-32x32")
    high = r.experiment("right-torso-high__dgb-32x32")
    assert len(r.taxels_of(low)) == 25 and len(r.taxels_of(high)) == 250
    assert int(r.taxels_of(high)["is_test"].sum()) == 25
    reach = r.taxels_of(low).set_index("taxel")["reachable"]
    assert str(reach.dtype) == "boolean"
    assert sorted(reach.index[~reach]) == list(UNREACHABLE_TORSO)
    t = r.tests[r.tests["experiment"] == low.name]
    assert len(t) == 3 * 10 * 25 * 2  # trials x checkpoints x targets x tries
    assert sorted(t["try"].unique()) == [0, 1]
    assert high.is_high_res and not low.is_high_res
    lo, hi = low.goal_bounds
    np.testing.assert_allclose(hi - lo, 3 * (low.taxel_bounds[1] - low.taxel_bounds[0]))
    g = r.goals
    assert (g[g["strategy"] == "rmb"]).empty  # motor babbling has no goals (all NaN rows)
    assert len(g[g["experiment"] == low.name]) == 3 * 970  # 30 bootstrap steps without a goal
    assert low.setting_label == "right hand \u2192 torso, low-res"
    maps = r.interest(low)
    assert len(maps) == 3 and maps[0]["maps"].shape == (10, 32, 32)
    assert r.interest(r.experiment("right-torso-low__rgb")) == []


def test_experiments_are_what_their_config_says(study_dir: Path) -> None:
    r = load_results(study_dir)
    rmb, rgb, dgb = (r.experiment(f"right-torso-low__{s}") for s in ("rmb", "rgb", "dgb-32x32"))
    assert rmb.is_motor_babbling and not rmb.is_goal_babbling
    assert rgb.is_rgb and rgb.is_goal_babbling and not rgb.is_dgb
    assert dgb.is_dgb and not dgb.is_direct_optimization
    assert (dgb.mode, dgb.hand, dgb.part, dgb.resolution) == ("physical", "right", "torso", "low")


def test_variants_come_from_config_fields_not_names(tmp_path: Path, make_study) -> None:
    study = make_study(
        tmp_path / "m",
        n_trials=2,
        settings=("right-torso-low",),
        strategies=("rgb",),
        variants=({"motor_noise": 0.0}, {"motor_noise": 0.02}),
    )
    # a misleading directory name changes nothing: the config says what the experiment is
    names = json.loads((study / "study.json").read_text())["experiments"]
    (study / names[0]).rename(study / "misleading__dgb-32x32")
    data = json.loads((study / "study.json").read_text())
    data["experiments"][0] = "misleading__dgb-32x32"
    (study / "study.json").write_text(json.dumps(data))
    r = load_results(study)
    assert r.settings == ["right-torso-low@motor0", "right-torso-low@motor0.02"]
    assert [e.strategy for e in r.experiments] == ["rgb", "rgb"]
    assert [e.variant for e in r.experiments] == [{"motor_noise": 0.0}, {"motor_noise": 0.02}]
    assert (
        r.setting_label(r.settings[1]) == "right hand \u2192 torso, low-res; motor noise 0.02 rad"
    )


def test_damaged_trial_is_skipped_with_one_line_each(study_dir: Path, tmp_path: Path) -> None:
    copy = tmp_path / "study"
    shutil.copytree(study_dir, copy)
    trial = copy / "right-torso-low__rgb" / "trial-001"
    with (trial / "metrics.csv").open("a") as f:
        f.write("1100,1100,0,0,0,0,0,0,0,25,2,0,0,0,0,0,0\n")  # changed after it was written
    (copy / "right-torso-high__rmb" / "trial-000" / "tests.csv").unlink()
    r = load_results(copy)
    assert r.skipped_counts == {"damaged": 2, "incomplete": 6}
    assert r.experiment("right-torso-low__rgb").trials == ("trial-000", "trial-002")
    damaged = [w for w in r.warnings if w.startswith("skipped damaged trial")]
    assert damaged == [
        "skipped damaged trial right-torso-low__rgb/trial-001: metrics.csv has "
        f"{(trial / 'metrics.csv').stat().st_size} bytes, meta.json says "
        f"{json.loads((trial / 'meta.json').read_text())['files']['metrics.csv']['size']}",
        "skipped damaged trial right-torso-high__rmb/trial-000: tests.csv is missing",
    ]
    assert 1100 not in r.metrics["iteration"].to_numpy()  # never used silently


def test_experiment_and_trial_directories(study_dir: Path) -> None:
    exp = study_dir / "right-torso-low__rmb"
    r = load_results(exp)
    assert r.kind == "experiment" and [e.name for e in r.experiments] == [exp.name]
    r = load_results(exp / "trial-002")
    assert r.kind == "trial"
    assert r.experiments[0].trials == ("trial-002",)
    assert r.metrics["trial"].unique().tolist() == [2]


def test_bad_directories_raise_one_line_errors(tmp_path: Path) -> None:
    with pytest.raises(ResultsError, match=re.escape("RESULTS directory 'nope' does not exist")):
        load_results("nope")
    with pytest.raises(
        ResultsError, match=re.escape("has no complete trials (no meta.json found)")
    ):
        load_results(tmp_path)
    (tmp_path / "x__rmb").mkdir()
    with pytest.raises(ResultsError) as err:
        load_results(tmp_path)
    assert "\n" not in str(err.value)


def test_study_json_lists_experiments(study_dir: Path) -> None:
    data = json.loads((study_dir / "study.json").read_text())
    names = [e.name for e in load_results(study_dir).experiments]
    assert sorted(names) == sorted(data["experiments"])


@pytest.mark.slow
def test_unreadable_taxels_leave_out_only_the_taxel_layers(study_dir: Path, tmp_path: Path) -> None:
    copy = tmp_path / "study"
    shutil.copytree(study_dir / "right-torso-low__dgb-32x32", copy / "right-torso-low__dgb-32x32")
    (copy / "right-torso-low__dgb-32x32" / "taxels.csv").write_text("garbage\x00")
    r = load_results(copy)
    assert r.taxels.empty and r.n_trials == 3
    assert any("taxels.csv" in w and "Taxel layers left out" in w for w in r.warnings)
    names = {p.name for p in plot_results(copy, formats=("png",), results=r)}
    assert {"mre_vs_iterations.png", "summary.png", "observation_right-torso-low.png"} <= names


@pytest.mark.parametrize(
    ("variant", "key", "label"),
    [
        ({"motor_noise": 0.005}, "@motor0.005", "motor noise 0.005 rad"),
        ({"collisions": "all"}, "@collisions-all", "collisions: all"),
        (
            {"inverse_sigma": 0.05, "inverse_sigma_unit": "rad"},
            "@sigma0.05rad",
            "inverse noise 0.05 rad",
        ),
        (
            {"inverse_sigma": 0.1, "inverse_sigma_unit": "range_ratio"},
            "@sigma0.1range",
            "inverse noise 0.1 x joint range",
        ),
        (
            {"cells": [20, 20], "eps": None},
            "@cells20x20@epsdefault",
            "cells = 20x20; eps = the strategy's",
        ),
    ],
)
def test_variant_keys_and_labels(variant: dict, key: str, label: str) -> None:
    assert variant_key(variant) == key
    assert variant_label(variant) == label


@pytest.mark.parametrize(
    ("slug", "label"),
    [
        ("rmb", "RMB"),
        ("dgb-32x32", "DGB 32x32"),
        ("rgb-do", "RGB + DO"),
        ("dgb-15x15-do", "DGB 15x15 + DO"),
        ("sagg-riac", "SAGG-RIAC"),
        ("rmb-home", "RMB home"),
        ("dgb-do", "DGB + DO"),
        ("rgb-do-scripts", "RGB + DO (scripts)"),
    ],
)
def test_strategy_labels(slug: str, label: str) -> None:
    assert strategy_label(slug) == label


def test_strategy_order_is_the_papers() -> None:
    slugs = ["dgb-32x32-do", "sagg-riac", "rgb-do", "dgb-32x32", "dgb-15x15", "rgb", "rmb"]
    assert sorted(slugs, key=strategy_sort_key) == [
        "rmb",
        "rgb",
        "dgb-15x15",
        "dgb-32x32",
        "sagg-riac",
        "rgb-do",
        "dgb-32x32-do",
    ]


def test_each_strategy_at_its_own_noise_is_one_setting(tmp_path: Path) -> None:
    # as `study icub`: every strategy at one noise of its own -> one setting, the noise in the label
    from synthetic_results import write_experiment, write_study_json

    rng = np.random.default_rng(3)
    own = {"rmb": (None, None), "rgb": (0.4, "rad"), "dgb-32x32": (0.1, "range_ratio")}
    names = []
    for strategy, (sigma, unit) in own.items():
        e = write_experiment(
            tmp_path,
            rng=rng,
            strategy=strategy,
            n_trials=2,
            label=f"right-torso-low__{strategy}",
            hand="right",
            part="torso",
            resolution="low",
            inverse_sigma=sigma,
            inverse_sigma_unit=unit,
        )
        names.append(e.name)
    write_study_json(tmp_path, names)
    r = load_results(tmp_path)
    assert r.settings == ["right-torso-low"]
    assert [e.strategy_label for e in r.experiments] == [
        "RMB",
        "RGB (0.4 rad)",
        "DGB 32x32 (0.1 x joint range)",
    ]
    # one strategy at two noises: the noise is a variant again (two settings, plain labels)
    e = write_experiment(
        tmp_path,
        rng=rng,
        strategy="rgb",
        n_trials=2,
        label="right-torso-low__rgb@sigma0.05rad",
        hand="right",
        part="torso",
        resolution="low",
        inverse_sigma=0.05,
        inverse_sigma_unit="rad",
    )
    write_study_json(tmp_path, [*names, e.name])
    r = load_results(tmp_path)
    assert len(r.settings) == 4
    assert {e.strategy_label for e in r.experiments} == {"RMB", "RGB", "DGB 32x32"}
