"""Executors: results in completion order, errors as one line per item, spawned workers
with one thread per library, early exits that cancel, and a local Ray instance."""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import pytest

from leracs.errors import UsageError
from leracs.experiments.executors import (
    LocalProcessExecutor,
    SerialExecutor,
    error_line,
    make_executor,
)


def worker_report(delay_s: float) -> tuple[int, str | None]:
    """The worker's pid and its OMP_NUM_THREADS, after *delay_s*."""
    time.sleep(delay_s)
    return os.getpid(), os.environ.get("OMP_NUM_THREADS")


def test_serial_executor_runs_in_order_and_reports_errors() -> None:
    with make_executor("local", 1) as executor:
        assert isinstance(executor, SerialExecutor)
        outcomes = list(executor.map_unordered(math.sqrt, [4.0, -1.0, 9.0]))
    assert [o.item for o in outcomes] == [4.0, -1.0, 9.0]
    assert [o.result for o in outcomes] == [2.0, None, 3.0]
    assert outcomes[1].error == "ValueError: math domain error"
    assert [o.ok for o in outcomes] == [True, False, True]


def test_error_line_is_one_line() -> None:
    assert error_line(RuntimeError("first\nsecond")) == "RuntimeError: first"
    assert error_line(KeyError()) == "KeyError"


def test_bad_executor_options_are_usage_errors() -> None:
    with pytest.raises(UsageError, match="unknown executor 'dask'; choose one of: local, ray"):
        make_executor("dask", 2)
    with pytest.raises(UsageError, match="workers must be 1 or more"):
        make_executor("local", 0)
    with pytest.raises(UsageError, match="--ray-address needs --executor ray"):
        make_executor("local", 2, ray_address="auto")
    with pytest.raises(UsageError, match="unknown start method 'fork'"):
        LocalProcessExecutor(2, start_method="fork")


def test_process_pool_runs_in_parallel_on_spawned_workers() -> None:
    executor = make_executor("local", 2)
    assert isinstance(executor, LocalProcessExecutor)
    try:
        list(executor.map_unordered(worker_report, [0.0, 0.0]))  # start both workers
        started = time.perf_counter()
        outcomes = list(executor.map_unordered(worker_report, [0.6, 0.6]))
        elapsed = time.perf_counter() - started
        errors = list(executor.map_unordered(math.sqrt, [-1.0, 16.0]))
    finally:
        executor.close()
    pids = {o.result[0] for o in outcomes if o.result is not None}
    assert len(pids) == 2 and os.getpid() not in pids
    assert elapsed < 1.1, f"two 0.6 s items took {elapsed:.2f} s on two workers"
    assert all(o.result is not None and o.result[1] == "1" for o in outcomes)
    pairs = sorted((o.error or "", o.result or 0.0) for o in errors)
    assert pairs == [("", 4.0), ("ValueError: math domain error", 0.0)]


def worker_logging(item: tuple[str, float]) -> None:
    """Appends a line to the file *item[0]* when it starts, then sleeps *item[1]* s."""
    with open(item[0], "a", encoding="utf-8") as log:
        log.write("started\n")
    time.sleep(item[1])


def test_leaving_early_cancels_the_rest(tmp_path: Path) -> None:
    log = tmp_path / "started.txt"
    executor = LocalProcessExecutor(1)
    try:
        for outcome in executor.map_unordered(worker_logging, [(str(log), 0.0)] + [(str(log), 1.0)] * 8):
            assert outcome.ok
            break
    finally:
        executor.close()
    # Without cancelling, closing waits for all nine; with it, only the items the pool had
    # already handed on (the running one and the call queue's max_workers + 1) still start.
    assert 1 <= len(log.read_text(encoding="utf-8").splitlines()) <= 4


def test_ray_executor_on_a_local_instance(tmp_path: Path) -> None:
    pytest.importorskip("ray", reason="ray is not installed (pip install 'ray>=2.40')")
    import ray

    from leracs.experiments.executors import RayExecutor

    if ray.is_initialized():
        pytest.skip("a Ray instance is running in this process already")
    executor = make_executor("ray", 2)
    assert isinstance(executor, RayExecutor)
    temp = executor._owned_temp
    try:
        assert executor.workers == 2
        assert temp is not None and temp.is_dir()
        outcomes = list(executor.map_unordered(math.sqrt, [1.0, -1.0, 9.0]))
        reports = list(executor.map_unordered(worker_report, [0.0]))
    finally:
        executor.close()
    assert not ray.is_initialized()
    assert temp is not None and not temp.exists()
    assert sorted(o.result for o in outcomes if o.ok) == [1.0, 3.0]
    assert [o.error for o in outcomes if not o.ok] == ["ValueError: math domain error"]
    assert reports[0].result is not None and reports[0].result[1] == "1"
