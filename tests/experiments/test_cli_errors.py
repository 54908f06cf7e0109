"""Every bad input of ``selftouch run`` / ``study``: one error line, non-zero exit, nothing written.

The table rows run in-process in an empty working directory; each row pins the whole error line
``selftouch <cmd>: error: <message>``, the exit code, the absence of a traceback, a time limit
and that no file under the working directory was created or changed.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from dask_helpers import closed_port_address, fake_service, local_cluster

from selftouch import cli

TINY = ["--body", "toy", "--trials", "2", "--iterations", "40", "--eval-every", "20"]
TINY += ["--grid-size", "3", "--quiet", "--no-plots"]


@dataclasses.dataclass(frozen=True)
class Row:
    """One bad command line: ``{tmp}`` is the working directory, ``{addr}`` the service's."""

    id: str
    argv: list[str]
    message: str
    code: int = 2
    files: dict[str, bytes] = dataclasses.field(default_factory=dict)  # written before the run
    service: str | None = None  # "refused", "silent", "http": what listens at {addr}
    seconds: float = 5.0
    marks: tuple[pytest.MarkDecorator, ...] = ()


# a results tree of another run, as the runner writes it (the markers are what counts)
OTHER = {
    "other/study.json": b'{"name": "other", "hash": "0123"}',
    "other/toy-low__rgb/experiment.json": b'{"name": "toy-low__rgb", "hash": "4567"}',
    "other/toy-low__rgb/trial-000/meta.json": b"{}",
}
LATIN1 = 'body = "toy"\nlabel = "caf\xe9"\n'.encode("latin-1")
BOMB = "\n".join(
    [
        'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]',
        *(
            f"{x}: &{x} [{', '.join([f'*{p}'] * 9)}]"
            for p, x in zip("abcdefgh", "bcdefghi", strict=True)
        ),
    ]
).encode()
NOT_UTF8 = "is not UTF-8 text (byte 0xe9 at position {}); save it with the UTF-8 encoding."
NO_ALIAS = (
    "could not be parsed: YAML anchors and aliases ('&' / '*') are not allowed in a config "
    "(line 1); write the values out"
)
TIMEOUT = "must be a float in the range (0.0, inf) (seconds). Got"
CANNOT_REACH = (
    "Could not connect to the Dask scheduler at {addr} within 0.5 s (connection refused). Check "
    "the address (start one with `dask scheduler` and workers with `dask worker {addr}`), or "
    "raise --scheduler-timeout."
)
GIVE = "give the address `dask scheduler` prints (default port 8786)."
DASK = ["--scheduler", "{addr}", "--scheduler-timeout", "0.5"]

ROWS = [
    # --out
    Row(
        "out-unwritable",
        ["run", *TINY, "--out", "/proc/forbidden"],
        "argument --out: cannot write in '/proc' (No such file or directory): give a writable "
        "directory.",
    ),
    Row(
        "out-is-a-file",
        ["run", *TINY, "--out", "some-file.txt"],
        "argument --out: 'some-file.txt' is a file, not a directory: give a new or a results "
        "directory.",
        files={"some-file.txt": b"notes"},
    ),
    Row(
        "out-under-a-file",
        ["run", *TINY, "--out", "some-file.txt/res"],
        "argument --out: cannot create 'some-file.txt/res': '{tmp}/some-file.txt' is a file.",
        files={"some-file.txt": b"notes"},
    ),
    Row(
        "out-empty",
        ["run", *TINY, "--out", ""],
        "argument --out: must be a directory path; got an empty string (use --out . for the "
        "current directory)",
    ),
    Row(
        "out-blank-study",
        ["study", "quick", "--out", " "],
        "argument --out: must be a directory path; got an empty string (use --out . for the "
        "current directory)",
    ),
    Row(
        "out-inside-an-experiment",
        ["run", *TINY, "--out", "other/toy-low__rgb/mine"],
        "argument --out: 'other/toy-low__rgb/mine' is inside the experiment directory "
        "'{tmp}/other/toy-low__rgb' of the results directory '{tmp}/other': give a directory "
        "outside that results tree.",
        files=OTHER,
    ),
    Row(
        "out-inside-a-trial",
        ["run", *TINY, "--out", "other/toy-low__rgb/trial-000/x"],
        "argument --out: 'other/toy-low__rgb/trial-000/x' is inside the trial directory "
        "'{tmp}/other/toy-low__rgb/trial-000' of the results directory '{tmp}/other': give a "
        "directory outside that results tree.",
        files=OTHER,
    ),
    Row(
        "out-inside-a-results-root",
        ["run", *TINY, "--out", "other/new"],
        "argument --out: 'other/new' is inside the results directory '{tmp}/other': give a "
        "directory outside that results tree.",
        files=OTHER,
    ),
    Row(
        "out-is-an-experiment",
        ["run", *TINY, "--out", "other/toy-low__rgb"],
        "argument --out: 'other/toy-low__rgb' is an experiment directory of the results "
        "directory '{tmp}/other': give that one to resume it, or another directory.",
        files=OTHER,
    ),
    # config files
    Row(
        "config-latin-1",
        ["run", "--config", "exp.toml", "--quiet"],
        f"argument --config: Config file 'exp.toml' {NOT_UTF8.format(25)}",
        files={"exp.toml": LATIN1},
    ),
    Row(
        "study-latin-1",
        ["study", "s.toml", "--quiet"],
        f"argument STUDY: Config file 's.toml' {NOT_UTF8.format(30)}",
        files={"s.toml": b'name = "s"\n[base]\n' + LATIN1[13:]},
    ),
    Row(
        "config-too-large",
        ["run", "--config", "big.yaml"],
        "argument --config: Config file 'big.yaml' is larger than the limit of 1048576 bytes "
        "(1 MiB); a config is a few tables of parameters.",
        files={"big.yaml": b"body: toy\n" + b"# padding\n" * 110_000},
    ),
    Row(
        "config-yaml-alias-bomb",
        ["run", "--config", "bomb.yaml"],
        f"argument --config: Config file 'bomb.yaml' {NO_ALIAS}",
        files={"bomb.yaml": BOMB},
        seconds=2.0,
    ),
    Row(
        "study-yaml-alias",
        ["study", "s.yaml"],
        "argument STUDY: Config file 's.yaml' could not be parsed: YAML anchors and aliases "
        "('&' / '*') are not allowed in a config (line 2); write the values out",
        files={"s.yaml": b"name: s\nbase: &b {body: toy}\nexperiments: [*b]\n"},
    ),
    Row(
        "config-directory",
        ["run", "--config", "other"],
        "argument --config: Config file 'other' is a directory, not a file.",
        files=OTHER,
    ),
    # budgets: the option the user passed is blamed
    Row(
        "iterations-below-default-eval-every",
        ["run", *TINY[:2], "--iterations", "50"],
        "argument --iterations: eval_every (default 100) must be <= --iterations (50); add "
        "--eval-every N with N <= 50.",
    ),
    Row(
        "eval-every-above-iterations",
        ["run", *TINY[:2], "--iterations", "50", "--eval-every", "60"],
        "argument --eval-every: The 'eval_every' parameter of ExperimentConfig must be at most "
        "n_iterations (50). Got 60 instead.",
    ),
    Row(
        "study-iterations-below-eval-every",
        ["study", "quick", "--iterations", "20"],
        "argument --iterations: eval_every (default 100) must be <= --iterations (20); add "
        "--eval-every N with N <= 20.",
    ),
    Row(
        "hand-against-a-preset-part",
        ["run", "--preset", "right-l_wrist-low__rgb", "--hand", "left"],
        "argument --hand: The 'part' parameter of ExperimentConfig cannot be 'l_wrist' with hand "
        "'left' (a hand cannot touch its own wrist); use part 'r_wrist' or the other hand.",
    ),
    Row(
        "trials-too-many",
        ["run", *TINY[:2], "--trials", "1000000000"],
        "argument --trials: The 'n_trials' parameter of ExperimentConfig must be an int in the "
        "range [1, 10000]. Got 1000000000 instead.",
    ),
    Row(
        "iterations-too-many",
        ["run", *TINY[:2], "--iterations", "1000000000000"],
        "argument --iterations/--budget: The 'n_iterations' parameter of ExperimentConfig must be "
        "an int in the range [1, 10000000]. Got 1000000000000 instead. A trial keeps about 120 bytes "
        "per iteration: 1000000000000 iterations would need 111,759 GiB per trial.",
    ),
    Row(
        "robot-alias-named",
        ["run", "--robot", "icub", "--strategy", "sac-her", "--trials", "1"],
        "argument --body/--robot: The 'body' parameter of ExperimentConfig must be 'nao' for the "
        "RL strategy 'sac-her' (its preset was set and measured on the Nao). Got 'icub' instead.",
    ),
    Row(
        "study-trials-too-many",
        ["study", "quick", "--trials", "1000000000"],
        "argument --trials: The 'n_trials' parameter of ExperimentConfig must be an int in the "
        "range [1, 10000]. Got 1000000000 instead.",
    ),
    # Dask
    Row(
        "scheduler-timeout-zero",
        ["run", *TINY, "--scheduler-timeout", "0"],
        f"argument --scheduler-timeout: The 'scheduler_timeout' parameter {TIMEOUT} 0.0 instead.",
    ),
    Row(
        "worker-timeout-nan",
        ["run", *TINY, "--worker-timeout", "nan"],
        f"argument --worker-timeout: The 'worker_timeout' parameter {TIMEOUT} nan instead.",
    ),
    Row(
        "scheduler-unreachable",
        ["run", *TINY, *DASK, "--out", "res"],
        CANNOT_REACH,
        service="refused",
    ),
    Row(
        "scheduler-unreachable-default-out",
        ["study", "quick", "--trials", "1", *DASK],
        CANNOT_REACH,
        service="refused",
    ),
    Row(
        "scheduler-silent",
        ["run", *TINY, *DASK, "--out", "res"],
        "{addr} accepts connections but did not answer as a Dask scheduler within 0.5 s "
        f"(--scheduler-timeout): {GIVE}",
        service="silent",
    ),
    Row(
        "scheduler-not-dask",
        ["run", *TINY, *DASK, "--out", "res"],
        f"{{addr}} is not a Dask scheduler (it answered in another protocol): {GIVE}",
        service="http",
    ),
]


def listing(root: Path) -> dict[str, tuple[bytes, int] | None]:
    """Every path under ``root``: a file's bytes and mtime, None for a directory."""
    return {
        str(p.relative_to(root)): (p.read_bytes(), p.stat().st_mtime_ns) if p.is_file() else None
        for p in sorted(root.rglob("*"))
    }


@contextlib.contextmanager
def service_at(kind: str | None) -> Iterator[str]:
    """The address of a loopback service of ``kind`` (see :class:`Row`)."""
    if kind in ("silent", "http"):
        with fake_service(kind) as address:
            yield address
    else:
        yield closed_port_address()


def run_cli(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    """``selftouch ARGV`` in this process: exit code, stdout, stderr."""
    code = cli.main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_one_error_line(err: str, command: str, message: str) -> None:
    """stderr ends with the one line ``selftouch COMMAND: error: MESSAGE``; no traceback."""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert [line for line in lines if ": error: " in line] == [lines[-1]]
    assert lines[-1] == f"selftouch {command}: error: {message}"


@pytest.mark.parametrize("row", [pytest.param(row, id=row.id, marks=row.marks) for row in ROWS])
def test_bad_input_is_one_error_line_and_changes_nothing(row, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for name, data in row.files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes(data)
    before = listing(tmp_path)
    with service_at(row.service) as address:
        argv = [a.replace("{addr}", address) for a in row.argv]
        start = time.monotonic()
        code, out, err = run_cli(capsys, argv)
        seconds = time.monotonic() - start
    message = row.message.replace("{tmp}", str(tmp_path.resolve())).replace("{addr}", address)
    assert code == row.code
    assert_one_error_line(err, argv[0], message)
    assert out == ""
    assert seconds < row.seconds
    assert listing(tmp_path) == before


def test_files_named_like_results_files_elsewhere_do_not_block_out(tmp_path, capsys):
    project = tmp_path / "project"  # e.g. a project with its own meta.json and study.json
    project.mkdir()
    (project / "meta.json").write_text("{}")
    (project / "study.json").write_text("[1, 2]")
    code, out, _ = run_cli(capsys, ["run", *TINY, "--trials", "1", "--out", str(project / "r")])
    assert code == 0 and out.strip() == str(project / "r")


def test_version(capsys):
    import selftouch

    with pytest.raises(SystemExit) as exit_:
        cli.build_parser().parse_args(["--version"])
    assert exit_.value.code == 0
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out == f"selftouch {selftouch.__version__}\n" * 2


# ------------------------------------------------------------------- failures during a run


def _fail_replace(monkeypatch, code: int, target: str) -> list[str]:
    """Make renaming a file into place fail with ``code`` for paths ending in ``target``."""
    real = os.replace
    failed: list[str] = []

    def replace(src, dst, *args, **kwargs):
        if str(dst).endswith(target):
            failed.append(str(dst))
            raise OSError(code, os.strerror(code), str(dst))
        return real(src, dst, *args, **kwargs)

    monkeypatch.setattr(os, "replace", replace)
    return failed


@pytest.mark.parametrize(
    ("code", "what", "fix"),
    [
        (errno.ENOSPC, "no space left on the device writing {path}", "free some space"),
        (errno.EACCES, "could not write {path} (Permission denied)", "fix that"),
    ],
)
def test_a_write_error_during_a_run_keeps_the_finished_trials(
    code, what, fix, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "res"
    argv = ["run", *TINY, "--strategy", "rgb", "--out", str(out)]
    path = str(out / "toy-low__rgb" / "trial-001" / "metrics.csv")
    with monkeypatch.context() as patch:
        failed = _fail_replace(patch, code, "trial-001/metrics.csv")
        exit_code, _, err = run_cli(capsys, argv)
    assert failed == [path] and exit_code == 1
    message = (
        f"{what.format(path=path)}. Finished trials are kept (1 of 2, in {out}): {fix} and run "
        f"the same command again to resume."
    )
    assert_one_error_line(err, "run", message)
    kept = out / "toy-low__rgb" / "trial-000"
    before = listing(kept)
    assert "meta.json" in before
    # the same command again resumes: trial 0 is not redone, trial 1 is written
    assert run_cli(capsys, argv)[0] == 0
    assert listing(kept) == before
    assert (out / "toy-low__rgb" / "trial-001" / "meta.json").is_file()


def test_a_full_disk_while_drawing_keeps_the_results(tmp_path, monkeypatch, capsys):
    import types

    def plot_results(path):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path / "figures" / "a.pdf"))

    fake = types.ModuleType("selftouch.plots")
    fake.plot_results = plot_results
    monkeypatch.setitem(sys.modules, "selftouch.plots", fake)
    out = tmp_path / "res"
    argv = ["run", *[a for a in TINY if a != "--no-plots"], "--trials", "1", "--out", str(out)]
    code, _, err = run_cli(capsys, argv)
    assert code == 1
    assert_one_error_line(
        err,
        "run",
        f"the figures could not be written (No space left on device: {out}/figures/a.pdf); the "
        f"results in {out} are complete: draw them later with `selftouch plot {out}`.",
    )


@pytest.fixture
def small_tmpfs(tmp_path: Path) -> Iterator[Callable[[str], None]]:
    """A 512 KiB tmpfs mounted at ``tmp_path / "disk"`` (root only); yields a resize function."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mount = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=512k", "tmpfs", str(disk)],
        capture_output=True,
        check=False,
    )
    if mount.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mount.stderr.decode().strip()}")

    def resize(size: str) -> None:
        subprocess.run(["mount", "-o", f"remount,size={size}", str(disk)], check=True)

    try:
        yield resize
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


@pytest.mark.slow
def test_a_full_disk_is_one_line_and_the_run_resumes(small_tmpfs, tmp_path, capsys):
    out = tmp_path / "disk" / "res"  # two trials of ~290 KB each: the second does not fit
    argv = ["run", "--body", "toy", "--strategy", "rgb", "--trials", "2", "--iterations", "6000"]
    argv += ["--eval-every", "3000", "--grid-size", "2", "--quiet", "--no-plots", "--out", str(out)]
    code, _, err = run_cli(capsys, argv)
    assert code == 1
    last = err.strip().splitlines()[-1]
    assert last.startswith("selftouch run: error: no space left on the device writing ")
    assert last.endswith(
        f". Finished trials are kept (1 of 2, in {out}): free some space and run the same "
        f"command again to resume."
    )
    assert "Traceback" not in err
    small_tmpfs("4m")
    assert run_cli(capsys, argv)[0] == 0
    assert len(list(out.glob("*/trial-*/meta.json"))) == 2


def test_all_dask_workers_lost_is_one_line_naming_the_scheduler(tmp_path, capsys):
    pytest.importorskip("distributed")
    with local_cluster(n_workers=0) as cluster:
        address = cluster.scheduler_address
        argv = ["run", *TINY, "--scheduler", address, "--worker-timeout", "0.5"]
        start = time.monotonic()
        code, _, err = run_cli(capsys, [*argv, "--out", str(tmp_path / "res")])
        assert time.monotonic() - start < 10.0
    assert code == 1
    assert_one_error_line(
        err,
        "run",
        f"Dask scheduler at {address}: no Dask worker connected for 0.5 s (--worker-timeout). "
        f"Finished trials are saved: start workers (`dask worker {address}`) and run the same "
        f"command again to resume.",
    )


# ------------------------------------------------------------------------------------ signals


@pytest.mark.parametrize(
    ("interrupt", "code", "first"),
    [
        ("sigint", 130, "Interrupted"),
        ("sigterm", 143, "Terminated (SIGTERM)"),
        ("sighup", 129, "Hung up (SIGHUP)"),
    ],
)
def test_an_interrupted_run_says_how_to_resume(
    interrupt, code, first, tmp_path, monkeypatch, capsys
):
    from selftouch.experiments import runner

    def run_study(*args, **kwargs):
        if interrupt == "sigint":
            raise KeyboardInterrupt
        number = signal.SIGTERM if interrupt == "sigterm" else signal.SIGHUP
        os.kill(os.getpid(), number)  # the handler main() installed raises here
        time.sleep(5)
        raise AssertionError(f"{interrupt} did not stop the run")

    monkeypatch.setattr(runner, "run_study", run_study)
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)
    out = tmp_path / "res"
    exit_code, _, err = run_cli(capsys, ["run", *TINY, "--out", str(out)])
    assert exit_code == code
    assert err.strip().splitlines()[-1] == (
        f"{first}: finished trials are saved in {out}; run the same command again to resume."
    )
    after = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGHUP)
    assert after == before  # main() restores the handlers


def _selftouch(*argv: str) -> subprocess.Popen[str]:
    """``selftouch ARGV`` in a new process, from this checkout's source."""
    import selftouch

    src = str(Path(selftouch.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    code = "import sys; from selftouch.cli import main; sys.exit(main())"
    return subprocess.Popen(
        [sys.executable, "-c", code, *argv],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(condition: Callable[[], bool], seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.slow
def test_sigterm_stops_a_run_like_ctrl_c_and_it_resumes(tmp_path):
    psutil = pytest.importorskip("psutil")
    out = tmp_path / "res"
    argv = ["run", "--body", "toy", "--strategy", "rgb", "--trials", "3", "--iterations"]
    argv += ["6000", "--eval-every", "6000", "--grid-size", "2", "--workers", "2"]
    argv += ["--quiet", "--no-plots", "--out", str(out)]
    process = _selftouch(*argv)
    try:
        assert _wait_for(lambda: any(out.glob("*/trial-*/meta.json")), 120), "no trial finished"
        children = psutil.Process(process.pid).children(recursive=True)
        finished = {p: p.read_bytes() for p in out.glob("*/trial-*/meta.json")}
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 143
    assert "Traceback" not in err and "leaked" not in err
    assert err.strip().splitlines()[-1] == (
        f"Terminated (SIGTERM): finished trials are saved in {out}; run the same command again "
        f"to resume."
    )
    assert _wait_for(lambda: not any(_alive(p) for p in children), 10), "orphan workers"
    rerun = _selftouch(*argv)
    stdout, err = rerun.communicate(timeout=120)
    assert rerun.returncode == 0, err
    assert stdout.strip() == str(out)
    assert len(list(out.glob("*/trial-*/meta.json"))) == 3
    assert all(path.read_bytes() == data for path, data in finished.items())  # not redone


def _alive(process: object) -> bool:
    import psutil

    try:
        return process.is_running() and process.status() != psutil.STATUS_ZOMBIE
    except psutil.Error:
        return False
