"""Where trials run: in this process, on a pool of local processes, or on a Ray cluster.

Every executor maps a picklable, module-level function over picklable items and yields
each item's outcome as soon as it is done (in completion order, not input order). A
function that raises does not stop the others: its outcome carries the error as one
line. Leaving the iteration early (an interrupt, an error in the caller) cancels the
items not started yet.

* ``local`` with one worker runs in the calling process (no start-up cost, easy to debug);
  with more it uses a pool of worker processes that are *spawned* (or started by a fork
  server), never forked (MuJoCo's EGL contexts and OpenGL state do not survive a fork),
  and that replaces a worker that died and runs its item once more.
* ``ray`` submits one task per item (one CPU each) to a local Ray instance started for the
  run (``num_cpus`` = workers, no dashboard, session files in a temporary folder that is
  removed afterwards) or, with an address, to a running cluster (``ray.init(address)``).
  Workers import the same installed packages as the driver.
"""

from __future__ import annotations

import functools
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Generic, Protocol, Self, TypeVar

from leracs.errors import LeracsError, UsageError
from leracs.experiments.worker_pool import WorkerPool
from leracs.registry import BackendConfig, Registry, UnknownNameError, field_names

T = TypeVar("T")
R = TypeVar("R")

#: Start methods allowed for local worker processes (fork is not: see the module doc).
START_METHODS = ("spawn", "forkserver")
#: Environment of worker processes: one thread per library, so N workers use N cores.
WORKER_ENVIRONMENT = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
}


class ExecutorError(LeracsError):
    """An executor that cannot be started (Ray missing, a cluster that cannot be reached)."""


@dataclass(frozen=True)
class Outcome(Generic[T, R]):
    """What became of one item: its result, or the one-line error it raised."""

    item: T
    result: R | None = None
    error: str | None = None
    #: How the worker running the item died on every attempt (``SIGSEGV``); None if it did not.
    crash: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


class TrialExecutor(Protocol):
    """Maps a function over items, yielding outcomes as they complete."""

    name: str
    workers: int

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[Outcome[T, R]]: ...

    def close(self) -> None: ...


def error_line(exc: BaseException) -> str:
    """``TypeName: first line of the message`` (the type alone when the message is empty)."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


class _Closing:
    """Context-manager support: ``with make_executor(...) as ex:`` closes it afterwards."""

    def close(self) -> None:
        """Free the executor's resources (idempotent)."""

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


class SerialExecutor(_Closing):
    """Runs the items one after another in this process."""

    name = "local"
    workers = 1

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[Outcome[T, R]]:
        for item in items:
            try:
                result = fn(item)
            except Exception as exc:  # one failing item must not end the others
                yield Outcome(item, error=error_line(exc))
            else:
                yield Outcome(item, result)


def _prepare_worker(environment: dict[str, str]) -> None:
    for key, value in environment.items():
        os.environ.setdefault(key, value)


class LocalProcessExecutor(_Closing):
    """A pool of *workers* spawned processes (``start_method`` spawn or forkserver).

    A worker that dies (a segfault, SIGKILL) is replaced and its item run once more; an
    item whose worker dies twice comes back with ``crash`` set to the signal, and the
    other items go on (:mod:`leracs.experiments.worker_pool`).
    """

    name = "local"

    def __init__(self, workers: int, *, start_method: str = "spawn") -> None:
        if workers < 1:
            raise UsageError(f"workers must be 1 or more, got {workers}")
        if start_method not in START_METHODS:
            raise UnknownNameError("start method", start_method, list(START_METHODS))
        self.workers = workers
        self.start_method = start_method
        self._pool: WorkerPool | None = None

    def _ensure_pool(self) -> WorkerPool:
        if self._pool is None:
            prepare = functools.partial(_prepare_worker, dict(WORKER_ENVIRONMENT))
            self._pool = WorkerPool(self.workers, self.start_method, prepare, error_line)
        return self._pool

    def worker_pids(self) -> list[int]:
        """The process ids of the live workers."""
        return self._pool.pids() if self._pool is not None else []

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[Outcome[T, R]]:
        if not items:
            return
        for answer in self._ensure_pool().run(fn, items):
            item = items[answer.index]
            if answer.error is None:
                yield Outcome(item, answer.result)
            else:
                yield Outcome(item, error=answer.error, crash=answer.crash)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None


def _ray_call(fn: Callable[[Any], Any], item: Any) -> Any:
    """The body of a Ray task: set up the worker's environment once, then run *fn*."""
    _prepare_worker(WORKER_ENVIRONMENT)
    return fn(item)


class RayExecutor(_Closing):
    """One Ray task per item on a local Ray instance (started here) or on a cluster.

    Args:
        workers: CPUs of the local instance (ignored with *address*).
        address: a running cluster (``auto``, ``HOST:PORT`` or ``ray://HOST:PORT``);
            None starts a local instance for this executor and stops it on close.
        temp_dir: the local instance's session folder; None makes a short-lived one
            under TMPDIR (Unix socket paths must stay short) and removes it on close.
    """

    name = "ray"

    def __init__(self, workers: int = 2, *, address: str | None = None, temp_dir: Path | None = None) -> None:
        if workers < 1:
            raise UsageError(f"workers must be 1 or more, got {workers}")
        try:
            import ray
        except ImportError:
            raise ExecutorError(
                "--executor ray needs the ray package: pip install 'ray>=2.40' (or use --executor local)"
            ) from None
        self._ray = ray
        self.workers = workers
        self.address = address
        self._owned_temp: Path | None = None
        self._started = False
        if ray.is_initialized():
            return  # somebody else's instance (a test, a notebook): use it, leave it running
        try:
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                if temp_dir is None:
                    temp_dir = Path(tempfile.mkdtemp(prefix="leracs-ray-"))
                    self._owned_temp = temp_dir
                ray.init(
                    num_cpus=workers,
                    include_dashboard=False,
                    _temp_dir=str(temp_dir),
                    log_to_driver=False,
                    configure_logging=False,
                )
        except Exception as exc:  # ray raises ConnectionError, RuntimeError, ValueError ...
            self._remove_temp()
            where = f"the Ray cluster at {address}" if address else "a local Ray instance"
            raise ExecutorError(f"cannot start {where}: {error_line(exc)}") from None
        self._started = True
        resources = ray.cluster_resources()
        self.workers = max(1, int(resources.get("CPU", workers)))

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[Outcome[T, R]]:
        if not items:
            return
        ray = self._ray
        # A task whose worker process died is run once more (max_retries counts only those).
        task = ray.remote(num_cpus=1, max_retries=1)(_ray_call)
        pending: dict[Any, T] = {task.remote(fn, item): item for item in items}
        try:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    item = pending.pop(ref)
                    try:
                        result = ray.get(ref)
                    except Exception as exc:  # RayTaskError wraps the task's own exception
                        cause = getattr(exc, "cause", None)
                        yield Outcome(item, error=error_line(cause if isinstance(cause, BaseException) else exc))
                    else:
                        yield Outcome(item, result)
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()
            self._started = False
        self._remove_temp()

    def _remove_temp(self) -> None:
        if self._owned_temp is not None:
            shutil.rmtree(self._owned_temp, ignore_errors=True)
            self._owned_temp = None


class LocalExecutorConfig(BackendConfig):
    """Processes on this machine: one runs trials in-process, more spawn a pool."""

    workers: int = 1
    start_method: str = "spawn"


class RayExecutorConfig(BackendConfig):
    """Ray tasks: on a local instance, or on the cluster at *address*; temp files under *temp_dir*."""

    workers: int = 2
    address: str | None = None
    temp_dir: Path | None = None


def _local(config: LocalExecutorConfig) -> TrialExecutor:
    if config.workers < 1:
        raise UsageError(f"workers must be 1 or more, got {config.workers}")
    if config.workers == 1:
        return SerialExecutor()
    return LocalProcessExecutor(config.workers, start_method=config.start_method)


def _ray(config: RayExecutorConfig) -> TrialExecutor:
    return RayExecutor(config.workers, address=config.address, temp_dir=config.temp_dir)


#: The registered executors; ``local`` is the default.
EXECUTORS: Registry[TrialExecutor] = Registry("executor")
EXECUTORS.register("local", _local, config=LocalExecutorConfig)
EXECUTORS.register("ray", _ray, config=RayExecutorConfig)
#: Executor names, for ``--executor``.
EXECUTOR_NAMES = tuple(EXECUTORS.names())


def make_executor(
    name: str = "local",
    workers: int = 1,
    *,
    ray_address: str | None = None,
    start_method: str = "spawn",
    temp_dir: Path | None = None,
) -> TrialExecutor:
    """The executor *name* (``local`` or ``ray``) with *workers* workers."""
    EXECUTORS.check(name)
    if workers < 1:
        raise UsageError(f"workers must be 1 or more, got {workers}")
    if ray_address and "address" not in field_names(EXECUTORS.config_type(name)):
        raise UsageError("--ray-address needs --executor ray")
    offered = {"workers": workers, "address": ray_address or None, "temp_dir": temp_dir, "start_method": start_method}
    return EXECUTORS.create(EXECUTORS.config_from(name, offered))


def default_workers() -> int:
    """The CPUs this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)
