"""Backends of iter_trials: a bad Dask address fails fast and clearly; stopping kills workers."""

from __future__ import annotations

import re
import time

import psutil
import pytest
from dask_helpers import closed_port_address, fake_service, local_cluster
from exp_helpers import tiny

from selftouch.experiments import parallel
from selftouch.experiments.parallel import SchedulerError, check_timeout, connect, iter_trials
from selftouch.validation import ParameterError

pytest.importorskip("distributed")

GIVE = "give the address `dask scheduler` prints (default port 8786)."


@pytest.mark.parametrize("value", [0, -1.0, float("nan"), float("inf"), "10", True, None])
def test_timeouts_must_be_positive_seconds(value):
    message = (
        "The 'scheduler_timeout' parameter must be a float in the range (0.0, inf) (seconds). "
        f"Got {value!r} instead."
    )
    with pytest.raises(ParameterError, match=re.escape(message)):
        check_timeout("scheduler_timeout", value)
    with pytest.raises(ParameterError, match="'worker_timeout' parameter"):
        connect("tcp://127.0.0.1:1", 1.0, worker_timeout=value)


@pytest.mark.parametrize(
    ("behaviour", "message"),
    [
        ("silent", "{a} accepts connections but did not answer as a Dask scheduler within 0.5 s"),
        ("close", "{a} closed the connection without answering as a Dask scheduler: " + GIVE),
        ("http", "{a} is not a Dask scheduler (it answered in another protocol): " + GIVE),
        ("echo", "{a} is not a Dask scheduler (it answered in another protocol): " + GIVE),
    ],
)
def test_a_service_that_is_not_dask_is_a_clear_error_within_the_timeout(behaviour, message):
    with fake_service(behaviour) as address:
        start = time.monotonic()
        with pytest.raises(SchedulerError, match=re.escape(message.format(a=address))):
            connect(address, 0.5)
        assert time.monotonic() - start < 2.0


def test_nothing_listening_is_refused_within_the_timeout():
    address = closed_port_address()
    start = time.monotonic()
    message = (
        f"Could not connect to the Dask scheduler at {address} within 0.5 s (connection "
        f"refused). Check the address (start one with `dask scheduler` and workers with "
        f"`dask worker {address}`), or raise --scheduler-timeout."
    )
    with pytest.raises(SchedulerError, match=re.escape(message)):
        connect(address, 0.5)
    assert 0.4 < time.monotonic() - start < 2.0  # refused is retried until the deadline


def test_an_unknown_host_fails_at_once():
    with pytest.raises(SchedulerError, match=re.escape("(unknown host 'nohost.invalid'")):
        connect("tcp://nohost.invalid:8786", 5.0)


def test_a_worker_address_is_not_the_scheduler_and_a_scheduler_connects():
    with local_cluster(n_workers=1) as cluster:
        worker = next(iter(cluster.workers.values())).address
        with pytest.raises(
            SchedulerError, match=re.escape(f"{worker} is a Dask Worker, not a Dask scheduler")
        ):
            connect(worker, 2.0)
        with connect(cluster.scheduler_address, 2.0) as scheduler:
            results = list(iter_trials([(tiny(n_trials=1), 0)], scheduler=scheduler))
            assert [r.trial for r in results] == [0]
            assert scheduler.client.status == "running"  # a given client is left open


def test_a_scheduler_without_workers_stops_after_the_worker_timeout():
    config = tiny(n_trials=2)
    with local_cluster(n_workers=0) as cluster:
        address = cluster.scheduler_address
        start = time.monotonic()
        message = (
            f"Dask scheduler at {address}: no Dask worker connected for 0.5 s (--worker-timeout). "
            f"Finished trials are saved: start workers (`dask worker {address}`) and run the same "
            f"command again to resume."
        )
        with pytest.raises(SchedulerError, match=re.escape(message)):
            list(iter_trials([(config, 0), (config, 1)], scheduler=address, worker_timeout=0.5))
        assert time.monotonic() - start < 5.0


@pytest.mark.slow
def test_workers_lost_during_a_run_stop_it_after_the_worker_timeout():
    config = tiny(n_trials=3, n_iterations=4000, eval_every=2000, grid_size=2)
    got = []
    with local_cluster(n_workers=1) as cluster:
        with connect(cluster.scheduler_address, 2.0, worker_timeout=0.5) as scheduler:
            with pytest.raises(SchedulerError, match="no Dask worker connected for 0.5 s"):
                for result in iter_trials([(config, i) for i in range(3)], scheduler=scheduler):
                    got.append(result.trial)
                    cluster.scale(0)  # every worker leaves after the first result
    assert 1 <= len(got) < 3


@pytest.mark.slow
def test_stopping_a_pool_run_terminates_its_workers_at_once():
    config = tiny(n_trials=2, n_iterations=10**6, eval_every=10**6, grid_size=2)  # ~a minute

    def interrupt(_: int) -> None:
        raise KeyboardInterrupt

    me = psutil.Process()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        list(iter_trials([(config, 0), (config, 1)], workers=2, on_progress=interrupt))
    assert time.monotonic() - start < 30.0
    workers = [p for p in me.children() if "spawn_main" in " ".join(_cmdline(p))]
    assert workers == []


def _cmdline(process: psutil.Process) -> list[str]:
    try:
        return process.cmdline()
    except psutil.Error:
        return []


def test_iter_trials_connects_a_string_address_with_its_timeout():
    start = time.monotonic()
    with pytest.raises(SchedulerError, match="within 0.3 s"):
        list(
            iter_trials(
                [(tiny(n_trials=1), 0)], scheduler=closed_port_address(), scheduler_timeout=0.3
            )
        )
    assert time.monotonic() - start < 2.0
    assert parallel.DEFAULT_SCHEDULER_TIMEOUT <= 10.0
