"""The execution side of ``selftouch run`` / ``study``: where and how to run, and every failure.

Before anything is written, the options are checked (``--workers``, the timeouts, ``--scheduler``),
the results directory (``--out``: not a file, not an empty string, not inside another results
tree, not a non-empty directory of something else, writable) and the Dask scheduler
(:func:`~selftouch.experiments.parallel.connect`), so a bad input leaves no file behind. During
the run, a full disk or another write error, lost Dask workers or scheduler, Ctrl-C, SIGTERM and
SIGHUP each end it with one line saying what was kept and how to resume.

Exit codes: 0 done; 2 a bad option, results directory or scheduler (nothing was written); 1 the
run failed on the way (finished trials are kept); 130 Ctrl-C; 143 SIGTERM; 129 SIGHUP.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import re
import signal
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "add_execution_options",
    "execute",
    "sigterm_as_interrupt",
    "Terminated",
    "HungUp",
    "strict_int",
    "strict_float",
]

_INT_RE = re.compile(r"[+-]?[0-9]+")
#: The longest file-name component most file systems take (bytes).
NAME_MAX = 255


def strict_int(text: str) -> int:
    """An integer option: decimal digits only (``int()`` would take ``1_0`` as 10)."""
    if not _INT_RE.fullmatch(text.strip()):
        raise argparse.ArgumentTypeError(f"expected an integer like 10; got {text!r}")
    return int(text)


def strict_float(text: str) -> float:
    """A number option: what ``float()`` reads, but no ``_`` (``float("1_0")`` is 10); nan and
    inf pass here, so that the option's range check names them."""
    try:
        if "_" in text:
            raise ValueError(text)
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number like 0.05; got {text!r}") from None


def add_execution_options(parser: argparse.ArgumentParser) -> None:
    """Options of how and where trials run and where results go."""
    from selftouch.cli.spec import load_table

    table = load_table()
    scheduler_timeout, worker_timeout = table["scheduler_timeout"], table["worker_timeout"]
    group = parser.add_argument_group("execution")
    group.add_argument(
        "--workers",
        type=_workers,
        default="auto",
        metavar="N|auto",
        help="local worker processes running trials in parallel (default: auto, one per "
        "available core; trials too short to pay for starting workers run in this process)",
    )
    group.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help='run the trials on this Dask scheduler instead (needs pip install "selftouch[dask]")',
    )
    group.add_argument(
        "--scheduler-timeout",
        type=strict_float,
        default=scheduler_timeout,
        metavar="S",
        help=f"seconds to wait for the Dask scheduler to answer (default: {scheduler_timeout:g})",
    )
    group.add_argument(
        "--worker-timeout",
        type=strict_float,
        default=worker_timeout,
        metavar="S",
        help=f"stop when the Dask scheduler has had no worker for S seconds (default: "
        f"{worker_timeout:g})",
    )
    group.add_argument(
        "--out",
        type=_out_dir,
        metavar="DIR",
        help="results directory (default: results/<name>-<hash8>); an existing one is resumed",
    )
    group.add_argument(
        "--no-plots", action="store_true", help="do not draw the figures when the runs finish"
    )
    group.add_argument("--quiet", action="store_true", help="no progress bars")


def _workers(text: str) -> int | str:
    """``--workers``: ``auto`` or an integer (its range is checked with the other options)."""
    if text.strip().lower() == "auto":
        return "auto"
    if _INT_RE.fullmatch(text.strip()):  # decimal digits only, as strict_int
        return int(text)
    raise argparse.ArgumentTypeError(
        f"The 'workers' parameter must be 'auto' or an int in the range [1, inf). "
        f"Got {text!r} instead."
    )


def _out_dir(text: str) -> Path:
    """``--out``: a directory path; the empty string is refused (it would mean the current one)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(
            "must be a directory path; got an empty string (use --out . for the current directory)"
        )
    for part in Path(text).parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise argparse.ArgumentTypeError(
                f"the path component {part[:20]!r}... has {len(os.fsencode(part))} bytes; a file "
                f"name may have at most {NAME_MAX}"
            )
    return Path(text)


def _check_options(args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
    """Exit with an argparse error naming the option for bad workers, timeouts or scheduler."""
    from selftouch.experiments.parallel import check_timeout, check_workers
    from selftouch.validation import ParameterError

    for option, check in (
        ("--workers", lambda: check_workers(args.workers)),
        ("--scheduler-timeout", lambda: check_timeout("scheduler_timeout", args.scheduler_timeout)),
        ("--worker-timeout", lambda: check_timeout("worker_timeout", args.worker_timeout)),
    ):
        try:
            check()
        except ParameterError as error:
            parser.error(f"argument {option}: {error}")
    if args.scheduler is not None and not str(args.scheduler).startswith(
        ("tcp://", "tls://", "ucx://", "inproc://", "ws://", "wss://")
    ):
        parser.error(
            f"argument --scheduler: must be a Dask scheduler address like tcp://host:8786. "
            f"Got {args.scheduler!r} instead."
        )


def execute(args: argparse.Namespace, parser: argparse.ArgumentParser, study: Any) -> int:
    """Check where and how to run, run the study, draw the figures, print the results directory."""
    from selftouch.experiments.parallel import DaskMissingError, SchedulerError, connect
    from selftouch.experiments.results import ResultsError
    from selftouch.experiments.runner import run_study
    from selftouch.experiments.storage import default_results_dir
    from selftouch.rl import RLMissingError
    from selftouch.robot.icub import IcubModelsMissing, icub_models_version
    from selftouch.validation import ParameterError

    try:  # the iCub's extra, before anything is written (one line, exit 2)
        if any(e.body == "icub" for e in study.experiments):
            icub_models_version()
    except IcubModelsMissing as error:
        parser.exit(2, f"{parser.prog}: error: {error}\n")
    _check_options(args, parser)
    out = Path(args.out) if args.out is not None else default_results_dir(study)
    problem = _out_problem(out) or _foreign_problem(out, study)
    if problem is not None:
        where = "argument --out" if args.out is not None else "the default results directory"
        parser.error(f"{where}: {problem}")
    scheduler = None
    try:
        if args.scheduler is not None:  # before anything is written: a bad address leaves nothing
            scheduler = connect(
                args.scheduler, args.scheduler_timeout, worker_timeout=args.worker_timeout
            )
        try:
            run_study(
                study,
                out,
                workers=args.workers,
                scheduler=scheduler,
                progress=not args.quiet,
                force_new=getattr(args, "force_new", False),
                allow_version_mix=getattr(args, "allow_version_mix", False),
            )
        finally:
            if scheduler is not None:
                scheduler.close()
    except (
        ResultsError,
        DaskMissingError,
        RLMissingError,
        IcubModelsMissing,
        ParameterError,
    ) as error:
        parser.exit(2, f"{parser.prog}: error: {error}\n")
    except SchedulerError as error:
        code = 2 if scheduler is None else 1
        parser.exit(code, f"{parser.prog}: error: {error}\n")
    except OSError as error:
        parser.exit(1, f"{parser.prog}: error: {_write_failure(error, study, out)}\n")
    except KeyboardInterrupt as interrupt:
        print(
            f"\n{interrupt.label if isinstance(interrupt, Terminated) else 'Interrupted'}: "
            f"finished trials are saved in {out}; run the same command again to resume.",
            file=sys.stderr,
        )
        return interrupt.code if isinstance(interrupt, Terminated) else 130
    if not args.no_plots:
        try:
            _plot(out)
        except OSError as error:
            reason = error.strerror or str(error)
            parser.exit(
                1,
                f"{parser.prog}: error: the figures could not be written ({reason}: "
                f"{error.filename or out}); the results in {out} are complete: draw them later "
                f"with `selftouch plot {out}`.\n",
            )
    print(Path(out).resolve())
    return 0


def _out_problem(out: Path) -> str | None:
    """Why ``out`` cannot be a results directory (None when it can); creates nothing."""
    if out.exists() and not out.is_dir():
        return f"{str(out)!r} is a file, not a directory: give a new or a results directory."
    resolved = out.resolve()
    if _results_kind(out) == "experiment directory":
        return (
            f"{str(out)!r} is an experiment directory of the results directory "
            f"{str(resolved.parent)!r}: give that one to resume it, or another directory."
        )
    for parent in resolved.parents:
        kind = _results_kind(parent)
        if kind is not None:
            roots = [
                p for p in (parent, *parent.parents) if _results_kind(p) == "results directory"
            ]
            root = roots[-1] if roots else parent
            of_root = "" if root == parent else f" of the results directory {str(root)!r}"
            return (
                f"{str(out)!r} is inside the {kind} {str(parent)!r}{of_root}: give a directory "
                f"outside that results tree."
            )
    existing = resolved
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        return f"cannot create {str(out)!r}: {str(existing)!r} is a file."
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".selftouch-check-", dir=existing))
    except OSError as error:
        return (
            f"cannot write in {str(existing)!r} ({error.strerror or error}): give a writable "
            f"directory."
        )
    return None


def _foreign_problem(out: Path, study: Any) -> str | None:
    """Why ``out`` is a non-empty directory of something else (None when it is new, empty, a
    results directory, or holds only what a run of ``study`` writes, e.g. after a kill)."""
    from selftouch.experiments.results import STUDY_FILE
    from selftouch.experiments.storage import only_ours

    if not out.is_dir() or os.path.lexists(out / STUDY_FILE) or only_ours(out, study):
        return None
    names = sorted(p.name for p in out.iterdir())
    shown = ", ".join(repr(n) for n in names[:3]) + (", ..." if len(names) > 3 else "")
    return (
        f"{str(out)!r} is a non-empty directory that is not a selftouch results directory (it "
        f"holds {shown}); give a new or empty directory, or a results directory to resume."
    )


def _results_kind(directory: Path) -> str | None:
    """Which directory of a selftouch results tree ``directory`` is, by the files it holds."""
    from selftouch.experiments.results import (
        EXPERIMENT_FILE,
        STUDY_FILE,
        TRIAL_FILES,
        ResultsError,
        read_json,
        trial_index,
    )

    if trial_index(directory) is not None and (directory / TRIAL_FILES["meta"]).is_file():
        return "trial directory"
    for name, kind in (
        (EXPERIMENT_FILE, "experiment directory"),
        (STUDY_FILE, "results directory"),
    ):
        try:  # bounded, regular files only: a FIFO or /dev/zero there never hangs this check
            data = read_json(directory / name)
        except (OSError, ResultsError):
            continue
        if isinstance(data, dict) and "hash" in data:  # as the runner writes them
            return kind
    return None


def _write_failure(error: OSError, study: Any, out: Path) -> str:
    """One line for an OSError during a run: what failed, where, and what was kept."""
    path = error.filename or out
    if error.errno == errno.ENOSPC:
        what = f"no space left on the device writing {path}"
        fix = "free some space"
    else:
        what = f"could not write {path} ({error.strerror or error})"
        fix = "fix that"
    return (
        f"{what}. Finished trials are kept ({_finished(study, out)} of {study.n_trials}, in "
        f"{out}): {fix} and run the same command again to resume."
    )


def _finished(study: Any, out: Path) -> int:
    """How many trials of ``study`` are complete (every file with its checksum) in ``out``."""
    from selftouch.experiments.storage import study_trials

    try:
        return sum(state.check.complete for state in study_trials(study, out))
    except OSError:
        return 0


def _plot(out: Path) -> None:
    """Draw every figure of a results directory."""
    from selftouch.plots import plot_results

    plot_results(out)


class Terminated(KeyboardInterrupt):
    """Raised in the main thread by SIGTERM, so that a run stops as on Ctrl-C (and resumes)."""

    #: How the message names the signal, and the exit status (128 + its number).
    label = "Terminated (SIGTERM)"
    code = 143


class HungUp(Terminated):
    """Raised in the main thread by SIGHUP (the terminal closed): stops a run like SIGTERM."""

    label = "Hung up (SIGHUP)"
    code = 129


def _on_sigterm(signum: int, frame: Any) -> None:
    """SIGTERM / SIGHUP handler: stop like Ctrl-C; a second one ends the process at once."""
    signal.signal(signum, signal.SIG_DFL)
    raise HungUp() if signum == getattr(signal, "SIGHUP", None) else Terminated()


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """While inside, SIGTERM raises :class:`Terminated` and SIGHUP :class:`HungUp` (both
    KeyboardInterrupts) in the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    signals = [signal.SIGTERM]
    if hasattr(signal, "SIGHUP"):
        signals.append(signal.SIGHUP)
    previous = {signum: signal.signal(signum, _on_sigterm) for signum in signals}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
