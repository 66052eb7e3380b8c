"""Spawned worker processes that survive a crash of one of them.

Each worker runs one item at a time and answers through its own pipe, so the pool knows
which item a worker was running when it died (a segfault in a GL driver, SIGKILL, the
out-of-memory killer). A dead worker is replaced by a fresh one and its item is run
again, once; an item whose worker dies on every attempt is reported as a crash with the
signal (or exit code) that ended it, and every other item goes on.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import signal
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

logger = logging.getLogger(__name__)

#: Attempts per item when its worker dies (the first run and one retry).
CRASH_ATTEMPTS = 2
#: Seconds a worker is given to leave after it was asked to (then it is killed).
STOP_TIMEOUT_S = 5.0


def death_cause(exitcode: int | None) -> str:
    """``SIGSEGV`` for a worker a signal ended, ``exit code N`` otherwise."""
    if exitcode is not None and exitcode < 0:
        try:
            return signal.Signals(-exitcode).name
        except ValueError:
            return f"signal {-exitcode}"
    return f"exit code {exitcode}"


def _serve(conn: Connection, prepare: Callable[[], None], describe: Callable[[BaseException], str]) -> None:
    """A worker's loop: receive ``(fn, item)``, answer ``(True, result)`` or ``(False, error)``."""
    prepare()
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        fn, item = message
        try:
            answer: tuple[bool, Any] = (True, fn(item))
        except Exception as exc:  # one failing item must not end the worker
            answer = (False, describe(exc))
        try:
            conn.send(answer)
        except Exception as exc:  # a result that cannot be pickled
            conn.send((False, describe(exc)))


@dataclass(frozen=True)
class Answer:
    """What became of the item at *index*: a result, an error line, or a crash."""

    index: int
    result: Any = None
    error: str | None = None
    #: How the worker died on its last attempt (``SIGSEGV``, ``exit code 1``); None if it did not.
    crash: str | None = None


class _Worker:
    def __init__(self, context: Any, prepare: Callable[[], None], describe: Callable[[BaseException], str]) -> None:
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, prepare, describe), daemon=True)
        self.process.start()
        child.close()
        self.task: tuple[int, Any] | None = None

    @property
    def pid(self) -> int | None:
        return self.process.pid

    def give(self, fn: Callable[[Any], Any], index: int, item: Any) -> None:
        self.task = (index, item)
        self.conn.send((fn, item))

    def stop(self, *, now: bool = False) -> None:
        if self.process.is_alive() and not now:
            with contextlib.suppress(OSError):
                self.conn.send(None)
            self.process.join(STOP_TIMEOUT_S)
        if self.process.is_alive():
            self.process.kill()
        self.process.join()
        self.conn.close()


class WorkerPool:
    """*size* spawned (or fork-server) workers; ``run`` yields an :class:`Answer` per item."""

    def __init__(
        self,
        size: int,
        start_method: str,
        prepare: Callable[[], None],
        describe: Callable[[BaseException], str],
    ) -> None:
        self.size = size
        self._context = multiprocessing.get_context(start_method)
        self._prepare, self._describe = prepare, describe
        self._workers: list[_Worker] = []

    def pids(self) -> list[int]:
        """The process ids of the live workers (for a test that kills one)."""
        return [w.pid for w in self._workers if w.pid is not None and w.process.is_alive()]

    def _start(self) -> _Worker:
        return _Worker(self._context, self._prepare, self._describe)

    def run(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Answer]:
        queue: deque[int] = deque(range(len(items)))
        crashes = [0] * len(items)
        while len(self._workers) < min(self.size, len(items)):
            self._workers.append(self._start())
        try:
            while True:
                for worker in self._workers:
                    if worker.task is None and queue:
                        index = queue.popleft()
                        worker.give(fn, index, items[index])
                busy = [w for w in self._workers if w.task is not None]
                if not busy:
                    return
                wait([w.conn for w in busy] + [w.process.sentinel for w in busy])
                for worker in busy:
                    answer = self._collect(worker, crashes, queue)
                    if answer is not None:
                        yield answer
        finally:
            for worker in [w for w in self._workers if w.task is not None]:
                # Left early (an interrupt, an error in the caller): the running items stop.
                self._workers.remove(worker)
                worker.stop(now=True)

    def _collect(self, worker: _Worker, crashes: list[int], queue: deque[int]) -> Answer | None:
        """The answer *worker* has ready; on its death a replacement, and a retry or a crash."""
        assert worker.task is not None
        index, _ = worker.task
        if worker.conn.poll():
            try:
                ok, payload = worker.conn.recv()
            except (EOFError, OSError):
                pass  # died while answering
            else:
                worker.task = None
                return Answer(index, result=payload) if ok else Answer(index, error=payload)
        elif worker.process.is_alive():
            return None
        worker.process.join()
        cause = death_cause(worker.process.exitcode)
        self._workers[self._workers.index(worker)] = self._start()
        worker.task = None
        worker.conn.close()
        crashes[index] += 1
        logger.warning("worker %s died (%s) running item %d (attempt %d)", worker.pid, cause, index, crashes[index])
        if crashes[index] < CRASH_ATTEMPTS:
            queue.appendleft(index)
            return None
        return Answer(
            index, error=f"WorkerCrash: the worker died ({cause}) on each of {CRASH_ATTEMPTS} attempts", crash=cause
        )

    def close(self) -> None:
        workers, self._workers = self._workers, []
        for worker in workers:
            worker.stop()
