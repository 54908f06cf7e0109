"""Whole-body experiments through load, plot and report: real toy studies from `selftouch study`."""

from __future__ import annotations

import dataclasses
import itertools
import json
import re
import shutil
from collections import Counter
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from selftouch.cli import main
from selftouch.cli.plots import main as plots_main
from selftouch.experiments import results as results_format
from selftouch.plots import (
    FIGURES_DIR,
    ResultsError,
    figure_names,
    load_results,
    plot_results,
    write_report,
)
from selftouch.plots.analysis import holm
from selftouch.plots.compare import MIN_TRIALS, VERDICTS
from selftouch.plots.labels import modular_strategy_label, setting_label
from selftouch.plots.report import render, report_context
from selftouch.plots.whole_body import (
    choice_shares,
    final_exact,
    first_modules,
    load_whole_body,
    module_order,
    module_summary,
)
from selftouch.plots.whole_body_figures import plot_module_choices, plot_module_curves
from selftouch.plots.whole_body_findings import amb_more_taxels, p_max_count

STRATEGIES = ("amb-dgb", "random-dgb", "fixed-dgb")
SETTING = "toy-whole-body-low"
TOY_MODULES = ["right-outer", "right-inner", "left-outer", "left-inner"]
BASE = {"body": "toy", "n_iterations": 200, "eval_every": 100, "seed": 1}


def _study(tmp: Path, spec: dict) -> Path:
    """Run a study file through the CLI (no figures) and return its results directory."""
    path = tmp / f"{spec['name']}.json"
    path.write_text(json.dumps(spec))
    out = tmp / spec["name"]
    assert main(["study", str(path), "--out", str(out), "--quiet", "--no-plots"]) == 0
    return out


@pytest.fixture(scope="module")
def whole_body_dir(tmp_path_factory) -> Path:
    """Only whole-body experiments: AMB, random and fixed module choice, 5 trials each (toy)."""
    spec = {
        "name": "wb",
        "base": {**BASE, "part": "whole-body", "n_trials": MIN_TRIALS},
        "grid": {"strategy": list(STRATEGIES)},
    }
    return _study(tmp_path_factory.mktemp("wb"), spec)


@pytest.fixture(scope="module")
def mixed_dir(tmp_path_factory) -> Path:
    """Single-part toy experiments (RMB, DGB 15x15) and whole-body ones (AMB, random)."""
    spec = {
        "name": "mixed",
        "base": {**BASE, "n_trials": MIN_TRIALS},
        "grid": {"strategy": ["rmb", "dgb-15x15"]},
        "experiments": [
            {"part": "whole-body", "strategy": "amb-dgb"},
            {"part": "whole-body", "strategy": "random-dgb"},
        ],
    }
    return _study(tmp_path_factory.mktemp("mixed"), spec)


def _whole_body_names(strategies) -> list[str]:
    return [
        f"module_choices_{SETTING}",
        f"module_exact_{SETTING}",
        f"module_mre_{SETTING}",
        f"module_exact_by_chosen_{SETTING}",
        f"module_mre_by_chosen_{SETTING}",
        *(f"module_spaces_{SETTING}__{s}" for s in strategies),
    ]


def _assert_drawn(directory: Path, names) -> None:
    for name in names:
        image = matplotlib.image.imread(directory / FIGURES_DIR / f"{name}.png")[..., :3]
        assert image.std() > 0.05, name  # something is drawn


def _assert_one_holm_family(records: list[dict]) -> None:
    testable = [r for r in records if r["verdict"] not in ("too few trials", "not comparable")]
    raw = np.array([r["p_raw"] for r in testable], dtype=float)
    assert np.allclose([r["p"] for r in testable], holm(raw))


@pytest.mark.slow
def test_whole_body_only_results_plot_and_report(whole_body_dir: Path) -> None:
    r = load_results(whole_body_dir)
    assert r.experiments == [] and r.metrics.empty and r.tests.empty and r.taxels.empty
    assert [e.strategy for e in r.whole_body] == list(STRATEGIES)  # from the configs, AMB first
    assert r.whole_body_settings == [SETTING] and r.n_trials == 3 * MIN_TRIALS and not r.skipped
    assert r.modules.groupby("strategy")["trial"].nunique().to_dict() == dict.fromkeys(
        STRATEGIES, MIN_TRIALS
    )
    assert len(r.choices) == 3 * MIN_TRIALS * BASE["n_iterations"]
    assert set(r.module_taxels["module"]) == set(TOY_MODULES)

    names = figure_names(r)
    assert names == _whole_body_names(STRATEGIES)  # no single-part figure of empty tables
    written = plot_results(whole_body_dir, formats=("png",), results=r)
    assert [p.stem for p in written] == names
    _assert_drawn(whole_body_dir, names)

    md = write_report(whole_body_dir, "md", results=r).read_text()
    assert "## Whole body: whole body (two toy arms), low-res" in md
    assert "- [Figures](#figures)" not in md  # no single-part figure section
    assert "| AMB (DGB 32x32) | all modules | 5 | " in md
    assert "The agent turns to one module first (more often than chance), AMB (DGB 32x32): **" in md
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert [Path(link).stem for link in links] == names
    assert all((whole_body_dir / link).is_file() for link in links)
    html = write_report(whole_body_dir, "html", results=r).read_text()
    assert html.count('<img src="data:image/png;base64,') == len(names)
    assert 'id="whole-body-toy-whole-body-low"' in html

    records = json.loads(write_report(whole_body_dir, "json", results=r).read_text())
    ids = Counter(rec["id"] for rec in records)
    # first module: AMB and random (not the fixed schedule); AMB vs random / fixed: 2 parts + all
    assert ids == {"whole-body-first-module": 2, "whole-body-amb-more-taxels": 2 * 3}
    assert all(rec["verdict"] in VERDICTS and rec["verdict"] != "too few trials" for rec in records)
    assert {rec["basis"] for rec in records} == {"iterations"}
    assert all("Holm-corrected across all findings of the report" in rec["rule"] for rec in records)
    _assert_one_holm_family(records)


@pytest.mark.slow
def test_mixed_study_keeps_the_whole_body_apart(mixed_dir: Path) -> None:
    r = load_results(mixed_dir)
    assert [e.strategy for e in r.experiments] == ["rmb", "dgb-15x15"]
    assert [e.strategy for e in r.whole_body] == ["amb-dgb", "random-dgb"]
    assert r.settings == ["toy-low"] and r.whole_body_settings == [SETTING]
    assert set(r.metrics["experiment"]) == {e.name for e in r.experiments}  # no summed modules
    assert set(r.taxels["experiment"]) == {e.name for e in r.experiments}  # no empty taxels.csv
    assert set(r.modules["experiment"]) == {e.name for e in r.whole_body}

    names = figure_names(r)
    assert names[: names.index(f"module_choices_{SETTING}")] == [
        "mre_vs_iterations",
        "mre_vs_movements",
        "touches",
        "summary",
        "observation_toy-low",
        "interest_toy-low",
    ]
    assert names[names.index(f"module_choices_{SETTING}") :] == _whole_body_names(
        ["amb-dgb", "random-dgb"]
    )
    # drawing is the whole-body-only test's; here the report's arrangement (no figures drawn)
    md = render(report_context(r, "md", mixed_dir / "report.md", mixed_dir / FIGURES_DIR), "md")
    assert md.index("## Setting: toy arm, low-res") < md.index("## Whole body: whole body (two")
    assert (
        "- [Whole body: whole body (two toy arms), low-res](#whole-body-toy-whole-body-low)" in md
    )
    records = json.loads(write_report(mixed_dir, "json", results=r).read_text())
    sources = Counter(rec["source"] for rec in records)
    assert (
        sources["paper"] > 0 and sources["whole-body"] == 2 + 3
    )  # 2 first modules; AMB vs random: 2 parts + all
    _assert_one_holm_family(records)  # the paper's and the whole-body findings: one family
    testable = {rec["source"] for rec in records if rec["verdict"] != "too few trials"}
    assert {"paper", "whole-body"} <= testable


@pytest.mark.slow
def test_damaged_whole_body_trials_are_skipped_and_counted(whole_body_dir, tmp_path, capsys):
    root = tmp_path / "damaged"
    shutil.copytree(whole_body_dir, root, ignore=shutil.ignore_patterns("figures", "report.*"))
    amb, rnd, fixed = (root / f"{SETTING}__{s}" for s in STRATEGIES)
    modules = amb / "trial-001" / "modules.csv"
    data = bytearray(modules.read_bytes())
    data[-2] = ord("7") if data[-2] != ord("7") else ord("8")  # one digit: same size, new sha256
    modules.write_bytes(bytes(data))
    (rnd / "trial-002" / "meta.json").unlink()  # never finished
    # a trial whose meta.json does not list modules.csv (and the file is gone): not whole-body
    meta = json.loads((fixed / "trial-000" / "meta.json").read_text())
    del meta["files"]["modules.csv"]
    (fixed / "trial-000" / "meta.json").write_text(json.dumps(meta))
    (fixed / "trial-000" / "modules.csv").unlink()

    r = load_results(root)
    assert r.skipped_counts == {"damaged": 2, "incomplete": 1}
    assert r.n_trials == 3 * MIN_TRIALS - 3
    assert [len(e.trials) for e in r.whole_body] == [MIN_TRIALS - 1] * 3
    assert 2 not in set(r.modules.loc[r.modules["strategy"] == "random-dgb", "trial"])
    assert r.warnings == [
        f"skipped damaged trial {amb.name}/trial-001: modules.csv does not match its sha256 in "
        "meta.json",
        f"skipped unfinished trial {rnd.name}/trial-002: no meta.json (the trial never finished)",
        f"skipped damaged trial {fixed.name}/trial-000: {fixed / 'trial-000' / 'modules.csv'} "
        "does not exist (a whole-body trial needs it).",
    ]
    wb = load_whole_body(root)
    assert len(wb.skipped) == 3 and list(wb.warnings) == r.warnings

    assert plots_main(["report", str(root), "--format", "json"]) == 0
    err = capsys.readouterr().err
    assert "selftouch: note: 3 trial(s) skipped (2 damaged, 1 incomplete); 12 complete" in err
    assert f"selftouch: note: {r.warnings[0]}" in err
    context = report_context(r, "md", root / "report.md", root / FIGURES_DIR)
    assert (
        "0 single-part and 3 whole-body experiment(s), 12 complete trial(s), 2 damaged trial(s) "
        "skipped, 1 incomplete trial(s) skipped"
    ) in context["provenance"]
    assert context["warnings"] == r.warnings
    (section,) = context["whole_body"]
    assert section["summary"]["rows"][0][:3] == ["AMB (DGB 32x32)", "right-outer", "4"]
    records = json.loads((root / "report.json").read_text())
    assert {rec["verdict"] for rec in records} == {"too few trials"}  # 4 trials per group
    assert {rec["n"] for rec in records} == {MIN_TRIALS - 1}


@pytest.mark.slow
def test_load_whole_body_errors(whole_body_dir, mixed_dir, tmp_path):
    with pytest.raises(
        ValueError,
        match=re.escape(
            f"The 'setting' parameter of load_whole_body: {whole_body_dir} has no 'whole-body-"
            f"low'. Available whole-body settings: {SETTING}."
        ),
    ):
        load_whole_body(whole_body_dir, setting="whole-body-low")
    single = tmp_path / "single"
    shutil.copytree(mixed_dir / "toy-low__rmb", single)
    with pytest.raises(ResultsError, match=re.escape("has no whole-body experiment")):
        load_whole_body(single)
    # the strategy is the config's, not the directory name's
    shutil.copytree(whole_body_dir / f"{SETTING}__amb-dgb", tmp_path / "renamed" / "random-dgb")
    assert load_whole_body(tmp_path / "renamed").strategies == ("amb-dgb",)
    wb = load_whole_body(whole_body_dir)
    with pytest.raises(KeyError, match=re.escape("Available strategies: amb-dgb, random-dgb")):
        wb.experiment("rgb")
    with pytest.raises(ValueError, match=re.escape("measure must be one of")):
        plot_module_curves(wb, measure="speed")


@pytest.mark.slow
def test_the_loaded_tables_are_the_saved_files(whole_body_dir):
    wb = load_whole_body(whole_body_dir)
    assert wb.modules == TOY_MODULES and wb.strategies == STRATEGIES
    assert [wb.label_of(s) for s in STRATEGIES] == [
        "AMB (DGB 32x32)",
        "random module (DGB 32x32)",
        "fixed schedule (DGB 32x32)",
    ]
    trial = whole_body_dir / f"{SETTING}__random-dgb" / "trial-003"
    saved = results_format.read_modules(trial)
    mine = wb.metrics[(wb.metrics["strategy"] == "random-dgb") & (wb.metrics["trial"] == 3)]
    assert mine["reached_exact"].tolist() == saved["reached_exact"].tolist()
    # chosen: the iterations spent on the module up to the checkpoint, counted in choices.csv
    choices = results_format.read_choices(trial)
    at_100 = choices[choices["iteration"] <= 100]["module"].value_counts()
    row = mine[mine["iteration"] == 100].set_index("module")["chosen"]
    assert row.to_dict() == {m: int(at_100.get(m, 0)) for m in TOY_MODULES}
    # the fixed schedule gives a quarter of the 200 iterations to each module, in order
    fixed = module_summary(wb).query("strategy == 'fixed-dgb'").set_index("module")
    assert fixed["share_mean"].tolist() == [0.25] * 4 + [1.0]
    final = final_exact(wb)
    total = final[(final["part"] == "all parts") & (final["strategy"] == "amb-dgb")]
    per_part = final[(final["part"] != "all parts") & (final["strategy"] == "amb-dgb")]
    assert total["reached_exact"].sum() == per_part["reached_exact"].sum()
    assert set(per_part["part"]) == {"outer", "inner"}


@pytest.mark.slow
def test_choice_areas_are_the_saved_shares(whole_body_dir):
    wb = load_whole_body(whole_body_dir)
    fig = plot_module_choices(wb, bins=4)
    ax = next(a for a in fig.axes if a.get_title().startswith("fixed schedule"))
    # the fixed schedule: 50 iterations per module, so each of the 4 bins is one module
    tops = [np.asarray(c.get_paths()[0].vertices)[:, 1].max() for c in ax.collections]
    assert np.allclose(sorted(tops), [1.0] * 4)
    shares = choice_shares(wb.choices[wb.choices["strategy"] == "random-dgb"], wb.modules, bins=4)
    assert np.allclose(shares[wb.modules].sum(axis=1), 1.0)


@pytest.mark.slow
def test_first_module_window_starts_when_an_interest_appears(whole_body_dir):
    wb = load_whole_body(whole_body_dir)
    ch = wb.choices.copy()
    interest = [f"interest_{m}" for m in TOY_MODULES]
    amb = (ch["strategy"] == "amb-dgb") & (ch["trial"] == 0)
    ch.loc[amb, interest] = 0.0
    ch.loc[amb & (ch["iteration"] >= 100), "interest_left-inner"] = 0.5
    ch.loc[amb & (ch["iteration"] > 100) & (ch["iteration"] <= 110), "module"] = "left-inner"
    first = first_modules(dataclasses.replace(wb, choices=ch), fraction=0.1)
    row = first[(first["strategy"] == "amb-dgb") & (first["trial"] == 0)].iloc[0]
    # 100 iterations remain after iteration 100: the first 10, all left-inner
    assert (row["start"], row["n"], row["module"], row["share"]) == (100, 10, "left-inner", 1.0)
    ch.loc[amb, interest] = 0.0  # interests that never appear: no first module
    first = first_modules(dataclasses.replace(wb, choices=ch), fraction=0.1)
    assert 0 not in set(first.loc[first["strategy"] == "amb-dgb", "trial"])


@pytest.mark.slow
def test_amb_finding_follows_its_rule(whole_body_dir):
    wb = load_whole_body(whole_body_dir)
    m = wb.metrics.copy()
    last = m["iteration"] == m.groupby(["strategy", "trial"])["iteration"].transform("max")
    rng = np.random.default_rng(0)
    better = last & (m["strategy"] == "amb-dgb") & (m["part"] == "outer")
    m.loc[better, "reached_exact"] = 40 + rng.integers(0, 3, int(better.sum()))
    drafts = {
        d.group.split(": ", 1)[1]: d for d in amb_more_taxels(dataclasses.replace(wb, metrics=m))
    }
    outer = drafts["AMB (DGB 32x32) vs random module (DGB 32x32), outer"]
    assert outer.support and outer.p_raw < 1e-4 and outer.statistic > 20 and outer.n == MIN_TRIALS
    assert outer.basis == "iterations" and outer.compared_at == "iteration 200"
    a = m[last & (m["strategy"] == "amb-dgb") & (m["part"] == "outer")]
    b = m[last & (m["strategy"] == "random-dgb") & (m["part"] == "outer")]
    diff = (
        a.groupby("trial")["reached_exact"].sum().mean()
        - b.groupby("trial")["reached_exact"].sum().mean()
    )
    assert outer.statistic == pytest.approx(diff)
    assert len(drafts) == 2 * 3


def test_p_max_count_is_the_exact_chance_of_a_frequent_module():
    for n, m in ((1, 2), (3, 2), (4, 3), (5, 4), (5, 5)):
        draws = list(itertools.product(range(m), repeat=n))
        for k in range(0, n + 2):
            brute = sum(max(Counter(d).values()) >= k for d in draws) / len(draws)
            assert p_max_count(k, n, m) == pytest.approx(brute), (k, n, m)


def test_whole_body_labels_and_order():
    assert setting_label({"body": "toy", "part": "whole-body", "resolution": "low"}) == (
        "whole body (two toy arms), low-res"
    )
    assert setting_label(
        {"body": "nao", "hand": "right", "part": "whole-body", "resolution": "high"},
        {"motor_noise": 0.02},
    ) == ("whole body (Nao, both hands), high-res; motor noise 0.02 rad")
    assert modular_strategy_label("random", "rgb") == "random module (RGB)"
    assert module_order(["left-head", "right-l_wrist", "right-torso", "left-torso"]) == [
        "right-torso",
        "right-l_wrist",
        "left-torso",
        "left-head",
    ]
