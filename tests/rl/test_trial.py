"""RL baselines as experiment strategies: HER + SAC trains, trials are reproducible, stored and
evaluated like goal babbling, and the ``rl`` study compares them with goal babbling."""

import json
import re
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.rl  # run by `pytest -m rl` (.ci/run does) with the rl extra installed
pytest.importorskip("gymnasium")  # part of the test extra

from selftouch.experiments import (  # noqa: E402
    METRICS_COLUMNS,
    TESTS_COLUMNS,
    ExperimentConfig,
    run_study,
    run_trial,
    study_preset,
)
from selftouch.experiments.presets import RL_BUDGET, RL_STRATEGIES  # noqa: E402
from selftouch.experiments.results import trial_dir, verify_trial  # noqa: E402
from selftouch.experiments.rl_trial import evaluate_policy  # noqa: E402
from selftouch.experiments.study import StudyConfig  # noqa: E402
from selftouch.gym import SelfTouchEnv  # noqa: E402
from selftouch.rl import RLMissingError, get_method, method_names  # noqa: E402
from selftouch.validation import ParameterError  # noqa: E402


@pytest.fixture(autouse=True)
def sb3():
    """Stable-Baselines3: without the rl extra every test here is skipped, saying so (collected
    all the same, so that the default run deselects them by their marker)."""
    return pytest.importorskip(
        "stable_baselines3", reason="needs the rl extra: pip install 'selftouch[rl]'"
    )


@pytest.fixture
def one_thread():
    """Torch on one thread (as RL trials do): two threads on a loaded 2-core machine crawl."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def test_her_sac_trains_500_steps_and_relabels_with_the_env_reward(sb3, one_thread):
    env = SelfTouchEnv(action="delta", observe_tip=True)
    model = sb3.SAC(
        "MultiInputPolicy",
        env,
        replay_buffer_class=sb3.HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
        buffer_size=1000,
        learning_starts=100,
        batch_size=64,
        policy_kwargs={"net_arch": [32, 32]},
        seed=0,
        device="cpu",
    )
    model.learn(total_timesteps=500)
    assert model.num_timesteps == 500 and model.replay_buffer.size() == 500
    batch = model.replay_buffer.sample(256)
    achieved = batch.next_observations["achieved_goal"].numpy()
    desired = batch.observations["desired_goal"].numpy()
    rewards = batch.rewards.numpy().ravel()
    np.testing.assert_allclose(rewards, env.compute_reward(achieved, desired, {}), atol=1e-6)
    assert 0 < np.sum(rewards == 0.0) < len(rewards)  # relabelled successes among failures


def _config(strategy: str, **changes) -> ExperimentConfig:
    fields = {"strategy": strategy, "n_trials": 2, "n_iterations": 300, "eval_every": 150}
    return ExperimentConfig(**{**fields, **changes})


def test_rl_trial_rows_have_the_metrics_columns_and_are_reproducible():
    config = _config("ppo")
    a, b = run_trial(config, 0), run_trial(config, 0)
    assert list(a.metrics.columns) == list(METRICS_COLUMNS)
    assert list(a.tests.columns) == list(TESTS_COLUMNS)
    assert a.metrics["movements"].tolist() == [150, 300] == a.metrics["iteration"].tolist()
    assert a.info["movements"] == 300  # PPO stops at the budget, not at the end of a rollout
    assert a.info["eval_movements"] == 2 * 25 * 2  # absolute actions: one movement an episode
    assert (a.metrics["n_targets"] == 25).all() and len(a.tests) == 2 * 25 * 2  # 2 tries each
    assert (a.metrics["eval_repeats"] == 2).all()
    counts = a.metrics[["reached_exact", "reached_error", "unreached"]].sum(axis=1)
    assert (counts == 25).all()
    assert a.metrics.equals(b.metrics) and a.tests.equals(b.tests)
    for key, array in a.dataset.items():
        np.testing.assert_array_equal(array, b.dataset[key])
    data = a.dataset
    assert data["goals"].shape == (300, 2) and np.isfinite(data["goals"]).all()
    assert data["step_touches"].sum() == len(data["taxel"]) == len(data["q"]) == a.info["touches"]
    assert a.info["touches"] == a.metrics["cumulative_touches"].iloc[-1]
    assert a.interest is None and a.info["rl"]["method"]["algorithm"] == "ppo"
    c = run_trial(config, 1)
    assert not np.array_equal(c.dataset["goals"], a.dataset["goals"])  # another trial's seed


def test_sac_her_strategy_runs_its_trial_with_delta_episodes():
    result = run_trial(_config("sac-her", part="head", n_iterations=500, eval_every=250), 0)
    assert result.metrics["movements"].tolist() == [250, 500]
    assert (result.metrics["n_targets"] == 24).all()
    assert result.info["rl"]["method"]["her"] == {
        "n_sampled_goal": 4,
        "goal_selection_strategy": "future",
    }
    assert result.info["rl"]["env"]["action"] == "delta"
    tries = 2 * 24 * 2
    assert tries <= result.info["eval_movements"] <= 5 * tries  # up to 5 movements an episode
    assert result.info["touches"] == result.metrics["cumulative_touches"].iloc[-1] > 0


def test_evaluation_reaches_every_test_taxel_once():
    env = SelfTouchEnv(part="torso", action="absolute", task_options={"motor_noise": 0.0})
    home = env.task.action_space.home
    outcome = evaluate_policy(lambda obs: home, env, repeats=2)
    home_taxel = env.task.execute(home).taxel
    assert outcome.targets.tolist() == list(range(25)) and outcome.repeats == 2
    assert (outcome.reached == home_taxel).all() and outcome.reached_exact == 1
    assert outcome.errors[home_taxel] == 0.0 and outcome.unreached == 0


def test_rl_configs_refuse_what_does_not_apply():
    assert {"sac-her", "ppo"} <= set(method_names())
    with pytest.raises(ValueError, match=re.escape("Got 'sac' instead. Did you mean 'sac-her'?")):
        get_method("sac")
    message = "The 'eps' parameter of ExperimentConfig must be None for the RL strategy 'ppo'"
    with pytest.raises(ParameterError, match=re.escape(message)):
        _config("ppo", eps=0.2)
    message = (
        "The 'grid_size' parameter of ExperimentConfig must be 0 for the RL strategy 'sac-her'"
    )
    with pytest.raises(ParameterError, match=re.escape(message)):
        _config("sac-her", grid_size=10)
    message = "The 'body' parameter of ExperimentConfig must be 'nao' for the RL strategy 'ppo'"
    with pytest.raises(ParameterError, match=re.escape(message)):
        _config("ppo", body="toy")
    with pytest.raises(ParameterError, match=re.escape("for part 'whole-body'. Got 'ppo'")):
        _config("ppo", part="whole-body")
    a, b = _config("ppo"), _config("sac-her")
    assert a.rl and b.rl and not _config("rgb").rl
    assert a.hash != b.hash and a.name == "right-torso-low__ppo"


def test_the_rl_study_preset_and_its_budget():
    study = study_preset("rl")
    strategies = [e.strategy for e in study.experiments]
    assert strategies == list(RL_STRATEGIES) * 2
    assert [e.part for e in study.experiments] == ["torso"] * 4 + ["head"] * 4
    assert {(e.resolution, e.n_trials, e.n_iterations) for e in study.experiments} == {
        ("low", 5, RL_BUDGET)
    }
    assert {e.eval_every for e in study.experiments} == {RL_BUDGET // 5}
    longer = study_preset("rl", n_iterations=20_000)
    assert {(e.n_iterations, e.eval_every) for e in longer.experiments} == {(20_000, 4000)}
    fixed = study_preset("rl", n_iterations=20_000, eval_every=500)
    assert {e.eval_every for e in fixed.experiments} == {500}


def test_cli_budget_sets_the_movements_of_every_experiment(monkeypatch, tmp_path):
    from selftouch.cli import app as cli

    seen = {}

    def execute(args, parser, study):
        seen["s"] = study
        return 0

    monkeypatch.setattr(cli, "_execute", execute)
    assert cli.main(["study", "rl", "--budget", "500", "--trials", "1"]) == 0
    study = seen["s"]
    assert {(e.n_iterations, e.eval_every, e.n_trials) for e in study.experiments} == {
        (500, 100, 1)
    }


def test_a_missing_stable_baselines3_is_reported_before_anything_is_written(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import raises ImportError
    study = StudyConfig(name="rl-missing", experiments=(_config("ppo", n_trials=1),))
    with pytest.raises(RLMissingError, match=re.escape("pip install 'selftouch[rl]'")):
        run_study(study, tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def test_an_rl_study_is_stored_checked_and_compared_with_goal_babbling(tmp_path):
    from selftouch.plots import all_findings, load_results

    budget = {"n_trials": 1, "n_iterations": 120, "eval_every": 60}
    study = StudyConfig(
        name="rl-tiny",
        experiments=(_config("ppo", **budget), _config("rgb", **budget)),
    )
    out = run_study(study, tmp_path / "rl", progress=False)
    for e in study.experiments:
        check = verify_trial(trial_dir(out / e.name, 0))
        assert check.complete, check.problems
    meta = json.loads((trial_dir(out / "right-torso-low__ppo", 0) / "meta.json").read_text())
    assert meta["rl"]["method"]["algorithm"] == "ppo" and meta["rl"]["env"]["action"] == "absolute"
    results = load_results(out)
    ppo = results.experiment("right-torso-low__ppo")
    assert ppo.is_rl and not ppo.is_goal_babbling and ppo.strategy_label == "PPO"
    assert results.experiment("right-torso-low__rgb").is_goal_babbling
    findings = all_findings(results)
    versus = [f for f in findings if f.finding.startswith("At equal movements, goal babbling")]
    assert [f.setting for f in versus] == ["right hand → torso, low-res: RGB vs PPO"]
    assert versus[0].verdict == "too few trials" and versus[0].basis == "movements"
    assert not any("PPO" in f.setting for f in findings if f.source == "paper")
