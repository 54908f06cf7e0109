"""Running trials on a Dask distributed cluster (``pip install "selftouch[dask]"``).

``scheduler="tcp://host:port"`` (or a :class:`DaskScheduler` from :func:`connect`): the trials are
submitted to that Dask scheduler; every Dask worker must be able to import ``selftouch``.
:func:`connect` asks the address who it is before anything else, so a wrong address fails within
``timeout`` seconds with a :class:`SchedulerError`, and a run whose scheduler has had no worker for
``worker_timeout`` seconds stops with one. Every worker runs the same pure function
:func:`~selftouch.experiments.trial.run_trial` as the local backends
(:mod:`selftouch.experiments.parallel`).
"""

from __future__ import annotations

import asyncio
import concurrent.futures as cf
import math
import queue as queue_module
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.recording import TrialRecord
from selftouch.experiments.trial import run_trial
from selftouch.validation import ParameterError

__all__ = [
    "connect",
    "iter_dask",
    "DaskScheduler",
    "DaskMissingError",
    "SchedulerError",
    "check_timeout",
    "quiet_distributed",
    "DEFAULT_SCHEDULER_TIMEOUT",
    "DEFAULT_WORKER_TIMEOUT",
]

Task = tuple[ExperimentConfig, int]

#: Seconds to wait for a Dask scheduler to accept the connection and say it is one.
DEFAULT_SCHEDULER_TIMEOUT = 10.0
#: Seconds a run waits while its Dask scheduler has no worker before giving up.
DEFAULT_WORKER_TIMEOUT = 60.0


class DaskMissingError(ImportError):
    """Dask distributed is needed for ``--scheduler`` but is not installed."""


class SchedulerError(ConnectionError):
    """The Dask scheduler cannot be reached, is not a Dask scheduler, or has no workers left."""


def check_timeout(name: str, value: Any) -> float:
    """Return ``value`` as a float if it is a finite number of seconds > 0, else raise."""
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value <= 0:
        raise ParameterError(
            f"The {name!r} parameter must be a float in the range (0.0, inf) (seconds). "
            f"Got {value!r} instead."
        )
    return float(value)


def _import_distributed() -> Any:
    """Import ``dask.distributed``, or raise :class:`DaskMissingError` saying how to install it."""
    try:
        import distributed
    except ModuleNotFoundError as error:
        if error.name not in ("distributed", "dask"):
            raise
        raise DaskMissingError(
            "Running on a Dask scheduler (--scheduler) needs Dask distributed, which is not "
            'installed. Install it with: pip install "selftouch[dask]"'
        ) from None
    return distributed


@dataclass(frozen=True, eq=False)
class DaskScheduler:
    """A connected Dask scheduler, from :func:`connect`; pass it to :func:`iter_trials`.

    Args:
        address: the scheduler's address, e.g. ``tcp://10.0.0.1:8786``.
        client: the ``distributed.Client`` connected to it.
        worker_timeout: seconds a run waits while the scheduler has no worker before it stops.
    """

    address: str
    client: Any
    worker_timeout: float = DEFAULT_WORKER_TIMEOUT

    def close(self) -> None:
        """Close the client (the scheduler and its workers keep running)."""
        self.client.close()

    def __enter__(self) -> DaskScheduler:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def connect(
    address: str,
    timeout: float = DEFAULT_SCHEDULER_TIMEOUT,
    *,
    worker_timeout: float = DEFAULT_WORKER_TIMEOUT,
) -> DaskScheduler:
    """Connect to the Dask scheduler at ``address`` within ``timeout`` s, or raise one clear error.

    The port is tried first (a refused connection is retried until the deadline, as a scheduler
    may be starting), then the address is asked who it is over Dask's own protocol, with a hard
    deadline: a closed port, a silent listener, another kind of service or a Dask worker's address
    each raise :class:`SchedulerError` instead of hanging (Dask's own handshake has no deadline).

    Raises:
        DaskMissingError: ``distributed`` is not installed.
        SchedulerError: no Dask scheduler answered at ``address`` within ``timeout`` s.
        ParameterError: ``timeout`` or ``worker_timeout`` is not a positive number.
    """
    timeout = check_timeout("scheduler_timeout", timeout)
    worker_timeout = check_timeout("worker_timeout", worker_timeout)
    distributed = _import_distributed()
    deadline = time.monotonic() + timeout
    reason = _wait_for_port(address, deadline)
    if reason is not None:
        within = "" if reason.startswith("unknown host") else f" within {timeout:g} s"
        raise SchedulerError(
            f"Could not connect to the Dask scheduler at {address}{within} "
            f"({reason}). Check the address (start one with `dask scheduler` and workers with "
            f"`dask worker {address}`), or raise --scheduler-timeout."
        )
    identity = _identify(address, _left(deadline, timeout), timeout)
    kind = identity.get("type") if isinstance(identity, dict) else None
    if kind != "Scheduler":
        what = (
            f"is a Dask {kind}, not a Dask scheduler"
            if isinstance(kind, str) and kind
            else "is not a Dask scheduler (it answered in another protocol)"
        )
        raise SchedulerError(f"{address} {what}: {_GIVE}")
    try:
        client = distributed.Client(address, timeout=_left(deadline, timeout), set_as_default=False)
    except (OSError, TimeoutError) as error:
        raise SchedulerError(
            f"Could not connect to the Dask scheduler at {address} within {timeout:g} s: "
            f"{_reason(error)}."
        ) from None
    quiet_distributed()  # after Client(): it (re)configures distributed's loggers
    return DaskScheduler(address=address, client=client, worker_timeout=worker_timeout)


_GIVE = "give the address `dask scheduler` prints (default port 8786)."


def _left(deadline: float, timeout: float) -> float:
    """Seconds left before ``deadline``, at least a little (for a port that opened just now)."""
    return max(deadline - time.monotonic(), min(1.0, timeout))


def _wait_for_port(address: str, deadline: float) -> str | None:
    """None once a TCP connection to ``address`` is accepted, else why not (by ``deadline``)."""
    import socket
    from urllib.parse import urlsplit

    try:
        parts = urlsplit(address)
        host, port = parts.hostname, parts.port
    except ValueError as error:
        return str(error)
    if parts.scheme not in ("tcp", "tls", "ws", "wss") or host is None or port is None:
        return None  # not a TCP address (inproc://, ucx://): let Dask try it
    reason = "no answer"
    while (left := deadline - time.monotonic()) > 0:
        try:
            with socket.create_connection((host, port), timeout=left):
                return None
        except ConnectionRefusedError:
            reason = "connection refused"
        except TimeoutError:
            return "no answer"
        except socket.gaierror as error:
            return f"unknown host {host!r}: {error.strerror}"
        except OSError as error:
            reason = error.strerror or str(error)
        time.sleep(min(0.2, max(deadline - time.monotonic(), 0.0)))
    return reason


def _identify(address: str, budget: float, timeout: float) -> Any:
    """The ``identity`` answer of the Dask server at ``address``, in at most ``budget`` s."""

    async def ask() -> Any:
        from distributed.comm import connect as open_comm

        comm = await open_comm(address, timeout=budget)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    def run() -> Any:
        return asyncio.run(asyncio.wait_for(ask(), budget))

    try:
        try:
            asyncio.get_running_loop()
        except RuntimeError:  # the usual case: no event loop in this thread
            return run()
        with cf.ThreadPoolExecutor(1) as pool:  # e.g. in Jupyter, whose loop is running
            return pool.submit(run).result()
    except TimeoutError:
        raise SchedulerError(
            f"{address} accepts connections but did not answer as a Dask scheduler within "
            f"{timeout:g} s (--scheduler-timeout): {_GIVE}"
        ) from None
    except MemoryError:  # another protocol: its first bytes read as an absurd Dask frame size
        raise SchedulerError(
            f"{address} is not a Dask scheduler (it answered in another protocol): {_GIVE}"
        ) from None
    except Exception as error:  # whatever the other end sent could not be read as Dask's
        if "closed" in type(error).__name__.lower():
            raise SchedulerError(
                f"{address} closed the connection without answering as a Dask scheduler: {_GIVE}"
            ) from None
        raise SchedulerError(
            f"Could not talk to a Dask scheduler at {address}: {_reason(error)}."
        ) from None


def _reason(error: BaseException) -> str:
    """The innermost cause of a connection error in a few words."""
    while error.__cause__ is not None:
        error = error.__cause__
    if isinstance(error, ConnectionRefusedError):
        return "connection refused"
    return str(error).split(": ")[-1].strip() or type(error).__name__


def iter_dask(tasks: Sequence[Task], scheduler: DaskScheduler) -> Iterator[TrialRecord]:
    """Run tasks on a connected Dask scheduler; stop when it has had no worker for too long."""
    client = scheduler.client
    futures = [client.submit(run_trial, config, trial, pure=False) for config, trial in tasks]
    which = {future.key: task for future, task in zip(futures, tasks, strict=True)}
    finished: queue_module.Queue[Any] = queue_module.Queue()
    for future in futures:
        future.add_done_callback(finished.put)
    pending = {future.key: future for future in futures}
    poll = min(1.0, scheduler.worker_timeout / 4)
    healthy_at = checked_at = time.monotonic()
    try:
        while pending:
            try:
                future = finished.get(timeout=poll)
            except queue_module.Empty:
                future = None
            if future is not None and pending.pop(future.key, None) is not None:
                yield _dask_result(future, scheduler, which[future.key])
            if not pending or time.monotonic() - checked_at < poll:
                continue
            checked_at = time.monotonic()
            if client.status in ("closing", "closed", "failed"):
                raise _scheduler_gone(scheduler)
            if client.status == "running" and _n_workers(client) > 0:
                healthy_at = time.monotonic()
            elif time.monotonic() - healthy_at > scheduler.worker_timeout:
                if client.status != "running":  # reconnecting all this time: the scheduler died
                    raise _scheduler_gone(scheduler)
                raise _lost(
                    scheduler,
                    f"no Dask worker connected for {scheduler.worker_timeout:g} s "
                    f"(--worker-timeout)",
                )
    finally:
        if pending and client.status == "running":
            client.cancel(list(pending.values()))


def _dask_result(future: Any, scheduler: DaskScheduler, task: Task) -> TrialRecord:
    """The trial result of a finished Dask future, or a :class:`SchedulerError`."""
    config, trial = task
    try:
        result: TrialRecord = future.result()
        return result
    except cf.CancelledError:
        raise _lost(scheduler, f"trial {trial} of {config.name} was cancelled") from None
    except Exception as error:
        if type(error).__name__ == "KilledWorker":
            raise _lost(
                scheduler,
                f"Dask workers running trial {trial} of {config.name} died repeatedly "
                f"(KilledWorker; out of memory?)",
            ) from None
        raise


def _n_workers(client: Any) -> int:
    """How many workers the scheduler has now (0 if it does not answer)."""
    try:
        return len(client.nthreads())
    except (OSError, TimeoutError, cf.CancelledError):
        return 0


def _scheduler_gone(scheduler: DaskScheduler) -> SchedulerError:
    """The one-line error of a run whose scheduler stopped answering."""
    return SchedulerError(
        f"the Dask scheduler at {scheduler.address} stopped answering. Finished trials are "
        f"saved: start a scheduler and its workers again (`dask scheduler`, `dask worker "
        f"ADDRESS`) and run the same command with --scheduler ADDRESS to resume."
    )


def quiet_distributed() -> None:
    """Silence the loggers of Dask distributed (and tornado, asyncio under it): a lost scheduler
    or worker is reported by selftouch in one line, not by dozens of lines of tracebacks."""
    import logging

    names = ["distributed", "tornado", "asyncio"]
    names += [
        n
        for n in logging.root.manager.loggerDict
        if n.startswith(("distributed.", "tornado.", "asyncio."))
    ]
    for name in names:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _lost(scheduler: DaskScheduler, what: str) -> SchedulerError:
    """The error of a run that cannot go on on its scheduler."""
    return SchedulerError(
        f"Dask scheduler at {scheduler.address}: {what}. Finished trials are saved: start "
        f"workers (`dask worker {scheduler.address}`) and run the same command again to resume."
    )
