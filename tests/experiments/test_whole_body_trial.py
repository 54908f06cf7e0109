"""The whole-body trial on the toy modular body: tables, seeds, purity, 1 vs 2 workers."""

from __future__ import annotations

import dataclasses
import multiprocessing
import re
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd
import pytest

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.results import (
    METRICS_COLUMNS,
    MODULE_TESTS_COLUMNS,
    MODULES_COLUMNS,
    TESTS_COLUMNS,
    TRIAL_FILES,
)
from selftouch.experiments.whole_body import (
    MODULE_METRICS_COLUMNS,
    MODULE_TAXELS_COLUMNS,
    WholeBodyConfig,
    WholeBodyResult,
    make_modular_environment,
    run_whole_body_trial,
    whole_body_seed,
)
from selftouch.exploration.modular import ModularAgent
from selftouch.exploration.modular_configs import get_modular_strategy
from selftouch.validation import ParameterError

CONFIG = WholeBodyConfig(
    body="toy", n_trials=3, n_iterations=240, eval_every=80, motor_noise=0.005, seed=3
)


def same(a: WholeBodyResult, b: WholeBodyResult) -> None:
    for name in ("metrics", "tests", "choices", "taxels"):
        pd.testing.assert_frame_equal(getattr(a, name), getattr(b, name))
    assert a.datasets.keys() == b.datasets.keys()
    for module, arrays in a.datasets.items():
        for key, value in arrays.items():
            np.testing.assert_array_equal(value, b.datasets[module][key])


@pytest.fixture(scope="module")
def result() -> WholeBodyResult:
    return run_whole_body_trial(CONFIG, 1)


def test_tables_have_the_documented_columns(result):
    assert MODULE_METRICS_COLUMNS == MODULES_COLUMNS == ("module", *METRICS_COLUMNS)
    assert MODULE_TESTS_COLUMNS == ("module", *TESTS_COLUMNS)
    assert list(result.metrics.columns) == list(MODULE_METRICS_COLUMNS)
    assert list(result.tests.columns) == list(MODULE_TESTS_COLUMNS)
    assert list(result.taxels.columns) == list(MODULE_TAXELS_COLUMNS)
    assert set(result.tables) <= set(TRIAL_FILES) and result.tables["choices"] is result.choices
    modules = ["right-outer", "right-inner", "left-outer", "left-inner"]
    assert list(result.metrics["module"].unique()) == modules
    assert len(result.metrics) == len(CONFIG.checkpoints) * 4
    parts = ["outer", "inner"]
    assert list(result.choices.columns) == [
        "iteration",
        "module",
        "phase",
        "goal_u",
        "goal_v",
        "progress",
        *[f"touch_{p}" for p in parts],
        *[f"interest_{m}" for m in modules],
    ]
    assert len(result.choices) == CONFIG.n_iterations
    boot = result.choices["phase"] == "bootstrap"
    assert result.choices.loc[boot, "goal_u"].isna().all()
    assert result.choices.loc[~boot, "goal_u"].notna().all()


def test_metrics_count_what_they_say(result):
    m = result.metrics
    assert (m["movements"] == m["iteration"]).all()
    assert (m["eval_repeats"] == CONFIG.eval_repeats).all()
    assert m["grid_mre_cm"].isna().all() and (m["grid_unreached"] == -1).all()
    last = m[m["iteration"] == CONFIG.n_iterations].set_index("module")
    for module, arrays in result.datasets.items():
        assert last.loc[module, "cumulative_touches"] == len(arrays["taxel"])
        assert last.loc[module, "database_size"] == len(arrays["taxel"])
        hand, part = module.split("-", 1)
        own_hand = result.choices["module"].str.startswith(hand + "-")
        assert (result.choices.loc[own_hand, f"touch_{part}"] >= 0).sum() == len(arrays["taxel"])
    chosen = result.choices["module"].value_counts()
    assert result.info["chosen"] == {k: int(chosen.get(k, 0)) for k in result.info["modules"]}
    tries = result.tests.groupby(["iteration", "module"]).size()
    targets = m.set_index(["iteration", "module"])["n_targets"] * CONFIG.eval_repeats
    assert (tries == targets.loc[tries.index]).all()


def test_a_trial_is_a_pure_function_of_config_and_index(result):
    same(run_whole_body_trial(CONFIG, 1), result)
    other = run_whole_body_trial(CONFIG, 2)
    assert not other.choices.equals(result.choices)
    # the agent's stream is the first spawned: replaying it gives the trial's choices
    agent_seed = whole_body_seed(CONFIG, 1).spawn(3)[0]
    env_seed = whole_body_seed(CONFIG, 1).spawn(3)[1]
    env = make_modular_environment(CONFIG, rng=np.random.default_rng(env_seed))
    agent = ModularAgent(
        env,
        get_modular_strategy(CONFIG.strategy),
        rng=np.random.default_rng(agent_seed),
        n_iterations=CONFIG.n_iterations,
    )
    names = [agent.modules[r.module].name for r in agent.run(CONFIG.n_iterations)]
    assert names == result.choices["module"].tolist()


def test_evaluating_never_changes_the_learning(result):
    rare = run_whole_body_trial(dataclasses.replace(CONFIG, eval_every=CONFIG.n_iterations), 1)
    pd.testing.assert_frame_equal(rare.choices, result.choices)
    # what the memories hold is the same (the evaluation noise stream differs, not the learning)
    learned = ["module", "cumulative_touches", "coverage_error_cm", "database_size"]
    last = result.metrics[result.metrics["iteration"] == CONFIG.n_iterations]
    pd.testing.assert_frame_equal(
        rare.metrics[learned].reset_index(drop=True), last[learned].reset_index(drop=True)
    )


@pytest.mark.slow
def test_one_or_two_workers_give_identical_trials():
    serial = [run_whole_body_trial(CONFIG, i) for i in range(2)]
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=2, mp_context=context) as pool:
        parallel = list(pool.map(run_whole_body_trial, [CONFIG, CONFIG], [0, 1]))
    for a, b in zip(serial, parallel, strict=True):
        same(a, b)


def test_config_fields_match_experiment_config_and_validate():
    shared = {f.name for f in dataclasses.fields(WholeBodyConfig)} - {"neck"}
    assert shared <= {f.name for f in dataclasses.fields(ExperimentConfig)}
    assert CONFIG.checkpoints == (80, 160, 240)
    assert dataclasses.replace(CONFIG, eval_every=100).checkpoints == (100, 200, 240)
    with pytest.raises(
        ParameterError,
        match=re.escape(
            "The 'eval_every' parameter of WholeBodyConfig must be at most n_iterations (240). "
            "Got 500 instead."
        ),
    ):
        dataclasses.replace(CONFIG, eval_every=500)
    with pytest.raises(
        ParameterError,
        match=re.escape("The 'strategy' parameter of WholeBodyConfig must be one of ['amb-dgb', "),
    ):
        dataclasses.replace(CONFIG, strategy="dgb-32x32")
    with pytest.raises(
        ParameterError,
        match=re.escape(
            "The 'motor_noise' parameter of WholeBodyConfig must be a float in the range [0.0, 0.5]."
        ),
    ):
        dataclasses.replace(CONFIG, motor_noise=-0.1)
    with pytest.raises(IndexError, match=re.escape("Trial index 3 out of range [0, 3).")):
        whole_body_seed(CONFIG, 3)
