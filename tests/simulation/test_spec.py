"""TaskSpec: every task field declared and validated once, reached the same way from every entry."""

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from selftouch.experiments import ExperimentConfig
from selftouch.experiments.files import load_experiment
from selftouch.experiments.results import json_bytes
from selftouch.experiments.variants import config_hash, hashed_data
from selftouch.experiments.whole_body import WholeBodyConfig
from selftouch.simulation.factory import make_task
from selftouch.simulation.spec import MAX_MOTOR_NOISE, NOISE, TaskSpec
from selftouch.simulation.toy import ToyArm
from selftouch.simulation.toy_modules import ToyModularBody
from selftouch.validation import Interval, Options, ParameterError, flat_fields

SRC = Path(__file__).resolve().parents[2] / "src" / "selftouch"
WRIST = (
    "cannot be 'r_wrist' with hand 'right' (a hand cannot touch its own wrist); use part "
    "'l_wrist' or the other hand."
)


def _bad(constraint):
    if isinstance(constraint, Options):
        return "not-an-option"
    assert isinstance(constraint, Interval)
    return -1.0


@pytest.mark.parametrize("field", [f.name for f in dataclasses.fields(TaskSpec)])
def test_each_bad_field_names_itself_and_its_range(field):
    info = {f.name: f for f in dataclasses.fields(TaskSpec)}[field]
    constraint = info.metadata["constraint"]
    value = _bad(constraint)
    message = (
        f"The {field!r} parameter of TaskSpec must be {constraint.describe()}. "
        f"Got {value!r} instead."
    )
    with pytest.raises(ParameterError, match=re.escape(message)):
        TaskSpec(**{field: value})
    # the same rule, naming the config the user built
    with pytest.raises(
        ParameterError, match=re.escape(message.replace("of TaskSpec", "of ExperimentConfig"))
    ):
        ExperimentConfig(**{field: value})


def test_the_noise_bound_is_the_configs_for_every_body():
    assert NOISE.describe() == "a float in the range [0.0, 0.5]" and MAX_MOTOR_NOISE == 0.5
    for build in (
        lambda: TaskSpec(motor_noise=0.6),
        lambda: TaskSpec(start_jitter=0.6),
        lambda: ExperimentConfig(motor_noise=0.6),
        lambda: WholeBodyConfig(motor_noise=0.6),
        lambda: ToyArm(motor_noise=0.6),
        lambda: ToyModularBody(motor_noise=0.6, rng=np.random.default_rng(0)),
    ):
        with pytest.raises(ParameterError, match=re.escape("in the range [0.0, 0.5]. Got 0.6")):
            build()


def test_the_motor_noise_bound_is_defined_in_one_place_in_src():
    """No copy of the bound: every bound of the noise reads ``spec.MAX_MOTOR_NOISE``."""
    definition = re.compile(r"^\s*MAX_MOTOR_NOISE\s*=", re.M)
    literal = re.compile(r"(?i)(noise|jitter)[^\n]*\b0\.5\b|\b0\.5\b[^\n]*(noise|jitter)")
    interval = re.compile(r"Interval\(\s*float,\s*0(\.0)?,\s*0\.5")
    found, copies = [], []
    for path in sorted(SRC.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        found += [path.name for _ in definition.finditer(text)]
        lines = text.splitlines()
        copies += [
            f"{path.name}: {x.strip()}" for x in lines if literal.search(x) or interval.search(x)
        ]
    assert found == ["spec.py"]
    assert copies == ["spec.py: MAX_MOTOR_NOISE = 0.5"]


def test_the_wrist_rule_is_one_rule_from_every_entry(capsys):
    from selftouch.cli import main
    from selftouch.gym import SelfTouchEnv
    from selftouch.simulation.task import make_nao_task

    for owner, build in (
        ("TaskSpec", lambda: TaskSpec(hand="right", part="r_wrist")),
        ("ExperimentConfig", lambda: ExperimentConfig(hand="right", part="r_wrist")),
        ("SelfTouchEnv", lambda: SelfTouchEnv(hand="right", part="r_wrist")),
        ("make_nao_task", lambda: make_nao_task(hand="right", part="r_wrist")),
    ):
        with pytest.raises(
            ParameterError, match=re.escape(f"The 'part' parameter of {owner} {WRIST}")
        ):
            build()
    assert main(["run", "--hand", "right", "--part", "r_wrist", "--out", "unused"]) == 2
    assert f"The 'part' parameter of ExperimentConfig {WRIST}" in capsys.readouterr().err
    assert main(["reach", "--hand", "right", "--part", "r_wrist"]) == 2
    assert f"The 'part' parameter of TaskSpec {WRIST}" in capsys.readouterr().err
    # the toy body has no wrists: the rule is the Nao's
    assert TaskSpec(body="toy", hand="right", part="r_wrist").part == "r_wrist"


def test_experiment_config_nests_its_task_and_stays_flat_in_plain_data():
    config = ExperimentConfig(body="toy", resolution="high", motor_noise=0, strategy="rgb")
    assert config.task == TaskSpec(body="toy", resolution="high", motor_noise=0.0)
    assert config.motor_noise == config.task.motor_noise == 0.0  # float, as hashed
    data = config.to_dict()
    assert "task" not in data and list(data)[:4] == ["label", "body", "hand", "part"]
    assert ExperimentConfig.from_dict(data) == config
    assert [f.name for f in flat_fields(ExperimentConfig)] == list(data)
    # a whole task and flat fields together: the flat fields replace the task's
    again = ExperimentConfig(task=config.task, resolution="low", strategy="rgb")
    assert again.task.body == "toy" and again.resolution == "low"
    assert dataclasses.replace(config, seed=4).task == config.task
    with pytest.raises(TypeError, match="unexpected keyword argument 'hands'"):
        ExperimentConfig(hands="right")


def test_make_task_builds_the_toy_bodies_of_a_spec():
    rng = np.random.default_rng(0)
    arm = make_task(TaskSpec(body="toy", goal_padding=0.5, motor_noise=0.01), rng)
    assert isinstance(arm, ToyArm) and arm.motor_noise == 0.01 and arm.config.padding == 0.5
    modular = make_task(TaskSpec(body="toy", part="whole-body", motor_noise=0.0), rng)
    assert isinstance(modular, ToyModularBody) and modular.hands == ("right", "left")
    with pytest.raises(
        ParameterError, match="The 'spec' parameter of make_task must be a TaskSpec"
    ):
        make_task({"body": "toy"}, rng)  # type: ignore[arg-type]


def test_a_flat_config_file_still_loads(tmp_path):
    path = tmp_path / "experiment.toml"
    path.write_text(
        'body = "toy"\nresolution = "high"\nmotor_noise = 0.02\nstrategy = "rgb"\n'
        "n_iterations = 200\neval_every = 100\n"
    )
    config = load_experiment(path)
    assert config.task == TaskSpec(body="toy", resolution="high", motor_noise=0.02)
    path.write_text('body = "toy"\nmotor_nosie = 0.02\n')
    with pytest.raises(ParameterError, match="Unknown parameter 'motor_nosie'.*'motor_noise'"):
        load_experiment(path)


#: ``experiment.json``'s config as the format before TaskSpec wrote it, and the sha256 of the
#: whole record (name, hash, config, strategy, task version) it wrote.
OLD_CONFIG = {
    "label": None, "body": "nao", "hand": "left", "part": "r_wrist", "neck": True,
    "resolution": "high", "mode": "fast", "collisions": "all", "motor_noise": 0.02,
    "start_jitter": 0.01, "projection": "sleeve", "metric": "graph", "goal_padding": 0.5,
    "strategy": "rgb", "inverse_sigma": None, "inverse_sigma_unit": None, "eps": None,
    "cells": None, "do_trials": None, "do_budget": None, "do_x0_noise": None, "do_memory": None,
    "bootstrap_until": None, "bootstrap_touches": None, "bootstrap_moves": None,
    "bootstrap_radius": None, "n_trials": 2, "n_iterations": 200, "eval_every": 100,
    "eval_repeats": 2, "seed": 0, "grid_size": 0, "grid_tries": 2, "grid_retry_sigma": 0.0,
}  # fmt: skip
OLD_HASH = "af9fffafa868f807bdc49afbd01fa27140e13c8a33a6d1bb95118b5619ba8457"
OLD_RECORD_SHA256 = "591d63c8f434588a15ebc9ce13597fbf3143751d9447fefe0cca4d6ac1d8b543"


def test_an_old_experiment_json_still_loads_and_is_rewritten_byte_for_byte():
    import hashlib

    config = ExperimentConfig.from_dict(json.loads(json.dumps(OLD_CONFIG)))
    assert config.task == TaskSpec(
        hand="left", part="r_wrist", resolution="high", mode="fast", collisions="all",
        motor_noise=0.02, start_jitter=0.01, projection="sleeve", metric="graph",
        goal_padding=0.5,
    )  # fmt: skip
    assert config_hash(config) == OLD_HASH
    data = hashed_data(config)
    assert data["config"] == OLD_CONFIG
    record = {"name": config.name, "hash": OLD_HASH, **data}
    record = {k: record[k] for k in ("name", "hash", "config", "strategy", "task_version")}
    assert hashlib.sha256(json_bytes(record)).hexdigest() == OLD_RECORD_SHA256


def test_whole_body_config_holds_a_whole_body_task():
    config = WholeBodyConfig(body="toy", neck=False, n_iterations=100, eval_every=50)
    assert config.task == TaskSpec(body="toy", part="whole-body", neck=False)
    assert config.body == "toy" and not config.neck
    with pytest.raises(ParameterError, match="The 'part' parameter of WholeBodyConfig must be"):
        WholeBodyConfig(part="torso")
    exp = ExperimentConfig(body="toy", part="whole-body", strategy="amb-dgb", motor_noise=0)
    assert WholeBodyConfig.of(exp).task is exp.task


def test_the_gym_env_and_the_body_are_built_from_a_spec():
    from selftouch.gym import SelfTouchEnv
    from selftouch.simulation.body import BodyConfig

    env = SelfTouchEnv(
        part="head", mode="fast", task_options={"motor_noise": 0.0, "metric": "graph"}
    )
    spec = TaskSpec(part="head", mode="fast", motor_noise=0.0, metric="graph")
    assert env.task_spec == env.task.spec == spec
    assert env.task.body.config == BodyConfig.for_task(spec)
    assert env.task.observation_space.metric == "graph"
    env.close()
    limbs = {
        "head": ("right", "head"),
        "torso": ("right",),
        "l_wrist": ("right", "left"),
        "whole-body": ("right", "left", "head"),
    }
    for part, actuated in limbs.items():
        assert BodyConfig.for_task(TaskSpec(part=part)).actuated == actuated
    with pytest.raises(
        ParameterError,
        match=re.escape("The 'motor_noise' parameter of SelfTouchEnv must be a float in the range"),
    ):
        SelfTouchEnv(task_options={"motor_noise": 0.6})


def test_the_gym_env_takes_a_whole_spec():
    import pickle

    from selftouch.gym import SelfTouchEnv

    spec = TaskSpec(hand="left", part="head", mode="fast", motor_noise=0.0)
    env = SelfTouchEnv(task_spec=spec, action="absolute")
    assert env.task_spec == spec and env.task.hand == "left" and env.task.mode == "fast"
    assert pickle.loads(pickle.dumps(env)).task_spec == spec
    env.close()
    for kwargs, message in (
        ({"hand": "left"}, "The 'hand' parameter of SelfTouchEnv must be 'right' with a task_spec"),
        ({"task_options": {"motor_noise": 0.0}}, "The 'task_options' parameter of SelfTouchEnv"),
    ):
        with pytest.raises(ParameterError, match=re.escape(message)):
            SelfTouchEnv(task_spec=spec, **kwargs)
    with pytest.raises(
        ParameterError, match=re.escape("The 'part' parameter of SelfTouchEnv must")
    ):
        SelfTouchEnv(task_spec=TaskSpec(part="whole-body"))
    with pytest.raises(
        ParameterError, match="'task_spec' parameter of SelfTouchEnv must be a Task"
    ):
        SelfTouchEnv(task_spec={"part": "head"})
