"""Experiment and study configs: validation messages, presets, TOML/YAML round trips, hashes."""

from __future__ import annotations

import json
import re

import pytest

from selftouch.experiments import (
    PAPER_STRATEGIES,
    ExperimentConfig,
    StudyConfig,
    config_hash,
    default_experiment,
    dumps_toml,
    dumps_yaml,
    experiment_preset,
    experiment_preset_names,
    load_experiment,
    load_study,
    study_preset,
    study_preset_names,
)
from selftouch.exploration import strategy_names
from selftouch.validation import Interval, Options, ParameterError, flat_fields


def test_defaults_are_the_run_default():
    config = default_experiment()
    assert config == ExperimentConfig()
    assert (config.strategy, config.hand, config.part, config.resolution) == (
        "dgb-32x32",
        "right",
        "torso",
        "low",
    )
    assert (config.n_trials, config.n_iterations, config.eval_every, config.mode) == (
        10,
        1000,
        100,
        "physical",
    )
    assert config.body == "nao"
    assert config.name == "right-torso-low__dgb-32x32"
    assert config.checkpoints == tuple(range(100, 1001, 100))


def test_checkpoints_end_with_last_iteration():
    assert ExperimentConfig(n_iterations=250, eval_every=100).checkpoints == (100, 200, 250)
    assert ExperimentConfig(n_iterations=5, eval_every=5).checkpoints == (5,)


BAD = [
    (
        {"strategy": "dgb"},
        "The 'strategy' parameter of ExperimentConfig must be one of {names}. Got 'dgb' instead.",
    ),
    (
        {"part": "arm"},
        "The 'part' parameter of ExperimentConfig must be one of "
        "['torso', 'head', 'r_wrist', 'l_wrist', 'whole-body']. Got 'arm' instead.",
    ),
    (
        {"hand": "both"},
        "The 'hand' parameter of ExperimentConfig must be one of ['right', 'left']. "
        "Got 'both' instead.",
    ),
    (
        {"resolution": "medium"},
        "The 'resolution' parameter of ExperimentConfig must be one of ['low', 'high']. "
        "Got 'medium' instead.",
    ),
    (
        {"mode": "slow"},
        "The 'mode' parameter of ExperimentConfig must be one of ['fast', 'physical']. "
        "Got 'slow' instead.",
    ),
    (
        {"body": "icub"},
        "The 'body' parameter of ExperimentConfig must be one of ['nao', 'toy']. "
        "Got 'icub' instead.",
    ),
    (
        {"projection": "spherical"},
        "The 'projection' parameter of ExperimentConfig must be one of "
        "[None, 'planar', 'cylindrical', 'cylindrical-arc', 'sleeve']. Got 'spherical' instead.",
    ),
    (
        {"part": "torso", "projection": "sleeve"},
        "The 'projection' parameter of ExperimentConfig must be one of ['planar', 'cylindrical', "
        "'cylindrical-arc'] (or None) for part 'torso'. Got 'sleeve' instead.",
    ),
    (
        {"n_trials": 0},
        "The 'n_trials' parameter of ExperimentConfig must be an int in the range [1, 10000]. "
        "Got 0 instead.",
    ),
    (
        {"n_trials": 2.0},
        "The 'n_trials' parameter of ExperimentConfig must be an int in the range [1, 10000]. "
        "Got 2.0 instead.",
    ),
    (
        {"n_iterations": True},
        "The 'n_iterations' parameter of ExperimentConfig must be an int in the range [1, 10000000]. "
        "Got True instead.",
    ),
    (
        {"eval_every": -5},
        "The 'eval_every' parameter of ExperimentConfig must be an int in the range [1, 10000000]. "
        "Got -5 instead.",
    ),
    (
        {"seed": -1},
        "The 'seed' parameter of ExperimentConfig must be an int in the range [0, inf). "
        "Got -1 instead.",
    ),
    (
        {"goal_padding": float("nan")},
        "The 'goal_padding' parameter of ExperimentConfig must be a float in the range "
        "[0.0, inf). Got nan instead.",
    ),
    (
        {"grid_size": 1000},
        "The 'grid_size' parameter of ExperimentConfig must be an int in the range [0, 100]. "
        "Got 1000 instead.",
    ),
    (
        {"label": "my run"},
        "The 'label' parameter of ExperimentConfig must be a name of letters, digits, '_', '.', "
        "'-', '@' that starts with a letter or digit (at most 200 characters) or None. Got "
        "'my run' instead.",
    ),
    (
        {"part": "r_wrist"},
        "The 'part' parameter of ExperimentConfig cannot be 'r_wrist' with hand 'right' (a hand "
        "cannot touch its own wrist); use part 'l_wrist' or the other hand.",
    ),
    (
        {"hand": "left", "part": "l_wrist"},
        "The 'part' parameter of ExperimentConfig cannot be 'l_wrist' with hand 'left' (a hand "
        "cannot touch its own wrist); use part 'r_wrist' or the other hand.",
    ),
    (
        {"n_iterations": 50},
        "The 'eval_every' parameter of ExperimentConfig must be at most n_iterations (50). "
        "Got 100 instead.",
    ),
]


@pytest.mark.parametrize(("fields", "message"), BAD)
def test_bad_fields_give_exact_messages(fields, message):
    from selftouch.exploration.modular_configs import modular_strategy_names
    from selftouch.rl import method_names

    message = message.format(names=[*strategy_names(), *modular_strategy_names(), *method_names()])
    with pytest.raises(ParameterError, match=re.escape(message) + "$"):
        ExperimentConfig(**fields)


def _bad_value(constraint):
    if isinstance(constraint, Options):
        return "not-an-option"
    if isinstance(constraint, Interval):
        return -1 if constraint.low is not None else "x"
    return "bad name with spaces!"


@pytest.mark.parametrize("field", [f.name for f in flat_fields(ExperimentConfig)])
def test_every_field_has_a_constraint_that_rejects_a_bad_value(field):
    info = {f.name: f for f in flat_fields(ExperimentConfig)}[field]
    constraint = info.metadata["constraint"]
    assert info.metadata["doc"]
    with pytest.raises(ParameterError, match=re.escape(f"The {field!r} parameter")):
        ExperimentConfig(**{field: _bad_value(constraint)})


def test_float_fields_are_normalised_so_the_hash_is_stable():
    assert ExperimentConfig(goal_padding=1) == ExperimentConfig(goal_padding=1.0)
    assert config_hash(ExperimentConfig(goal_padding=1)) == config_hash(ExperimentConfig())
    assert isinstance(ExperimentConfig(grid_retry_sigma=0).grid_retry_sigma, float)


def test_unknown_field_suggests_a_close_match():
    with pytest.raises(ParameterError, match=re.escape("Did you mean 'n_trials'?")):
        ExperimentConfig.from_dict({"n_trial": 3})


def test_hash_is_stable_and_order_independent():
    a = ExperimentConfig.from_dict({"n_trials": 3, "strategy": "rgb", "part": "head"})
    b = ExperimentConfig.from_dict({"part": "head", "strategy": "rgb", "n_trials": 3})
    assert a.hash == b.hash == config_hash(a)
    assert len(a.hash) == 64
    assert a.hash != ExperimentConfig(n_trials=3, strategy="rgb").hash
    # the canonical text: sorted keys, no spaces (so other tools can recompute it)
    import hashlib

    from selftouch.experiments.variants import hashed_data

    text = json.dumps(hashed_data(a), sort_keys=True, separators=(",", ":"))
    assert hashlib.sha256(text.encode()).hexdigest() == a.hash
    # the hash covers the resolved strategy and the task version, not only the names
    assert set(hashed_data(a)) == {"config", "strategy", "task_version"}
    assert hashed_data(a)["strategy"]["inverse"] == {"sigma": 0.1, "sigma_unit": "range_ratio"}


@pytest.mark.parametrize("fmt", ["toml", "yaml", "yml", "json"])
def test_experiment_round_trip(tmp_path, fmt):
    config = ExperimentConfig(
        hand="left",
        part="head",
        resolution="high",
        strategy="rgb",
        n_trials=3,
        seed=7,
        projection="cylindrical-arc",
        goal_padding=0.5,
        label="my-exp",
    )
    path = tmp_path / f"exp.{fmt}"
    if fmt == "toml":
        path.write_text(dumps_toml(config))
    elif fmt == "json":
        path.write_text(json.dumps(config.to_dict()))
    else:
        path.write_text(dumps_yaml(config))
    loaded = load_experiment(path)
    assert loaded == config
    assert loaded.hash == config.hash


def test_hand_written_toml_and_yaml(tmp_path):
    (tmp_path / "a.toml").write_text('strategy = "rmb"\nn_trials = 2\ngoal_padding = 1\n')
    (tmp_path / "a.yaml").write_text("strategy: rmb\nn_trials: 2\n")
    a, b = load_experiment(tmp_path / "a.toml"), load_experiment(tmp_path / "a.yaml")
    assert a == b == ExperimentConfig(strategy="rmb", n_trials=2)
    assert a.hash == b.hash


def test_bad_files(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        load_experiment(tmp_path / "missing.toml")
    (tmp_path / "a.ini").write_text("x=1")
    with pytest.raises(ParameterError, match=re.escape("unknown format '.ini'")):
        load_experiment(tmp_path / "a.ini")
    (tmp_path / "b.toml").write_text("n_trials = = 3")
    with pytest.raises(ParameterError, match="could not be parsed"):
        load_experiment(tmp_path / "b.toml")
    (tmp_path / "c.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(ParameterError, match="must hold a table"):
        load_experiment(tmp_path / "c.yaml")
    (tmp_path / "d.toml").write_text('stratgy = "rmb"\n')
    with pytest.raises(ParameterError, match=re.escape("Did you mean 'strategy'?")):
        load_experiment(tmp_path / "d.toml")


def test_study_file_grid_and_list(tmp_path):
    (tmp_path / "s.toml").write_text(
        'name = "mine"\n[base]\nn_trials = 2\nn_iterations = 200\n'
        '[grid]\npart = ["torso", "head"]\nstrategy = ["rmb", "rgb"]\n'
        '[[experiments]]\nhand = "left"\npart = "r_wrist"\nstrategy = "dgb-32x32"\n'
    )
    study = load_study(tmp_path / "s.toml")
    assert study.name == "mine"
    assert [e.name for e in study.experiments] == [
        "right-torso-low__rmb",
        "right-torso-low__rgb",
        "right-head-low__rmb",
        "right-head-low__rgb",
        "left-r_wrist-low__dgb-32x32",
    ]
    assert all(e.n_trials == 2 and e.n_iterations == 200 for e in study.experiments)
    assert study.n_trials == 10
    # round trips through TOML and YAML (written as an explicit list)
    for name, text in (("t.toml", dumps_toml(study)), ("t.yaml", dumps_yaml(study))):
        (tmp_path / name).write_text(text)
        again = load_study(tmp_path / name)
        assert again == study and again.hash == study.hash


def test_bad_studies(tmp_path):
    with pytest.raises(ParameterError, match=re.escape("Unknown study key 'grids'. Did you mean")):
        StudyConfig.from_dict({"name": "x", "grids": {}})
    with pytest.raises(ParameterError, match=re.escape("A study needs a 'name'.")):
        StudyConfig.from_dict({"experiments": [{}]})
    with pytest.raises(ParameterError, match=re.escape("two experiments are named")):
        StudyConfig.from_dict({"name": "x", "experiments": [{}, {"n_trials": 2}]})
    with pytest.raises(ParameterError, match=re.escape("in experiments[1]")):
        StudyConfig.from_dict({"name": "x", "experiments": [{}, {"bogus": 1}]})
    with pytest.raises(ParameterError, match=re.escape("grid entry 'part' must be a non-empty")):
        StudyConfig.from_dict({"name": "x", "grid": {"part": []}})
    with pytest.raises(ParameterError, match=re.escape("The 'name' parameter of StudyConfig")):
        StudyConfig(name="a b", experiments=(ExperimentConfig(),))
    with pytest.raises(ParameterError, match=re.escape("The 'experiments' parameter")):
        StudyConfig(name="a", experiments=())


def test_presets_cover_the_paper_and_beyond():
    registered = set(strategy_names())
    assert set(PAPER_STRATEGIES) <= registered
    names = set(experiment_preset_names())
    for part in ("torso", "head"):
        for res in ("low", "high"):
            for strategy in PAPER_STRATEGIES:
                assert f"right-{part}-{res}__{strategy}" in names
                assert f"left-{part}-{res}__{strategy}" in names
    assert "right-l_wrist-high__dgb-32x32" in names and "left-r_wrist-low__rmb" in names
    preset = experiment_preset("right-head-high__rgb", n_trials=3)
    assert (preset.part, preset.resolution, preset.strategy, preset.n_trials) == (
        "head",
        "high",
        "rgb",
        3,
    )
    with pytest.raises(ParameterError, match=re.escape("Unknown experiment preset 'right-torso'")):
        experiment_preset("right-torso")


def test_study_presets():
    assert {"paper", "beyond", "all", "quick"} <= set(study_preset_names())
    paper = study_preset("paper")
    # every strategy in every setting, but DO on low-res only (the paper ran none on high-res)
    assert len(paper.experiments) == 4 * len(PAPER_STRATEGIES) - 2 * 2
    assert {e.hand for e in paper.experiments} == {"right"}
    assert {(e.part, e.resolution) for e in paper.experiments} == {
        ("torso", "low"),
        ("torso", "high"),
        ("head", "low"),
        ("head", "high"),
    }
    assert all(e.n_trials == 10 and e.n_iterations == 1000 for e in paper.experiments)
    assert study_preset("paper", n_trials=2).n_trials == 2 * len(paper.experiments)
    assert paper.replace_all(mode="physical").experiments[0].mode == "physical"
    with pytest.raises(ParameterError, match=re.escape("Did you mean 'paper'?")):
        study_preset("papr")
