"""The results format: checksums, damage detection, redo on resume, check, lock, config refusal."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time

import pytest
from exp_helpers import files_of, tiny

from selftouch.cli import main
from selftouch.experiments import (
    ResultsConflictError,
    ResultsLockedError,
    run_experiment,
    verify_trial,
)
from selftouch.experiments.lock import results_lock
from selftouch.experiments.results import (
    FORMAT_VERSION,
    TRIAL_FILES,
    ResultsError,
    read_dataset,
    read_metrics,
    read_tests,
)

TRIAL_DATA_FILES = ("config.json", "metrics.csv", "tests.csv", "dataset.npz", "interest.npz")


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished 2-trial DGB experiment (with interest maps) and a pristine copy of its files."""
    out = tmp_path_factory.mktemp("finished") / "res"
    config = tiny(n_trials=2)
    run_experiment(config, out, progress=False)
    return config, out


def test_meta_lists_every_file_with_its_checksum(finished):
    config, out = finished
    trial = out / config.name / "trial-000"
    meta = json.loads((trial / "meta.json").read_text())
    assert meta["format_version"] == FORMAT_VERSION and meta["status"] == "done"
    assert sorted(meta["files"]) == sorted(TRIAL_DATA_FILES)
    for name, record in meta["files"].items():
        data = (trial / name).read_bytes()
        assert record["size"] == len(data)
        import hashlib

        assert record["sha256"] == hashlib.sha256(data).hexdigest()
    assert verify_trial(trial).complete


@pytest.mark.parametrize("name", TRIAL_DATA_FILES)
@pytest.mark.parametrize("damage", ["truncate", "empty", "delete", "flip"])
def test_every_kind_of_damage_is_detected(finished, tmp_path, name, damage):
    import shutil

    config, out = finished
    trial = tmp_path / "trial-000"
    shutil.copytree(out / config.name / "trial-000", trial)
    path = trial / name
    data = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "empty":
        path.write_bytes(b"")
    elif damage == "delete":
        path.unlink()
    else:  # same size, one byte changed
        path.write_bytes(data[:-1] + bytes([data[-1] ^ 1]))
    check = verify_trial(trial)
    assert check.status == "damaged"
    assert any(name in problem for problem in check.problems), check.problems


def test_an_unfinished_trial_is_incomplete_not_damaged(tmp_path):
    (tmp_path / "trial-000").mkdir()
    (tmp_path / "trial-000" / "metrics.csv").write_text("iteration\n")
    check = verify_trial(tmp_path / "trial-000")
    assert check.status == "incomplete" and "never finished" in check.problems[0]


@pytest.mark.parametrize("name", ["metrics.csv", "tests.csv", "dataset.npz", "interest.npz"])
def test_a_damaged_trial_is_redone_exactly_and_said_so(finished, tmp_path, capsys, name):
    import shutil

    config, pristine = finished
    out = tmp_path / "res"
    shutil.copytree(pristine, out)
    reference = files_of(out)
    damaged = out / config.name / "trial-001" / name
    damaged.write_bytes(damaged.read_bytes()[:10])
    untouched = out / config.name / "trial-000"
    kept = {p.name: p.stat().st_mtime_ns for p in untouched.iterdir()}
    # `selftouch check` reports it first (exit 1) ...
    assert main(["check", str(out)]) == 1
    report = capsys.readouterr().out
    assert "damaged 1" in report and f"trial-001: damaged ({name}" in report
    # ... and a rerun redoes exactly that trial, byte-identical
    run_experiment(config, out, progress=True)
    err = capsys.readouterr().err
    assert f"redoing {config.name} trial 1: damaged ({name}" in err
    assert {p.name: p.stat().st_mtime_ns for p in untouched.iterdir()} == kept
    again = files_of(out)
    for key, data in reference.items():
        if not key.endswith("meta.json") and not key.startswith("."):
            assert again[key] == data, key
    assert main(["check", str(out)]) == 0
    assert "no damage found" in capsys.readouterr().out


def test_readers_name_the_file_of_a_damaged_trial(finished, tmp_path):
    import shutil

    config, out = finished
    trial = tmp_path / "trial-000"
    shutil.copytree(out / config.name / "trial-000", trial)
    (trial / "dataset.npz").write_bytes(b"PK\x03\x04broken")
    with pytest.raises(ResultsError, match=re.escape(f"{trial / 'dataset.npz'} is not a readable")):
        read_dataset(trial)
    (trial / "metrics.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ResultsError, match="has columns \\['a', 'b'\\]"):
        read_metrics(trial)
    (trial / "tests.csv").unlink()
    with pytest.raises(ResultsError, match="does not exist"):
        read_tests(trial)


def test_unreadable_records_of_this_study_are_rewritten_others_refused(finished, tmp_path):
    """A damaged study.json / experiment.json never blocks a resume when the directory proves it
    is this study's (only its experiments; every trial with its config hash); else refused."""
    import shutil

    config, pristine = finished
    out = tmp_path / "res"
    shutil.copytree(pristine, out)
    before = files_of(out / config.name)
    (out / "study.json").write_text("garbage{")
    (out / config.name / "experiment.json").write_text("[]")
    run_experiment(config, out, progress=False)
    assert files_of(out / config.name) == before
    assert json.loads((out / "study.json").read_text())["hash"]
    # a directory that also holds something else is not provably this study's: refused
    (out / "study.json").write_text("garbage{")
    (out / "unrelated").mkdir()
    with pytest.raises(ResultsConflictError, match="not a readable study record.*--force-new"):
        run_experiment(config, out, progress=False)
    assert (out / "study.json").read_text() == "garbage{"
    (out / "study.json").unlink()
    # an experiment.json beside a trial of another experiment: refused, never rewritten
    meta_path = out / config.name / "trial-000" / "meta.json"
    meta = json.loads(meta_path.read_text())
    meta_path.write_text(json.dumps({**meta, "config_hash": "0" * 64}))
    (out / config.name / "experiment.json").write_text("[]")
    with pytest.raises(ResultsConflictError, match="not a readable experiment record"):
        run_experiment(config, out, progress=False)
    assert (out / config.name / "experiment.json").read_text() == "[]"
    run_experiment(config, out, progress=False, force_new=True)
    assert all(verify_trial(out / config.name / f"trial-{i:03d}").complete for i in range(2))


def test_an_edited_strategy_parameter_is_refused(finished, tmp_path):
    import shutil

    config, pristine = finished
    out = tmp_path / "res"
    shutil.copytree(pristine, out)
    path = tmp_path / "edited.toml"
    path.write_text(
        'body = "toy"\nstrategy = "dgb-32x32"\nn_trials = 2\nn_iterations = 60\n'
        "eval_every = 20\ngrid_size = 4\neps = 0.3\n"
        f'label = "{config.name}"\n'
    )
    assert main(["run", "--config", str(path), "--out", str(out), "--no-plots", "--quiet"]) == 2
    for key in ("inverse_sigma", "motor_noise", "seed"):
        changed = {"inverse_sigma": 0.07, "motor_noise": 0.02, "seed": 7}[key]
        import dataclasses

        edited = dataclasses.replace(config, label=config.name, **{key: changed})
        with pytest.raises(ResultsConflictError, match="different"):
            run_experiment(edited, out, progress=False)


@pytest.mark.slow
def test_a_second_run_on_the_same_directory_exits_at_once(tmp_path):
    out = tmp_path / "res"
    out.mkdir()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from selftouch.experiments.lock import results_lock\n"
            f"with results_lock({str(out)!r}):\n"
            "    print('locked', flush=True); time.sleep(60)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
        start = time.monotonic()
        second = subprocess.run(
            [sys.executable, "-m", "selftouch.cli", "run", "--body", "toy", "--out", str(out)],
            capture_output=True,
            text=True,
            timeout=30,
        )
        assert time.monotonic() - start < 60  # no waiting for the lock (the 2-s figure: BENCHMARKS)
        assert second.returncode == 2
        assert f"results directory {out} in use by PID {holder.pid}" in second.stderr
        assert "Traceback" not in second.stderr
    finally:
        holder.kill()
        holder.wait()
    # the kernel released the dead holder's lock: it is taken over at once
    with results_lock(out):
        pass


def test_the_lock_refuses_a_second_holder_in_process(tmp_path):
    with results_lock(tmp_path), pytest.raises(ResultsLockedError, match="in use by PID"):
        with results_lock(tmp_path):
            pass


def test_trial_file_names_are_the_documented_ones():
    assert TRIAL_FILES == {
        "config": "config.json",
        "metrics": "metrics.csv",
        "tests": "tests.csv",
        "dataset": "dataset.npz",
        "interest": "interest.npz",
        "modules": "modules.csv",
        "module_tests": "module_tests.csv",
        "choices": "choices.csv",
        "meta": "meta.json",
    }
