"""The lock of a results directory: one writer at a time."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

from selftouch.experiments.results import (
    LOCK_FILE,
    ResultsError,
    ResultsLockedError,
    atomic_write,
    read_bounded,
)

__all__ = ["results_lock"]


@contextlib.contextmanager
def results_lock(directory: str | Path) -> Iterator[None]:
    """Hold the results directory's lock; :class:`ResultsLockedError` if another process has it.

    The lock is an OS file lock (``filelock``), released by the kernel when its holder dies, so a
    lock left by a killed run is taken over at once. The holder's PID is kept beside it for the
    message.
    """
    from filelock import FileLock, Timeout

    directory = Path(directory)
    lock = FileLock(str(directory / LOCK_FILE), timeout=0)
    pid_file = directory / (LOCK_FILE + ".pid")
    try:
        lock.acquire()
    except Timeout:
        try:
            holder = read_bounded(pid_file, 64).decode("ascii").strip() or "?"
        except (ResultsError, UnicodeDecodeError):
            holder = "?"
        raise ResultsLockedError(
            f"results directory {directory} in use by PID {holder} (another selftouch run); "
            f"wait for it to finish or use another --out."
        ) from None
    try:
        atomic_write(pid_file, f"{os.getpid()}\n".encode())
        yield
    finally:
        with contextlib.suppress(OSError):
            pid_file.unlink()
        lock.release()
