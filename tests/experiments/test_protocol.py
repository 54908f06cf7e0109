"""Issue-7 protocol rules: strategy overrides, ablation presets, evaluation repeats, noisy trials."""

from __future__ import annotations

import re

import numpy as np
import pytest
from exp_helpers import tiny

from selftouch.experiments import ExperimentConfig, resolve_strategy, run_trial, study_preset
from selftouch.experiments.evaluation import TestOutcome as Outcome
from selftouch.experiments.presets import MOTOR_NOISE_LEVELS, NOISE_LEVELS
from selftouch.exploration import get_strategy
from selftouch.validation import ParameterError


def test_defaults_follow_the_paper_protocol():
    config = ExperimentConfig()
    assert (config.mode, config.collisions, config.eval_repeats) == ("physical", "hand", 2)
    assert config.motor_noise > 0
    assert config.strategy_config == get_strategy("dgb-32x32")


def test_every_strategy_parameter_is_an_override():
    config = ExperimentConfig(
        strategy="dgb-do",
        inverse_sigma=0.1,
        inverse_sigma_unit="range_ratio",
        eps=0.3,
        cells=(20, 20),
        do_trials=5,
        do_budget="scripts",
        do_x0_noise=True,
        do_memory="all",
        bootstrap_until="moves",
        bootstrap_moves=50,
        bootstrap_radius=0.3,
        bootstrap_touches=4,
    )
    s = resolve_strategy(config)
    assert (s.inverse.sigma, s.inverse.sigma_unit) == (0.1, "range_ratio")
    assert (s.interest.eps, s.interest.cells) == (0.3, (20, 20))
    do = s.direct_optimization
    assert (do.trials, do.budget, do.x0_noise, do.memory) == (5, "scripts", True, "all")
    b = s.bootstrap
    assert (b.until, b.moves, b.radius, b.touches) == ("moves", 50, 0.3, 4)
    assert config.name == (
        "right-torso-low__dgb-do@sigma0.1range@eps0.3@cells20x20@do5@budget-scripts@x0noise"
        "@domem-all@boot-moves@boot4t@boot50m@boot0.3rad"
    )
    # the hash sees every parameter
    assert config.hash != ExperimentConfig(strategy="dgb-do").hash
    assert (
        ExperimentConfig(strategy="rgb", inverse_sigma=0.05, inverse_sigma_unit="rad").hash
        != ExperimentConfig(strategy="rgb").hash
    )


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (
            {"strategy": "rgb", "eps": 0.3},
            "The 'eps' parameter of ExperimentConfig applies only to strategies with a "
            "random-cell probability (DGB, SAGG-RIAC); strategy 'rgb' has none. Got 0.3.",
        ),
        (
            {"strategy": "rmb", "inverse_sigma": 0.1},
            "The 'inverse_sigma' parameter of ExperimentConfig applies only to strategies with an "
            "inverse model (goal babbling); strategy 'rmb' has none. Got 0.1.",
        ),
        (
            {"strategy": "rgb", "do_trials": 5},
            "The 'do_trials' parameter of ExperimentConfig applies only to strategies with direct "
            "optimization (DO); strategy 'rgb' has none. Got 5.",
        ),
        (
            {"strategy": "rgb", "do_memory": "best"},
            "The 'do_memory' parameter of ExperimentConfig applies only to strategies with direct "
            "optimization (DO); strategy 'rgb' has none. Got 'best'.",
        ),
        (
            {"strategy": "dgb-do", "do_memory": "some"},
            "The 'do_memory' parameter of ExperimentConfig must be one of [None, 'best', 'all']. "
            "Got 'some' instead.",
        ),
        (
            {"strategy": "rgb", "cells": (3, 3)},
            "The 'cells' parameter of ExperimentConfig applies only to strategies with a "
            "discretized-progress grid (DGB); strategy 'rgb' has none. Got (3, 3).",
        ),
        (
            {"motor_noise": 0.6},
            "The 'motor_noise' parameter of ExperimentConfig must be a float in the range "
            "[0.0, 0.5]. Got 0.6 instead.",
        ),
        (
            {"collisions": "arms"},
            "The 'collisions' parameter of ExperimentConfig must be one of ['hand', 'all']. "
            "Got 'arms' instead.",
        ),
        (
            {"eval_repeats": 0},
            "The 'eval_repeats' parameter of ExperimentConfig must be an int in the range "
            "[1, 20]. Got 0 instead.",
        ),
        (
            {"cells": (0, 5)},
            "The 'cells' parameter of ExperimentConfig must be None or a tuple of 1 to 8 ints, "
            "each in the range [1, 4096]. Got (0, 5) instead.",
        ),
        (
            {"n_iterations": 10**12},
            "The 'n_iterations' parameter of ExperimentConfig must be an int in the range "
            "[1, 10000000]. Got 1000000000000 instead. A trial keeps about 120 bytes per "
            "iteration: 1000000000000 iterations would need 111,759 GiB per trial.",
        ),
    ],
)
def test_bad_overrides_name_themselves(fields, message):
    with pytest.raises(ParameterError, match=re.escape(message) + "$"):
        ExperimentConfig(**fields)


def test_ablation_presets_expand_to_their_grids():
    noise = study_preset("noise")
    assert len(noise.experiments) == 4 * 3 * len(NOISE_LEVELS)
    for e in noise.experiments:
        s = e.strategy_config
        assert (s.inverse.sigma, s.inverse.sigma_unit) in NOISE_LEVELS
        assert e.strategy in ("rgb", "dgb-15x15", "dgb-32x32")
    pairs = {(e.task_name, e.inverse_sigma, e.inverse_sigma_unit) for e in noise.experiments}
    assert len(pairs) == 4 * len(NOISE_LEVELS)  # every strategy at both levels in every setting
    motor = study_preset("motor-noise")
    assert sorted({e.motor_noise for e in motor.experiments}) == list(MOTOR_NOISE_LEVELS)
    assert {e.task_name for e in motor.experiments} == {"right-torso-low", "right-head-low"}
    assert len(motor.experiments) == 2 * 6 * len(MOTOR_NOISE_LEVELS)
    collisions = study_preset("collisions")
    assert sorted({e.collisions for e in collisions.experiments}) == ["all", "hand"]
    assert len(collisions.experiments) == 2 * 6 * 2
    paper = study_preset("paper")
    assert {(e.mode, e.collisions, e.eval_repeats) for e in paper.experiments} == {
        ("physical", "hand", 2)
    }


def test_best_try_exact_rate_and_all_tries_error():
    outcome = Outcome(
        targets=np.array([0, 1, 2]),
        tries_reached=np.array([[0, 5], [-1, 1], [-1, -1]]),
        tries_errors=np.array([[0.0, 0.04], [np.nan, 0.0], [np.nan, np.nan]]),
    )
    assert outcome.reached.tolist() == [0, 1, -1]
    assert (outcome.reached_exact, outcome.reached_error, outcome.unreached) == (2, 0, 1)
    assert outcome.exact_rate == pytest.approx(2 / 6)
    assert outcome.touch_rate == pytest.approx(3 / 6)
    assert outcome.mre_m == pytest.approx(0.0)
    assert outcome.mre_all_m == pytest.approx(0.04 / 3)


def test_with_motor_noise_the_evaluation_is_a_reaching_test_not_a_lookup():
    noisy = run_trial(tiny(n_trials=1, n_iterations=200, eval_every=100), 0).metrics
    exact = run_trial(
        tiny(n_trials=1, n_iterations=200, eval_every=100, motor_noise=0.0), 0
    ).metrics
    # deterministic body: replaying stored commands repeats their touches, MRE == coverage error
    assert np.allclose(exact["mre_cm"], exact["coverage_error_cm"], atol=1e-9)
    assert (exact["unreached"] == 0).all()
    # noisy body: the two differ and tries fail
    assert not np.allclose(noisy["mre_all_cm"], noisy["coverage_error_cm"], atol=1e-6)
    assert (noisy["exact_rate"] < 1).all()


def test_noise_is_seeded_per_trial():
    config = tiny(n_trials=2, n_iterations=80, eval_every=40)
    a, b = run_trial(config, 0), run_trial(config, 0)
    assert a.metrics.equals(b.metrics) and a.tests.equals(b.tests)
    other = run_trial(config, 1)
    assert not a.tests.equals(other.tests)


def test_do_as_the_scripts_ran_it_counts_its_movements():
    config = tiny(strategy="dgb-do-scripts", n_trials=1, n_iterations=120, eval_every=60)
    result = run_trial(config, 0)
    per_step = set(result.dataset["step_movements"].tolist())
    # toy arm: 3 joints, pycma population 4 + floor(3 ln 3) = 7: x0 + 2 generations + re-execution
    assert per_step == {1, 1 + 7 + 7 + 1}


def test_whole_body_experiments_run_through_the_study_runner(tmp_path):
    from selftouch.experiments import run_experiment, verify_trial
    from selftouch.experiments.results import read_choices, read_metrics, read_modules

    config = ExperimentConfig(
        body="toy",
        part="whole-body",
        strategy="amb-dgb",
        n_trials=2,
        n_iterations=120,
        eval_every=60,
    )
    assert config.name == "toy-whole-body-low__amb-dgb"
    out = run_experiment(config, tmp_path / "res", progress=False)
    trial = out / config.name / "trial-000"
    assert verify_trial(trial).complete
    modules = read_modules(trial)
    totals = read_metrics(trial)
    assert len(set(modules["module"])) >= 2
    for iteration, group in modules.groupby("iteration"):
        row = totals[totals["iteration"] == iteration].iloc[0]
        assert row["reached_exact"] == group["reached_exact"].sum()
        assert row["n_targets"] == group["n_targets"].sum()
    assert len(read_choices(trial)) == 120
    with pytest.raises(ParameterError, match="must be one of \\['amb-dgb'"):
        ExperimentConfig(part="whole-body", strategy="rgb")
    with pytest.raises(ParameterError, match="must be None for whole-body"):
        ExperimentConfig(part="whole-body", strategy="amb-dgb", eps=0.2)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (
            {"strategy": "rgb", "do_trials": 5},
            "The 'do_trials' parameter of ExperimentConfig "
            "applies only to strategies with direct optimization (DO); strategy 'rgb' has none. Got 5.",
        ),
        (
            {"strategy": "rmb", "bootstrap_moves": 50},
            "The 'bootstrap_moves' parameter of "
            "ExperimentConfig applies only to strategies with a bootstrap (goal babbling); strategy "
            "'rmb' has none. Got 50.",
        ),
    ],
)
def test_do_and_bootstrap_overrides_need_their_component(fields, message):
    with pytest.raises(ParameterError, match=re.escape(message) + "$"):
        ExperimentConfig(**fields)


def test_do_and_bootstrap_overrides_apply():
    strategy = ExperimentConfig(strategy="dgb-do", do_trials=7, bootstrap_moves=40).strategy_config
    assert strategy.direct_optimization.trials == 7
    assert strategy.bootstrap.moves == 40 and strategy.bootstrap.until == "touches"
