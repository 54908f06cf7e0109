"""Trials, results on disk, determinism across workers, resume after an interruption."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
from exp_helpers import files_of, tiny, tiny_study

from selftouch.experiments import (
    METRICS_COLUMNS,
    TESTS_COLUMNS,
    ResultsConflictError,
    StudyConfig,
    dumps_toml,
    run_experiment,
    run_study,
    run_trial,
    trial_seed,
    verify_trial,
    write_trial,
)


def test_trial_seeds_come_from_one_root():
    config = tiny(n_trials=4, seed=11)
    seeds = np.random.SeedSequence(11).spawn(4)
    for i in range(4):
        assert trial_seed(config, i).spawn_key == seeds[i].spawn_key == (i,)
        assert trial_seed(config, i).entropy == 11
    with pytest.raises(IndexError):
        trial_seed(config, 4)


def test_a_trial_is_a_pure_function_of_config_and_index():
    config = tiny()
    a, b = run_trial(config, 1), run_trial(config, 1)
    pd.testing.assert_frame_equal(a.metrics, b.metrics)
    pd.testing.assert_frame_equal(a.tests, b.tests)
    for key in a.dataset:
        np.testing.assert_array_equal(a.dataset[key], b.dataset[key])
    other = run_trial(config, 2)
    assert not np.array_equal(a.dataset["step_touches"], other.dataset["step_touches"]) or not (
        np.array_equal(a.dataset["goals"], other.dataset["goals"], equal_nan=True)
    )


def test_results_follow_the_format(tmp_path):
    config = tiny(n_trials=2)
    out = run_experiment(config, tmp_path / "res", progress=False)
    assert out == tmp_path / "res"
    study = json.loads((out / "study.json").read_text())
    assert study["experiments"] == [config.name]
    assert study["seed"] == 0 and study["package_version"]
    exp = out / config.name
    experiment = json.loads((exp / "experiment.json").read_text())
    assert experiment["hash"] == config.hash and experiment["config"] == config.to_dict()
    assert experiment["strategy"]["interest"]["cells"] == [32, 32]
    taxels = pd.read_csv(exp / "taxels.csv")
    assert list(taxels.columns) == ["taxel", "u", "v", "is_test", "reachable"]
    space = json.loads((exp / "space.json").read_text())
    assert {"low", "high", "taxel_low", "taxel_high", "projection", "metric", "part"} <= set(space)
    for trial in range(2):
        d = exp / f"trial-{trial:03d}"
        assert verify_trial(d).complete
        assert not [p for p in d.iterdir() if p.name.startswith(".")]  # no temporary left
        metrics = pd.read_csv(d / "metrics.csv")
        assert tuple(metrics.columns) == METRICS_COLUMNS
        assert metrics["iteration"].tolist() == [20, 40, 60]
        assert (metrics["n_targets"] == len(taxels[taxels.is_test])).all()
        sums = metrics[["reached_exact", "reached_error", "unreached"]].sum(axis=1)
        assert (sums == metrics["n_targets"]).all()
        assert metrics["cumulative_touches"].tolist() == metrics["touches"].cumsum().tolist()
        tests = pd.read_csv(d / "tests.csv")
        assert tuple(tests.columns) == TESTS_COLUMNS
        assert len(tests) == 3 * metrics["n_targets"].iloc[0] * config.eval_repeats
        assert tests["try"].tolist()[:2] == [0, 1]
        data = np.load(d / "dataset.npz")
        assert data["goals"].shape == (60, 2) and data["step_touches"].shape == (60,)
        assert data["q"].shape[0] == data["x"].shape[0] == data["taxel"].shape[0]
        assert int(data["step_touches"].sum()) == metrics["cumulative_touches"].iloc[-1]
        assert int(data["step_movements"].sum()) == metrics["movements"].iloc[-1]
        config_json = json.loads((d / "config.json").read_text())
        assert config_json["seed"] == {"entropy": 0, "spawn_key": [trial]}
        meta = json.loads((d / "meta.json").read_text())
        assert meta["status"] == "done" and meta["config_hash"] == config.hash
        assert meta["versions"]["numpy"] == np.__version__
        assert meta["timings"]["seconds"] > 0 and "commit" in meta["git"]
        if (d / "interest.npz").exists():
            interest = np.load(d / "interest.npz")
            assert interest["maps"].shape[0] == len(interest["iterations"]) == 3


@pytest.mark.slow
def test_one_and_two_workers_give_identical_files(tmp_path):
    study = tiny_study(n_trials=2)
    one = run_study(study, tmp_path / "one", workers=1, progress=False)
    two = run_study(study, tmp_path / "two", workers=2, progress=True)
    a, b = files_of(one), files_of(two)
    assert a.keys() == b.keys()
    for name in a:
        if name.endswith(("metrics.csv", "tests.csv", "config.json", "taxels.csv")):
            assert a[name] == b[name], name
        if name.endswith(".npz"):
            x, y = np.load(one / name), np.load(two / name)
            for key in x.files:
                np.testing.assert_array_equal(x[key], y[key])


def test_resume_skips_complete_trials_and_redoes_incomplete_ones(tmp_path):
    study = tiny_study(n_trials=3)
    out = run_study(study, tmp_path / "res", progress=False)
    reference = files_of(out)
    exp = out / study.experiments[1].name
    # simulate a killed run: trial 1 lost its meta.json and has a half-written temporary file,
    # trial 2 was never started
    (exp / "trial-001" / "meta.json").unlink()
    (exp / "trial-001" / "metrics.csv").write_text("iteration,movem")
    (exp / "trial-001" / ".dataset.npz.tmp-123").write_bytes(b"partial")
    import shutil

    shutil.rmtree(exp / "trial-002")
    kept = {p: p.stat().st_mtime_ns for p in (exp / "trial-000").iterdir()}
    run_study(study, out, progress=False)
    assert {p: p.stat().st_mtime_ns for p in (exp / "trial-000").iterdir()} == kept
    again = files_of(out)
    assert again.keys() == reference.keys()
    for name in reference:
        if name.endswith((".csv", "config.json")):
            assert again[name] == reference[name], name


def test_a_different_config_in_the_same_directory_is_refused(tmp_path):
    run_experiment(tiny(n_trials=1), tmp_path / "res", progress=False)
    with pytest.raises(ResultsConflictError, match="holds a different study"):
        run_experiment(tiny(n_trials=2), tmp_path / "res", progress=False)
    study = StudyConfig(name=tiny().name, experiments=(tiny(n_trials=2),))
    (tmp_path / "res" / "study.json").unlink()
    with pytest.raises(ResultsConflictError, match="with a different config"):
        run_study(study, tmp_path / "res", progress=False)


def test_write_trial_replaces_an_old_directory(tmp_path):
    result = run_trial(tiny(n_trials=1), 0)
    d = tmp_path / "trial-000"
    d.mkdir()
    (d / "junk.txt").write_text("old")
    write_trial(result, d)
    assert not (d / "junk.txt").exists() and verify_trial(d).complete


@pytest.mark.slow
def test_kill_9_then_resume_equals_an_uninterrupted_run(tmp_path):
    study = StudyConfig(
        name="kill",
        experiments=(tiny(strategy="rgb", n_trials=6, n_iterations=1000, eval_every=100),),
    )
    path = tmp_path / "kill.toml"
    path.write_text(dumps_toml(study))
    out = tmp_path / "killed"
    exp = out / study.experiments[0].name
    command = [
        sys.executable,
        "-m",
        "selftouch.cli",
        "study",
        str(path),
        "--out",
        str(out),
        "--no-plots",
        "--quiet",
    ]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not (exp / "trial-001" / "meta.json").exists():
        assert process.poll() is None, process.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.005)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    finished = [d for d in exp.glob("trial-*") if verify_trial(d).complete]
    assert 2 <= len(finished) < 6
    run_study(study, out, progress=False)
    reference = run_study(study, tmp_path / "reference", progress=False)
    a, b = files_of(out), files_of(reference)
    assert a.keys() == b.keys()
    for name in a:
        if name.endswith((".csv", "config.json")):
            assert a[name] == b[name], name


def test_evaluation_never_feeds_the_learner():
    from selftouch.experiments import evaluate, make_environment
    from selftouch.exploration import Agent, get_strategy

    config = tiny()
    twins = []
    for _ in range(2):
        env = make_environment(config, rng=np.random.default_rng(0))
        agent = Agent(env, get_strategy("dgb-32x32"), rng=np.random.default_rng(3))
        agent.run(40)
        twins.append((env, agent))
    (env, agent), (_, twin) = twins
    before = (agent.iteration, agent.movements, agent.touches, len(agent.database))
    data = {k: v.copy() for k, v in agent.database.to_arrays().items()}
    interest = agent.interest_map().copy()
    checkpoint = evaluate(
        agent,
        env.with_rng(np.random.default_rng(5)),  # the evaluation's own noise stream
        iteration=40,
        movements=agent.movements,
        touches=0,
        cumulative_touches=agent.touches,
        grid_size=5,
        grid_tries=2,
        grid_retry_sigma=0.05,
        rng=np.random.default_rng(9),
    )
    assert checkpoint.test.n_targets == len(env.observation_space.test_taxels)
    assert (agent.iteration, agent.movements, agent.touches, len(agent.database)) == before
    for key, value in agent.database.to_arrays().items():
        np.testing.assert_array_equal(value, data[key])
    np.testing.assert_array_equal(agent.interest_map(), interest)
    # the evaluated agent continues exactly like its twin that was never evaluated
    assert agent.run(20) == twin.run(20)


@pytest.mark.slow
def test_nao_body_small_study(tmp_path):
    from selftouch.experiments import ExperimentConfig

    pytest.importorskip("mujoco")
    study = StudyConfig(
        name="nao-small",
        experiments=(
            ExperimentConfig(
                strategy="dgb-32x32", n_trials=2, n_iterations=60, eval_every=30, grid_size=3
            ),
            ExperimentConfig(
                part="head",
                resolution="high",
                strategy="rgb",
                n_trials=1,
                n_iterations=60,
                eval_every=30,
                grid_size=3,
            ),
        ),
    )
    out = run_study(study, tmp_path / "nao", workers=2, progress=False)
    for experiment, motor_dim, n_targets in zip(study.experiments, (5, 7), (25, 25), strict=True):
        exp = out / experiment.name
        space = json.loads((exp / "space.json").read_text())
        assert len(space["joints"]) == motor_dim and space["env_version"]
        for d in sorted(exp.glob("trial-*")):
            assert verify_trial(d).complete
            metrics = pd.read_csv(d / "metrics.csv")
            assert metrics["iteration"].tolist() == [30, 60]
            assert (metrics["n_targets"] == n_targets).all()
            assert metrics["cumulative_touches"].iloc[-1] > 0
            meta = json.loads((d / "meta.json").read_text())
            assert meta["versions"]["mujoco"] and meta["env_version"] == space["env_version"]
            q = np.load(d / "dataset.npz")["q"]
            assert q.shape[1] == motor_dim


@pytest.mark.parametrize(("part", "collisions"), [("torso", "hand"), ("head", "all")])
def test_taxels_csv_marks_exactly_the_tables_never_touched_taxels(tmp_path, part, collisions):
    from selftouch.experiments.config import ExperimentConfig
    from selftouch.experiments.preparation import task_records
    from selftouch.simulation.reachability_table import taxel_classes

    config = ExperimentConfig(part=part, collisions=collisions)
    taxels = task_records(config).taxels
    classes = taxel_classes("right", part, "low", collisions)
    assert classes is not None
    never = [i for i, c in enumerate(classes) if c == "never"]
    assert taxels.loc[~taxels["reachable"].astype(bool), "taxel"].tolist() == never
    assert taxels["reachable"].notna().all()
