"""The two-stage ``sensitivity`` study: tuning seeds, the choice, fresh seeds, resume, the CLI."""

from __future__ import annotations

import json

import pytest
from exp_helpers import files_of

from selftouch import cli
from selftouch.experiments import run_study, study_preset, study_preset_names
from selftouch.experiments import sensitivity as sens


def test_the_preset_is_the_tuning_stage_on_its_own_seeds():
    study = study_preset("sensitivity", n_trials=10, seed=3)
    assert isinstance(study, sens.SensitivityStudy) and study.confirmation_trials == 10
    assert len(study.experiments) == 4 * 3 * len(sens.NOISE_GRID)
    assert {e.seed for e in study.experiments} == {3 + sens.TUNING_SEED_OFFSET}
    assert {e.n_trials for e in study.experiments} == {sens.tuning_trials(10)} == {4}
    assert all(e.name.endswith("@tuning") for e in study.experiments)
    assert {(e.inverse_sigma, e.inverse_sigma_unit) for e in study.experiments} == set(
        sens.NOISE_GRID
    )
    assert sens.tuning_trials(2) == 2  # at least two: a mean and an interval
    text = study_preset_names()["sensitivity"]
    for noise in ("0.02 rad", "0.05 rad", "0.1 rad", "0.2 rad", "0.4 rad", "0.1 x joint range"):
        assert noise in text


def _toy(**changes):
    fields = {"body": "toy", "n_trials": 2, "n_iterations": 40, "eval_every": 20, "grid_size": 4}
    return sens.tuning_study(**{**fields, **changes})


def test_the_choice_is_made_on_tuning_trials_and_confirmed_on_fresh_seeds(tmp_path, monkeypatch):
    monkeypatch.setattr(sens, "NOISE_GRID", ((0.05, "rad"), (0.4, "rad"), (0.1, "range_ratio")))
    tuning = _toy()
    out = tmp_path / "sens"
    run_study(tuning, out, progress=False)
    record = json.loads((out / "study.json").read_text())["sensitivity"]
    assert record["stage"] == "fresh" and record["tuning_seed"] == 1000
    assert record["fresh_seed"] == 0
    stage = sens.stage_of(tuning, out)
    assert stage.final and stage.replaces == (tuning.hash,)
    fresh = [e for e in stage.study.experiments if e.name in record["fresh"]]
    assert {e.seed for e in fresh} == {0} and {e.n_trials for e in fresh} == {2}
    assert not set(record["fresh"]) & set(record["tuning"])
    for key, picked in record["choice"].items():
        means = [m["reached_exact"] for m in picked["tuning_means"]]
        best = next(m for m in picked["tuning_means"] if m["reached_exact"] == max(means))
        assert (picked["sigma"], picked["unit"]) == (best["sigma"], best["unit"])
        task, strategy = key.split("__")
        chosen = [
            e
            for e in fresh
            if e.task_name == task
            and e.strategy == strategy
            and (e.inverse_sigma, e.inverse_sigma_unit) == (picked["sigma"], picked["unit"])
        ]
        assert len(chosen) == 1  # each strategy runs at its chosen noise on fresh seeds
    do = [e for e in fresh if e.strategy in sens.DO_STRATEGIES]
    assert {e.resolution for e in do} == {"low"} and all(e.inverse_sigma is None for e in do)
    # a re-run resumes: nothing is redone, study.json keeps the confirmation stage
    before = files_of(out)
    run_study(tuning, out, progress=False)
    after = files_of(out)
    assert {k: v for k, v in after.items() if "meta.json" in k} == {
        k: v for k, v in before.items() if "meta.json" in k
    }
    assert json.loads((out / "study.json").read_text())["hash"] == stage.study.hash


def test_the_study_stays_in_tuning_while_a_trial_is_missing(tmp_path):
    tuning = _toy()
    assert sens.stage_of(tuning, tmp_path / "empty").study is tuning
    with pytest.raises(Exception, match="match no task"):
        sens.tuning_study(tasks=["left-torso-low"])


def test_cli_sensitivity_fast_writes_tuned_findings_and_figures(tmp_path, monkeypatch, capsys):
    """`selftouch study sensitivity --trials 2 --iterations 200 --mode fast --out D`, on a grid
    cut to one task, two noises, RGB and DGB 32x32 and no DO (to keep the test small; DO's tuned
    finding is checked on synthetic results in tests/plots/test_plots_sensitivity.py)."""
    monkeypatch.setattr(sens, "_TASKS", [("right", "torso", "low")])
    monkeypatch.setattr(sens, "NOISE_GRID", ((0.05, "rad"), (0.1, "range_ratio")))
    monkeypatch.setattr(sens, "SWEPT_STRATEGIES", ("rgb", "dgb-32x32"))
    monkeypatch.setattr(sens, "DO_STRATEGIES", ())
    out = tmp_path / "D"
    args = ["--trials", "2", "--iterations", "200", "--mode", "fast", "--out", str(out)]
    assert cli.main(["study", "sensitivity", *args, "--quiet"]) == 0
    assert cli.main(["report", str(out), "--format", "json"]) == 0
    findings = json.loads((out / "report.json").read_text())
    tuned = [f for f in findings if "tuned" in f["setting"] or "tuned" in f["rule"]]
    assert {f["id"] for f in tuned} >= {"dgb-most-taxels-tuned", "dgb-most-taxels-scripts"}
    assert all("no part in the choice" in f["rule"] for f in tuned)
    assert {f["basis"] for f in tuned} == {"iterations"}  # = movements here: reported once
    assert (out / "figures" / "sensitivity_right-torso-low.png").is_file()
    assert (out / "figures" / "sensitivity_right-torso-low.pdf").is_file()
    capsys.readouterr()
    assert cli.main(["study", "sensitivity", "--help"]) == 0
    assert "0.1 x joint range" in capsys.readouterr().out
