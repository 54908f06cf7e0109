"""Strict command-line and config input: each bad value a one-line error naming it."""

from __future__ import annotations

import json
import types

import pytest
from exp_helpers import tiny

from selftouch.cli import main
from selftouch.experiments.config import MAX_CHECKPOINTS
from selftouch.experiments.files import load_experiment, load_study
from selftouch.validation import ParameterError

TINY = ["--body", "toy", "--trials", "1", "--iterations", "20", "--eval-every", "10"]
TINY += ["--quiet", "--no-plots"]


def _error(capsys, argv) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(err)
    return err[-1]


@pytest.mark.parametrize(
    ("option", "value"),
    [("--trials", "1_0"), ("--iterations", "2_0"), ("--workers", "1_0"), ("--seed", "0x1")],
)
def test_int_options_take_decimal_digits_only(capsys, tmp_path, option, value):
    argv = ["run", *TINY, option, value, "--out", str(tmp_path / "r")]
    line = _error(capsys, argv)
    expected = "must be 'auto' or an int" if option == "--workers" else "expected an integer"
    assert f"argument {option}" in line and expected in line and repr(value) in line
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("value", ["1_0", "0.0_1", "0x1"])
def test_number_options_take_decimal_notation_only(capsys, tmp_path, value):
    argv = ["run", *TINY, "--motor-noise", value, "--out", str(tmp_path / "r")]
    assert "argument --motor-noise: expected a number" in _error(capsys, argv)


def test_a_too_long_out_component_is_a_clean_error(capsys, tmp_path):
    argv = ["run", *TINY, "--out", str(tmp_path / ("x" * 300))]
    assert "at most 255" in _error(capsys, argv)


def test_out_into_a_foreign_non_empty_directory_is_refused(capsys, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    line = _error(capsys, ["run", *TINY, "--out", str(tmp_path)])
    assert "non-empty directory that is not a selftouch results directory" in line
    assert "'notes.txt'" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_too_many_checkpoints_are_refused(capsys, tmp_path):
    with pytest.raises(ParameterError, match=f"at most {MAX_CHECKPOINTS} evaluation"):
        tiny(n_iterations=1_000_000, eval_every=1)
    argv = ["run", *TINY, "--iterations", "1000000", "--eval-every", "1"]
    assert "argument --eval-every" in _error(capsys, [*argv, "--out", str(tmp_path / "r")])
    assert tiny(n_iterations=MAX_CHECKPOINTS, eval_every=1).eval_every == 1


@pytest.mark.parametrize(
    ("suffix", "text"),
    [
        (".toml", 'body = "toy"\nn_trials = 2\nn_trials = 3\n'),
        (".yaml", "body: toy\nn_trials: 2\nn_trials: 3\n"),
        (".json", '{"body": "toy", "n_trials": 2, "n_trials": 3}'),
    ],
)
def test_a_repeated_config_key_is_refused_naming_it(tmp_path, suffix, text):
    path = tmp_path / f"c{suffix}"
    path.write_text(text)
    with pytest.raises(ParameterError, match="the key 'n_trials' is given twice"):
        load_experiment(path)


def test_an_empty_experiments_list_is_refused(tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"name": "s", "base": {"body": "toy"}, "experiments": []}))
    with pytest.raises(ParameterError, match="'experiments' list is empty"):
        load_study(path)
    line = _error(capsys, ["study", str(path), "--out", str(tmp_path / "r")])
    assert "'experiments' list is empty" in line and not (tmp_path / "r").exists()


def test_a_dead_scheduler_is_one_line_saying_so():
    from selftouch.experiments import cluster, parallel

    client = types.SimpleNamespace(
        status="closed", submit=lambda *a, **k: _Future(), cancel=lambda fs: None
    )
    scheduler = parallel.DaskScheduler(
        address="tcp://127.0.0.1:1", client=client, worker_timeout=0.01
    )
    with pytest.raises(parallel.SchedulerError) as raised:
        list(cluster.iter_dask([(tiny(), 0)], scheduler))
    message = str(raised.value)
    assert "stopped answering" in message and "resume" in message and "\n" not in message
    client.status = "connecting"  # reconnecting for longer than --worker-timeout: the same
    with pytest.raises(parallel.SchedulerError, match="stopped answering"):
        list(cluster.iter_dask([(tiny(), 0)], scheduler))


class _Future:
    """A Dask future that never finishes."""

    key = "k"

    def add_done_callback(self, callback) -> None:
        """Never called back."""


def test_distributed_loggers_are_silenced():
    import logging

    pytest.importorskip("distributed")
    from selftouch.experiments.parallel import quiet_distributed

    logging.getLogger("distributed.client")
    quiet_distributed()
    for name in ("distributed", "distributed.client", "tornado"):
        assert not logging.getLogger(name).isEnabledFor(logging.CRITICAL)
