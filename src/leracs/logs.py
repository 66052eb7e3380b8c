"""Logging for the whole package: every module logs to ``logging.getLogger(__name__)``.

All of them sit under the ``leracs`` logger, one child per package (``leracs.sim``,
``leracs.session``, ...). Library code only logs; the command line calls
:func:`configure` once, which sends the records to stderr at the level that ``-v``
(info: connects, timings, retries, planner choices), ``-vv`` (debug) or the ``LERACS_LOG``
environment variable (``debug``, ``info``, ``warning``, ``error``) asks for.
"""

from __future__ import annotations

import logging
import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

from leracs.errors import UsageError

ROOT_LOGGER = "leracs"
ENV_VAR = "LERACS_LOG"
LEVELS = {"debug": logging.DEBUG, "info": logging.INFO, "warning": logging.WARNING, "error": logging.ERROR}
FORMAT = "%(asctime)s.%(msecs)03d %(levelname)-7s %(name)s: %(message)s"

log = logging.getLogger(__name__)


class _StderrHandler(logging.StreamHandler):
    """Writes to whatever ``sys.stderr`` is when a record arrives (tests swap it)."""

    def __init__(self) -> None:
        super().__init__(sys.stderr)

    def emit(self, record: logging.LogRecord) -> None:
        # Not setStream(): it flushes the previous stream, which may be closed by now.
        self.stream = sys.stderr
        super().emit(record)


def level_for(verbose: int = 0, env: str | None = None) -> int:
    """The level ``-v`` given *verbose* times and the ``LERACS_LOG`` value *env* ask for (the lower wins)."""
    levels = [logging.WARNING]
    if verbose:
        levels.append(logging.INFO if verbose == 1 else logging.DEBUG)
    if env is not None and env.strip():
        name = env.strip().lower()
        if name not in LEVELS:
            raise UsageError(f"unknown {ENV_VAR}={env!r}; choose one of: {', '.join(LEVELS)}")
        levels.append(LEVELS[name])
    return min(levels)


def configure(verbose: int = 0) -> int:
    """Send ``leracs.*`` records at the asked-for level to stderr; returns the level. Idempotent."""
    level = level_for(verbose, os.environ.get(ENV_VAR))
    logger = logging.getLogger(ROOT_LOGGER)
    for handler in [h for h in logger.handlers if isinstance(h, _StderrHandler)]:
        logger.removeHandler(handler)
    handler = _StderrHandler()
    handler.setFormatter(logging.Formatter(FORMAT, datefmt="%H:%M:%S"))
    logger.addHandler(handler)
    logger.setLevel(level)
    return level


@contextmanager
def timed(logger: logging.Logger, what: str, level: int = logging.INFO) -> Iterator[None]:
    """Log how long the block took: ``<what>: 12.3 ms``."""
    start = time.perf_counter()
    try:
        yield
    finally:
        if logger.isEnabledFor(level):
            logger.log(level, "%s: %.1f ms", what, (time.perf_counter() - start) * 1e3)
