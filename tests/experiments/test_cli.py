"""The ``selftouch run`` / ``selftouch study`` commands through ``main([...])``."""

from __future__ import annotations

import json
import re
import sys
import types
from pathlib import Path

import pandas as pd
import pytest
from exp_helpers import tiny_study

from selftouch import cli
from selftouch.experiments import dumps_toml
from selftouch.exploration import strategy_names

TINY = [
    "--body",
    "toy",
    "--trials",
    "2",
    "--iterations",
    "40",
    "--eval-every",
    "20",
    "--grid-size",
    "3",
    "--quiet",
]


def run(capsys, *argv):
    code = cli.main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_run_writes_results_and_prints_the_directory(tmp_path, capsys):
    out = tmp_path / "res"
    code, stdout, _ = run(
        capsys, "run", *TINY, "--strategy", "rgb", "--out", str(out), "--no-plots"
    )
    assert code == 0
    assert stdout.strip().splitlines()[-1] == str(out)
    metrics = pd.read_csv(out / "toy-low__rgb" / "trial-001" / "metrics.csv")
    assert metrics["iteration"].tolist() == [20, 40]
    # the same command again resumes: nothing to do, same directory
    code, stdout, _ = run(
        capsys, "run", *TINY, "--strategy", "rgb", "--out", str(out), "--no-plots"
    )
    assert code == 0 and stdout.strip() == str(out)


def test_default_out_is_named_after_the_config(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, _ = run(capsys, "run", *TINY, "--trials", "1", "--no-plots")
    assert code == 0
    printed = stdout.strip().splitlines()[-1]
    expected = re.escape(str(tmp_path.resolve() / "results")) + r"/toy-low__dgb-32x32-[0-9a-f]{8}"
    assert re.fullmatch(expected, printed)  # absolute, so it can be pasted anywhere
    assert (Path(printed) / "study.json").exists()


def test_bad_field_in_a_config_file_names_the_file_option(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('body = "toy"\nn_trials = 0\n')
    code, _, err = run(capsys, "run", "--config", str(path))
    assert code == 2
    assert (
        "argument --config: The 'n_trials' parameter of ExperimentConfig must be an int in the "
        "range [1, 10000]. Got 0 instead." in err
    )


def test_config_file_then_options_override(tmp_path, capsys):
    path = tmp_path / "exp.toml"
    path.write_text(
        'body = "toy"\nstrategy = "rmb"\nn_trials = 1\nn_iterations = 20\n'
        "eval_every = 10\ngrid_size = 2\n"
    )
    out = tmp_path / "res"
    code, _, _ = run(
        capsys,
        "run",
        "--config",
        str(path),
        "--seed",
        "5",
        "--out",
        str(out),
        "--no-plots",
        "--quiet",
    )
    assert code == 0
    experiment = json.loads((out / "toy-low__rmb" / "experiment.json").read_text())
    assert experiment["config"]["seed"] == 5 and experiment["config"]["n_trials"] == 1


def test_plots_are_drawn_unless_no_plots(tmp_path, capsys, monkeypatch):
    calls = []
    fake = types.ModuleType("selftouch.plots")
    fake.plot_results = lambda path: calls.append(path)
    monkeypatch.setitem(sys.modules, "selftouch.plots", fake)
    out = tmp_path / "res"
    assert run(capsys, "run", *TINY, "--trials", "1", "--out", str(out))[0] == 0
    assert calls == [out]


def test_study_file_and_overrides(tmp_path, capsys):
    path = tmp_path / "study.toml"
    path.write_text(dumps_toml(tiny_study(n_trials=1)))
    out = tmp_path / "res"
    code, stdout, _ = run(
        capsys,
        "study",
        str(path),
        "--iterations",
        "20",
        "--eval-every",
        "10",
        "--out",
        str(out),
        "--no-plots",
        "--quiet",
    )
    assert code == 0 and stdout.strip() == str(out)
    study = json.loads((out / "study.json").read_text())
    assert study["experiments"] == ["toy-low__rmb", "toy-low__dgb-32x32"]
    metrics = pd.read_csv(out / "toy-low__rmb" / "trial-000" / "metrics.csv")
    assert metrics["iteration"].tolist() == [10, 20]


def test_help_documents_every_option(capsys):
    assert cli.main(["run", "--help"]) == 0
    text = capsys.readouterr().out
    for option in (
        "--strategy",
        "--part",
        "--hand",
        "--resolution",
        "--mode",
        "--trials",
        "--iterations",
        "--eval-every",
        "--seed",
        "--workers",
        "--scheduler",
        "--out",
        "--config",
        "--no-plots",
        "--body",
        "--preset",
        "--projection",
        "--metric",
    ):
        assert option in text, option
    assert cli.main(["study", "--help"]) == 0
    text = capsys.readouterr().out
    assert "paper" in text and "--workers" in text and "--scheduler" in text


BAD_ARGS = [
    (["run", "--strategy", "nope"], "argument --strategy: invalid choice: 'nope' (choose from"),
    (["run", "--part", "leg"], "argument --part: invalid choice: 'leg' (choose from"),
    (["run", "--resolution", "4k"], "argument --resolution: invalid choice: '4k'"),
    (["run", "--trials", "many"], "argument --trials: expected an integer like 10; got 'many'"),
    (
        ["run", "--trials", "0"],
        "argument --trials: The 'n_trials' parameter of ExperimentConfig must be an int in the "
        "range [1, 10000]. Got 0 instead.",
    ),
    (
        ["run", "--eval-every", "0"],
        "argument --eval-every: The 'eval_every' parameter of ExperimentConfig must be an int in "
        "the range [1, 10000000]. Got 0 instead.",
    ),
    (
        ["run", "--part", "r_wrist"],
        "argument --part: The 'part' parameter of ExperimentConfig cannot be 'r_wrist' with hand "
        "'right'",
    ),
    (
        ["run", "--iterations", "50"],
        "argument --iterations: eval_every (default 100) must be <= --iterations (50); add "
        "--eval-every N with N <= 50.",
    ),
    (
        ["run", "--workers", "0", "--body", "toy"],
        "argument --workers: The 'workers' parameter must be 'auto' or an int in the range "
        "[1, inf). Got 0 instead.",
    ),
    (
        ["run", "--workers", "two", "--body", "toy"],
        "argument --workers: The 'workers' parameter must be 'auto' or an int in the range "
        "[1, inf). Got 'two' instead.",
    ),
    (
        ["run", "--scheduler", "localhost:8786", "--body", "toy"],
        "argument --scheduler: must be a Dask scheduler address like tcp://host:8786. "
        "Got 'localhost:8786' instead.",
    ),
    (
        ["run", "--config", "missing.toml"],
        "argument --config: Config file 'missing.toml' does not exist.",
    ),
    (["study", "missing.yaml"], "argument STUDY: Config file 'missing.yaml' does not exist."),
    (["run", "--preset", "right-torso"], "Unknown experiment preset 'right-torso'."),
    (["study", "papr"], "Unknown study preset 'papr'. Did you mean 'paper'?"),
    (["study", "paper", "--trials", "-1"], "argument --trials: The 'n_trials' parameter"),
    (["run", "--bogus"], "unrecognized arguments: --bogus"),
    (["walk"], "argument COMMAND: invalid choice: 'walk'"),
]


@pytest.mark.parametrize(("argv", "message"), BAD_ARGS)
def test_bad_arguments_exit_2_with_a_clear_message(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err
    assert "Traceback" not in err
    assert err.startswith("usage: selftouch")


def test_strategy_choices_are_listed(capsys):
    _, _, err = run(capsys, "run", "--strategy", "nope")
    for name in strategy_names():
        assert repr(name) in err


def test_dask_missing_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails
    code, _, err = run(
        capsys,
        "run",
        *TINY,
        "--scheduler",
        "tcp://127.0.0.1:1",
        "--out",
        str(tmp_path / "r"),
        "--no-plots",
    )
    assert code == 2
    assert 'pip install "selftouch[dask]"' in err and "Traceback" not in err


def test_no_command_prints_help(capsys):
    assert cli.main([]) == 2
    assert "run" in capsys.readouterr().out


@pytest.mark.slow
def test_study_paper_preset_with_tiny_budgets_on_the_nao(tmp_path, capsys):
    out = tmp_path / "paper"
    code, stdout, _ = run(
        capsys,
        "study",
        "paper",
        "--trials",
        "1",
        "--iterations",
        "10",
        "--eval-every",
        "10",
        "--grid-size",
        "0",
        "--out",
        str(out),
        "--no-plots",
        "--quiet",
    )
    assert code == 0 and stdout.strip() == str(out)
    study = json.loads((out / "study.json").read_text())
    # 4 settings x 6 strategies, but no DO on high-res skin (the paper ran none there)
    assert len(study["experiments"]) == 20
    assert not [name for name in study["experiments"] if "high" in name and "-do" in name]
    assert len(list(out.glob("*/trial-000/meta.json"))) == 20
    taxels = (out / "right-torso-low__rgb" / "taxels.csv").read_text().splitlines()
    assert taxels[0] == "taxel,u,v,is_test,reachable" and len(taxels) == 26
    assert {line.rsplit(",", 1)[1] for line in taxels[1:]} == {"True", "False"}


def test_workers_default_to_auto_one_per_available_core(monkeypatch):
    import os

    from selftouch.experiments import ExperimentConfig, parallel

    parser = cli.build_parser()
    assert parser.parse_args(["run"]).workers == "auto"
    assert parser.parse_args(["study", "paper"]).workers == "auto"
    assert parser.parse_args(["run", "--workers", "AUTO"]).workers == "auto"
    assert parser.parse_args(["study", "paper", "--workers", "3"]).workers == 3
    assert parallel.available_cores() == len(os.sched_getaffinity(0))
    monkeypatch.setattr(parallel, "available_cores", lambda: 4)
    trials = [(ExperimentConfig(n_iterations=1000), t) for t in range(10)]
    assert parallel.resolve_workers("auto", trials) == 4
    assert parallel.resolve_workers("auto", trials[:3]) == 3  # at most one per trial
    assert parallel.resolve_workers("auto", trials[:1]) == 1
    short = [(ExperimentConfig(n_iterations=100), t) for t in range(10)]
    assert parallel.resolve_workers("auto", short) == 1  # 1000 iterations: not worth a worker
    toy = [(ExperimentConfig(body="toy", n_iterations=6000), t) for t in range(2)]
    assert parallel.resolve_workers("auto", toy) == 1  # 12000 toy iterations: as cheap
    assert parallel.resolve_workers(2, short) == 2
