"""A closed, self-proving results tree: copied, duplicated and forged trials, unbounded or special
files, escaping study entries, check as a gate, version mixes, umask modes, planted links."""

from __future__ import annotations

import json
import os
import shutil
import stat
import time

import pytest
from exp_helpers import files_of, tiny_study

from selftouch.cli import main
from selftouch.experiments import ResultsConflictError, run_study, verify_trial
from selftouch.experiments.check import EXIT_DAMAGED, EXIT_INCOMPLETE, check_results
from selftouch.experiments.results import (
    MAX_META_BYTES,
    ResultsError,
    atomic_write,
    read_json,
    read_study,
)


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    """A finished two-experiment study of 2 trials each."""
    out = tmp_path_factory.mktemp("pristine") / "res"
    study = tiny_study(n_trials=2)
    run_study(study, out, progress=False)
    return study, out


@pytest.fixture
def copy(pristine, tmp_path):
    study, out = pristine
    target = tmp_path / "res"
    shutil.copytree(out, target, symlinks=True)
    return study, target


def _damaged_then_redone(study, out, trial, pristine_out):
    """``trial`` is damaged for check (exit 1), then the next run redoes it byte-identically."""
    assert verify_trial(trial).status == "damaged"
    assert main(["check", str(out)]) == EXIT_DAMAGED
    run_study(study, out, progress=False)
    assert verify_trial(trial).complete
    assert main(["check", str(out)]) == 0
    redone, original = (
        {k: v for k, v in files_of(d).items() if k != "meta.json"}  # meta: timings, date
        for d in (trial, pristine_out / trial.parent.name / trial.name)
    )
    assert redone == original


def test_a_trial_copied_from_another_experiment_is_damaged_and_redone(pristine, copy):
    study, out = copy
    rmb, dgb = (out / e.name for e in study.experiments)
    shutil.rmtree(dgb / "trial-001")
    shutil.copytree(rmb / "trial-001", dgb / "trial-001")
    check = verify_trial(dgb / "trial-001")
    assert any("config hash" in p for p in check.problems)
    _damaged_then_redone(study, out, dgb / "trial-001", pristine[1])


def test_a_duplicated_trial_is_damaged_and_redone(pristine, copy):
    study, out = copy
    exp = out / study.experiments[1].name
    shutil.rmtree(exp / "trial-001")
    shutil.copytree(exp / "trial-000", exp / "trial-001")
    assert "trial 0, the directory is trial-001" in verify_trial(exp / "trial-001").problems[0]
    _damaged_then_redone(study, out, exp / "trial-001", pristine[1])


@pytest.mark.parametrize(
    "forge",
    [
        {"config_hash": "garbage"},
        {"seed": {"entropy": 1, "spawn_key": [0]}},
        {"seed": {"entropy": 0, "spawn_key": [1]}},
    ],
)
def test_a_forged_meta_is_damaged_and_never_used(pristine, copy, forge):
    from selftouch.plots import load_results

    study, out = copy
    trial = out / study.experiments[0].name / "trial-000"
    meta = json.loads((trial / "meta.json").read_text())
    (trial / "meta.json").write_text(json.dumps({**meta, **forge}))
    results = load_results(out)
    assert [c.directory for c in results.skipped] == [trial]
    assert sorted(set(results.metrics["trial"])) == [0, 1]  # the other experiment's trial 0 only
    _damaged_then_redone(study, out, trial, pristine[1])


@pytest.mark.parametrize("entry", ["../other", "/tmp", "a/b", "..", ".", ""])
def test_study_entries_must_be_names_inside_the_root(copy, entry):
    from selftouch.plots import load_results

    study, out = copy
    record = json.loads((out / "study.json").read_text())
    record["experiments"] = [entry, *record["experiments"]]
    (out / "study.json").write_text(json.dumps(record))
    with pytest.raises(ResultsError, match="not a directory name inside"):
        read_study(out)
    assert main(["check", str(out)]) == EXIT_DAMAGED
    with pytest.raises(ResultsError):
        load_results(out)


@pytest.mark.parametrize(
    ("name", "plant"),
    [
        ("meta.json", "fifo"),
        ("tests.csv", "fifo"),
        ("dataset.npz", "zero"),
        ("meta.json", "zero"),
        ("meta.json", "huge"),
        ("meta.json", "deep"),
        ("metrics.csv", "huge"),
    ],
)
def test_special_and_unbounded_files_are_damaged_fast_and_redone(pristine, copy, name, plant):
    study, out = copy
    trial = out / study.experiments[1].name / "trial-000"
    path = trial / name
    path.unlink()
    if plant == "fifo":
        os.mkfifo(path)
    elif plant == "zero":
        path.symlink_to("/dev/zero")
    elif plant == "huge":  # sparse: 2 GiB of nothing, never read
        with path.open("wb") as handle:
            handle.truncate(2 << 30)
    else:
        path.write_text("[" * 200_000)
    start = time.monotonic()
    report = check_results(out)
    assert time.monotonic() - start < 2
    assert report.damaged == 1
    assert verify_trial(trial).status == "damaged"
    _damaged_then_redone(study, out, trial, pristine[1])


def test_json_bounds():
    assert MAX_META_BYTES < 2 << 30


def test_read_json_refuses_repeats_depth_and_size(tmp_path):
    path = tmp_path / "x.json"
    path.write_text('{"a": 1, "a": 2}')
    with pytest.raises(ResultsError, match="repeated"):
        read_json(path)
    path.write_text("[" * 40 + "]" * 40)
    with pytest.raises(ResultsError, match="deeper"):
        read_json(path)
    path.write_text("[1]" + " " * 100)
    with pytest.raises(ResultsError, match="more than the 10 bytes"):
        read_json(path, 10)


def test_an_absurd_n_trials_is_a_clean_damage_and_rewritten_on_resume(pristine, copy, capsys):
    study, out = copy
    record = out / study.experiments[0].name / "experiment.json"
    data = json.loads(record.read_text())
    data["config"]["n_trials"] = 1e12
    record.write_text(json.dumps(data))
    assert main(["check", str(out)]) == EXIT_DAMAGED
    assert "n_trials" in capsys.readouterr().out
    run_study(study, out, progress=False)
    assert main(["check", str(out)]) == 0
    assert record.read_bytes() == (pristine[1] / record.parent.name / record.name).read_bytes()


def test_check_exits_3_on_missing_or_unfinished_trials_and_on_empty_trees(copy, tmp_path, capsys):
    study, out = copy
    assert main(["check", str(out)]) == 0
    exp = out / study.experiments[0].name
    (exp / "trial-001" / "meta.json").unlink()  # unfinished
    assert main(["check", str(out)]) == EXIT_INCOMPLETE
    shutil.rmtree(exp / "trial-001")  # missing
    assert main(["check", str(out)]) == EXIT_INCOMPLETE
    assert "missing 1" in capsys.readouterr().out
    other = tmp_path / "other"  # another tool's tree: a study.json that expects no trial
    other.mkdir()
    (other / "study.json").write_text(json.dumps({"name": "x", "experiments": [], "hash": "h"}))
    assert main(["check", str(other)]) == EXIT_INCOMPLETE


def test_resuming_under_another_version_is_refused_unless_allowed(pristine, copy, capsys):
    study, out = copy
    record = json.loads((out / "study.json").read_text())
    (out / "study.json").write_text(json.dumps({**record, "package_version": "0.0.1"}))
    with pytest.raises(ResultsConflictError, match=r"selftouch 0\.0\.1 .*--allow-version-mix"):
        run_study(study, out, progress=False)
    with pytest.raises(ResultsConflictError) as refused:
        run_study(study, out, progress=False)
    running = json.loads((out / "study.json").read_text())
    assert running["package_version"] == "0.0.1"  # refused: nothing rewritten
    assert "\n" not in str(refused.value) and "MuJoCo" in str(refused.value)
    run_study(study, out, progress=False, allow_version_mix=True)
    mixed = json.loads((out / "study.json").read_text())["mixed_versions"]
    assert any("0.0.1" in v for v in mixed) and len(mixed) == 2


def test_files_honour_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        out = tmp_path / "res"
        run_study(tiny_study(n_trials=1), out, progress=False)
        from selftouch.plots import plot_results

        plot_results(out, formats=("png",))
    finally:
        os.umask(old)
    modes = {
        str(p.relative_to(out)): stat.S_IMODE(p.stat().st_mode)
        for p in out.rglob("*")
        if p.is_file()
    }
    assert modes and {m for m in modes.values()} == {0o644}, modes
    os.umask(0o027)
    try:
        atomic_write(tmp_path / "g.txt", b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "g.txt").stat().st_mode) == 0o640


def test_a_planted_link_at_any_temporary_name_is_never_written_through(tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("keep")
    target = tmp_path / "dir" / "out.json"
    target.parent.mkdir()
    (target.parent / ".out.json.tmp").symlink_to(victim)
    atomic_write(target, b"new")
    assert victim.read_text() == "keep" and target.read_bytes() == b"new"
    target.unlink()
    target.symlink_to(victim)  # a link at the target itself is replaced, not followed
    atomic_write(target, b"newer")
    assert victim.read_text() == "keep" and not target.is_symlink()
    assert not [
        p for p in target.parent.iterdir() if p.name.endswith(".tmp") and not p.is_symlink()
    ]


def test_a_linked_trial_directory_is_damaged_and_replaced(pristine, copy, tmp_path):
    study, out = copy
    elsewhere = tmp_path / "elsewhere"
    exp = out / study.experiments[0].name
    shutil.move(exp / "trial-001", elsewhere)
    (exp / "trial-001").symlink_to(elsewhere)
    before = files_of(elsewhere)
    assert verify_trial(exp / "trial-001").problems == ("the trial directory is a symbolic link",)
    _damaged_then_redone(study, out, exp / "trial-001", pristine[1])
    assert files_of(elsewhere) == before  # nothing written through the link


def test_trials_beyond_n_trials_are_damaged(copy):
    study, out = copy
    exp = out / study.experiments[0].name
    shutil.copytree(exp / "trial-001", exp / "trial-002")
    meta = json.loads((exp / "trial-002" / "meta.json").read_text())
    (exp / "trial-002" / "meta.json").write_text(json.dumps({**meta, "trial": 2}))
    problems = verify_trial(exp / "trial-002").problems
    assert any("beyond the experiment's 2 trials" in p for p in problems)


def test_a_fifo_in_place_of_a_trial_directory_is_redone(pristine, copy):
    study, out = copy
    trial = out / study.experiments[0].name / "trial-001"
    shutil.rmtree(trial)
    os.mkfifo(trial)
    assert main(["check", str(out)]) == EXIT_INCOMPLETE  # not a trial directory: missing
    run_study(study, out, progress=False)
    assert trial.is_dir() and verify_trial(trial).complete
