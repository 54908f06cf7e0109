"""End to end: a real `selftouch study` on the toy body -> load -> every figure -> every report."""

from __future__ import annotations

import json
import re
from pathlib import Path

import matplotlib.image
import pytest

from selftouch.cli import main
from selftouch.experiments import results as results_format
from selftouch.plots import FIGURES_DIR, figure_names, load_results, write_report
from selftouch.plots.compare import MIN_TRIALS, VERDICTS

#: RMB and DGB 15x15 on the toy arm at two motor-noise levels, 5 trials each (about 5 s).
STUDY = {
    "name": "toy-e2e",
    "base": {
        "body": "toy",
        "n_trials": MIN_TRIALS,
        "n_iterations": 200,
        "eval_every": 50,
        "eval_repeats": 3,
        "seed": 3,
    },
    "grid": {"motor_noise": [0.0, 0.02], "strategy": ["rmb", "dgb-15x15"]},
}


@pytest.mark.slow
def test_study_load_plot_report(tmp_path: Path, capsys) -> None:
    spec = tmp_path / "toy.json"
    spec.write_text(json.dumps(STUDY))
    out = tmp_path / "results"
    assert main(["study", str(spec), "--out", str(out), "--quiet"]) == 0  # draws the figures
    assert Path(capsys.readouterr().out.strip().splitlines()[-1]) == out.resolve()

    r = load_results(out)
    assert r.kind == "study" and r.n_trials == 4 * MIN_TRIALS and not r.skipped
    assert r.settings == ["toy-low@motor0", "toy-low@motor0.02"]  # from the configs
    assert [e.strategy for e in r.experiments] == ["rmb", "dgb-15x15"] * 2
    assert set(results_format.METRICS_COLUMNS) <= set(r.metrics.columns)
    assert sorted(r.metrics["iteration"].unique()) == [50, 100, 150, 200]
    assert sorted(r.tests["try"].unique()) == [0, 1, 2]  # eval_repeats tries per target

    names = figure_names(r)
    assert {
        "summary",
        "motor_noise",
        "observation_toy-low@motor0",
        "interest_toy-low@motor0",
    } <= set(names)
    for name in names:  # every figure was drawn by `study`, as PNG and PDF, and is not blank
        assert (out / FIGURES_DIR / f"{name}.pdf").is_file(), name
        assert matplotlib.image.imread(out / FIGURES_DIR / f"{name}.png")[..., :3].std() > 0.05

    records = json.loads(write_report(out, "json").read_text())
    ids = {rec["id"] for rec in records}
    assert {
        "rmb-few-touches",
        "goal-more-touches",
        "dgb-most-taxels",
        "motor-noise-lowers-exact-rate",
    } <= ids
    assert all(rec["verdict"] in VERDICTS and rec["verdict"] != "too few trials" for rec in records)
    # one movement per iteration: "at equal movements" is the same comparison, reported once
    assert {rec["basis"] for rec in records} == {"iterations"}
    assert len({(rec["id"], rec["setting"]) for rec in records}) == len(records)
    assert any(rec["compared_at"] == "iteration 200 = 200 movements" for rec in records)

    md = write_report(out, "md").read_text()
    assert "## Do the paper's verdicts hold at every level?" in md
    assert "| motor noise 0 rad | motor noise 0.02 rad |" in md
    for link in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md):
        assert (out / link).is_file()
    html = write_report(out, "html").read_text()
    assert html.count('<img src="data:image/png;base64,') == len(names)
