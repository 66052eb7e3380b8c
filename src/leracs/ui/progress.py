"""Progress bars with an ETA for long commands (experiments, labeling, benchmarks).

On a terminal the bar is drawn with rich, in colour, and lines logged through the bar
print above it. When the output is not a terminal (a pipe, a log file, CI) there are no
control codes: a plain line with the count, elapsed time and ETA is written at every
tenth of the work, and logged lines are written as they are.

    with progress(len(seeds), "labeling") as bar:
        for seed in seeds:
            ...
            bar.advance()
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable, Iterator, Sized
from contextlib import contextmanager
from typing import Any, TextIO, TypeVar

T = TypeVar("T")


def _clock(seconds: float) -> str:
    seconds = max(0, round(seconds))
    hours, rest = divmod(seconds, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d}" if hours else f"{rest // 60}:{rest % 60:02d}"


def is_tty(stream: TextIO) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


class Bar:
    """How far a job is; draws itself on a terminal, writes plain lines elsewhere."""

    def __init__(self, total: int | None, description: str, stream: TextIO, tty: bool) -> None:
        self.total = total
        self.done = 0
        self.description = description
        self.stream = stream
        self.tty = tty
        self.started = time.monotonic()
        self._next_line = 0
        self._last_line = -1
        self._rich: Any = None
        self._task: Any = None

    def _open(self) -> None:
        if not self.tty:
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TaskProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._rich = Progress(
            TextColumn("[bold blue]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TaskProgressColumn(),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=Console(file=self.stream, force_terminal=True),
            transient=False,
        )
        self._rich.start()
        self._task = self._rich.add_task(self.description, total=self.total)

    def close(self) -> None:
        """Finish the bar (a last plain line where the output is not a terminal)."""
        if self._rich is not None:
            self._rich.stop()
        elif self.done != self._last_line:
            self._line()

    def eta_s(self) -> float | None:
        """Seconds left at the present rate; None before the first step or without a total."""
        if not self.total or not self.done:
            return None
        return (time.monotonic() - self.started) / self.done * (self.total - self.done)

    def update(self, done: int, total: int | None = None) -> None:
        """Set how many of how many (the total may be learnt late)."""
        if total is not None and total != self.total:
            self.total = total
            if self._rich is not None:
                self._rich.update(self._task, total=total)
        self.done = done
        if self._rich is not None:
            self._rich.update(self._task, completed=done)
            return
        step = max(1, -(-(self.total or 10) // 10))
        if done >= self._next_line or (self.total and done >= self.total):
            self._line()
            self._next_line = (done // step + 1) * step

    def advance(self, n: int = 1) -> None:
        self.update(self.done + n)

    def _line(self) -> None:
        self._last_line = self.done
        elapsed = time.monotonic() - self.started
        if self.total:
            eta = self.eta_s()
            head = f"{self.description}: {self.done}/{self.total} ({100 * self.done / self.total:.0f}%)"
            tail = f", ETA {_clock(eta)}" if eta is not None and self.done < self.total else ""
        else:
            head, tail = f"{self.description}: {self.done}", ""
        print(f"{head}, {_clock(elapsed)} elapsed{tail}", file=self.stream, flush=True)

    def log(self, text: str) -> None:
        """A line of output, above the bar on a terminal."""
        if self._rich is not None:
            self._rich.console.print(text, markup=False, highlight=True, soft_wrap=True)
        else:
            print(text, file=self.stream, flush=True)


def open_bar(total: int | None, description: str, *, stream: TextIO | None = None, tty: bool | None = None) -> Bar:
    """A started :class:`Bar` on *stream* (default stderr); call ``close()`` when done."""
    out = stream if stream is not None else sys.stderr
    bar = Bar(total, description, out, is_tty(out) if tty is None else tty)
    bar._open()
    return bar


@contextmanager
def progress(
    total: int | None, description: str, *, stream: TextIO | None = None, tty: bool | None = None
) -> Iterator[Bar]:
    """A :class:`Bar` for *total* steps on *stream* (default stderr); *tty* overrides the check."""
    bar = open_bar(total, description, stream=stream, tty=tty)
    try:
        yield bar
    finally:
        bar.close()


def track(
    items: Iterable[T], description: str, *, total: int | None = None, stream: TextIO | None = None
) -> Iterator[T]:
    """*items* one by one with a progress bar (its total from len() where there is one)."""
    count = total if total is not None else (len(items) if isinstance(items, Sized) else None)
    with progress(count, description, stream=stream) as bar:
        for item in items:
            yield item
            bar.advance()
