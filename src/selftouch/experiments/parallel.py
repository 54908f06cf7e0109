"""Running trials in parallel: in-process, a local process pool, or a Dask distributed cluster.

Every backend runs the same pure function :func:`~selftouch.experiments.trial.run_trial` and yields
its result (a :class:`~selftouch.experiments.recording.TrialRecord`) to the caller, which writes the files.
Workers therefore need no shared file system, and the number of workers never changes a result.

- ``workers=1`` and no scheduler: trials run one after the other in this process.
- ``workers="auto"``: one worker per available core (at most one per trial; in this process when
  the trials are shorter in total than :data:`AUTO_MIN_ITERATIONS`, toy-body iterations counting
  :data:`TOY_WEIGHT`).
- ``workers=N``: a ``concurrent.futures.ProcessPoolExecutor`` of N processes (``spawn`` start
  method); iteration progress comes back through a ``multiprocessing`` queue, and a worker exits
  by itself when the main process dies (so ``kill -9`` leaves no orphan computing on). When the
  caller stops early (Ctrl-C, SIGTERM, an error while writing), the workers are terminated at
  once instead of finishing their trials.
- ``scheduler="tcp://host:port"`` (or a :class:`DaskScheduler` from :func:`connect`): the trials
  are submitted to that Dask scheduler (:mod:`selftouch.experiments.cluster`, whose names are
  re-exported here).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import queue as queue_module
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from selftouch.experiments.cluster import (
    DEFAULT_SCHEDULER_TIMEOUT,
    DEFAULT_WORKER_TIMEOUT,
    DaskMissingError,
    DaskScheduler,
    SchedulerError,
    check_timeout,
    connect,
    iter_dask,
    quiet_distributed,
)
from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.recording import TrialRecord
from selftouch.experiments.trial import run_trial
from selftouch.validation import ParameterError

__all__ = [
    "iter_trials",
    "connect",
    "DaskScheduler",
    "DaskMissingError",
    "SchedulerError",
    "check_workers",
    "available_cores",
    "resolve_workers",
    "AUTO_MIN_ITERATIONS",
    "check_timeout",
    "quiet_distributed",
    "DEFAULT_SCHEDULER_TIMEOUT",
    "DEFAULT_WORKER_TIMEOUT",
]

Task = tuple[ExperimentConfig, int]


#: ``workers="auto"`` runs trials of fewer iterations than this (in total) in this process: a new
#: worker (a fresh interpreter importing MuJoCo, SciPy and cma) costs about 2 s, the time of about
#: a thousand physical movements.
AUTO_MIN_ITERATIONS = 2000
#: What an iteration of the toy body counts towards :data:`AUTO_MIN_ITERATIONS` (it is that much
#: cheaper than a Nao movement).
TOY_WEIGHT = 0.05


def check_workers(workers: Any) -> int | str:
    """Return ``workers`` if it is ``"auto"`` or an int >= 1, else raise :class:`ParameterError`."""
    if workers == "auto":
        return "auto"
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(
            f"The 'workers' parameter must be 'auto' or an int in the range [1, inf). "
            f"Got {workers!r} instead."
        )
    return workers


def resolve_workers(workers: int | str, tasks: Sequence[Task]) -> int:
    """The local worker count for ``tasks``: ``workers`` itself, or for ``"auto"`` one per available
    core (at most one per trial), and 1 when the trials are too short to pay for starting workers."""
    check_workers(workers)
    if workers != "auto":
        return int(workers)
    work = sum(
        config.n_iterations * (TOY_WEIGHT if config.body == "toy" else 1) for config, _ in tasks
    )
    if work < AUTO_MIN_ITERATIONS:
        return 1
    return max(1, min(available_cores(), len(tasks)))


def available_cores() -> int:
    """How many cores this process may run on (its CPU affinity where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def iter_trials(
    tasks: Sequence[Task],
    *,
    workers: int | str = 1,
    scheduler: str | DaskScheduler | None = None,
    on_progress: Callable[[int], None] | None = None,
    scheduler_timeout: float = DEFAULT_SCHEDULER_TIMEOUT,
    worker_timeout: float = DEFAULT_WORKER_TIMEOUT,
) -> Iterator[TrialRecord]:
    """Run ``(config, trial)`` tasks; yield each result as it finishes (order not guaranteed).

    ``scheduler`` is a Dask address (connected here, within ``scheduler_timeout`` seconds, and
    closed at the end) or a :class:`DaskScheduler` from :func:`connect` (left open).
    ``workers="auto"``: see :func:`resolve_workers`.
    """
    workers = resolve_workers(workers, tasks)
    if not tasks:
        return
    if isinstance(scheduler, str):
        with connect(scheduler, scheduler_timeout, worker_timeout=worker_timeout) as connected:
            yield from iter_dask(tasks, connected)
    elif scheduler is not None:
        yield from iter_dask(tasks, scheduler)
    elif workers == 1:
        for config, trial in tasks:
            yield run_trial(config, trial, progress=on_progress)
    else:
        yield from _iter_pool(tasks, workers, on_progress)


# ------------------------------------------------------------------------ local process pool

_WORKER_QUEUE: Any = None


def _init_worker(progress_queue: Any, parent_pid: int) -> None:
    """Pool worker initializer: keep the progress queue; exit when the parent process dies."""
    global _WORKER_QUEUE
    _WORKER_QUEUE = progress_queue
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True).start()


def _watch_parent(parent_pid: int) -> None:
    """Exit this worker as soon as its parent is gone (e.g. killed with kill -9)."""
    while True:
        time.sleep(0.5)
        if os.getppid() != parent_pid:
            os._exit(1)


def _run_in_worker(config: ExperimentConfig, trial: int) -> TrialRecord:
    """Pool worker entry point: run a trial, reporting iterations to the progress queue."""
    put = None if _WORKER_QUEUE is None else _WORKER_QUEUE.put
    return run_trial(config, trial, progress=put)


def _iter_pool(
    tasks: Sequence[Task], workers: int, on_progress: Callable[[int], None] | None
) -> Iterator[TrialRecord]:
    """Run tasks on a local process pool; terminate the workers if the caller stops early."""
    context = multiprocessing.get_context("spawn")
    progress_queue = context.Queue() if on_progress is not None else None
    executor = cf.ProcessPoolExecutor(
        max_workers=min(workers, len(tasks)),
        mp_context=context,
        initializer=_init_worker,
        initargs=(progress_queue, os.getpid()),
    )
    finished_normally = False
    try:
        pending = {executor.submit(_run_in_worker, config, trial) for config, trial in tasks}
        while pending:
            finished, pending = cf.wait(pending, timeout=0.25, return_when=cf.FIRST_COMPLETED)
            _drain(progress_queue, on_progress)
            for future in finished:
                yield future.result()
        _drain(progress_queue, on_progress)
        finished_normally = True
    finally:
        if finished_normally:
            executor.shutdown(wait=True)
        else:  # interrupted, or the consumer failed: do not wait for the running trials
            _terminate(executor)
        if progress_queue is not None:
            progress_queue.close()
            progress_queue.join_thread()


def _terminate(executor: cf.ProcessPoolExecutor) -> None:
    """Cancel the queued trials and end the worker processes now (no orphans, no waiting)."""
    processes = list(getattr(executor, "_processes", {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():
            process.kill()
            process.join(timeout=5)


def _drain(progress_queue: Any, on_progress: Callable[[int], None] | None) -> None:
    """Forward every queued progress increment to ``on_progress``."""
    if progress_queue is None or on_progress is None:
        return
    while True:
        try:
            on_progress(progress_queue.get_nowait())
        except queue_module.Empty:
            return
