"""The runner of the validation experiment: resumable, on local processes or Ray.

:func:`run_validation` writes one row per finished trial to ``results.csv``
(:func:`leracs.experiments.results.append_result`, synced), skips trials whose row is
already there (by condition, setting, scenario and trial), and runs the rest on an
executor (:mod:`leracs.experiments.executors`). ``run.json`` keeps the run's options and
its seed: a run without ``--seed`` draws a fresh one, and resuming in the same folder
goes on with the stored one.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from leracs.experiments.executors import Outcome, SerialExecutor, TrialExecutor
from leracs.experiments.results import TrialResult, append_result, read_trials, write_results
from leracs.experiments.validation.spec import (
    RESULTS_FILE,
    RUN_FILE,
    TrialSpec,
    ValidationConfig,
    ValidationError,
    fresh_seed,
    plan_trials,
)
from leracs.experiments.validation.trial import TrialRecord, crashed_trial, run_trial

logger = logging.getLogger(__name__)


def row_key(row: TrialResult) -> tuple[str, str, int, int]:
    condition = str(getattr(row, "condition", None) or "clean")
    return (condition, row.setting, row.scenario, row.trial)


def resolve_seed(config: ValidationConfig, out: Path) -> ValidationConfig:
    """*config* with its run seed: the given one, the one stored in *out* (a resumed run), or a fresh one."""
    if config.seed is not None:
        return config
    path = Path(out) / RUN_FILE
    if path.is_file() and (Path(out) / RESULTS_FILE).is_file():
        try:
            stored = json.loads(path.read_text()).get("identity", {}).get("seed")
        except (OSError, json.JSONDecodeError):
            stored = None
        if isinstance(stored, int):
            return config.model_copy(update={"seed": stored})
    return config.model_copy(update={"seed": fresh_seed()})


@dataclass(frozen=True)
class Progress:
    """One trial done: how many of how many, and its record or its error."""

    done: int
    total: int
    spec: TrialSpec
    record: TrialRecord | None = None
    error: str | None = None


@dataclass
class ValidationRun:
    """What a run did: the rows of the results file, the trials run now, skipped, failed."""

    results: Path
    rows: list[TrialResult]
    ran: list[TrialRecord] = field(default_factory=list)
    skipped: int = 0
    failed: list[tuple[TrialSpec, str]] = field(default_factory=list)
    wall_s: float = 0.0
    seed: int | None = None


@contextmanager
def _exclusive(out: Path) -> Iterator[None]:
    """Hold a lock on the output folder: one run writes to it at a time."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / ".lock").open("w") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValidationError(f"another run is writing to {out}; wait for it or choose another --out") from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _check_identity(config: ValidationConfig, out: Path) -> None:
    path = out / RUN_FILE
    identity = config.identity()
    if path.is_file():
        try:
            stored = json.loads(path.read_text()).get("identity", {})
        except (OSError, json.JSONDecodeError):
            stored = {}
        changed = [k for k, v in identity.items() if k in stored and stored[k] != v]
        if changed and (out / RESULTS_FILE).is_file():
            what = ", ".join(f"{k} {stored[k]!r} -> {identity[k]!r}" for k in changed)
            raise ValidationError(
                f"{out} holds a run with other options ({what}); resume with the same options or choose another --out"
            )
    data = {"identity": identity, "config": json.loads(config.model_dump_json())}
    tmp = out / f".{RUN_FILE}.tmp"
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, path)


def _sort_key(
    conditions: Sequence[str], settings: Sequence[str]
) -> Callable[[TrialResult], tuple[int, int, str, int, int]]:
    corder = {name: i for i, name in enumerate(conditions)}
    order = {name: i for i, name in enumerate(settings)}
    return lambda r: (
        corder.get(row_key(r)[0], len(corder)),
        order.get(r.setting, len(order)),
        r.setting,
        r.scenario,
        r.trial,
    )


def run_validation(
    config: ValidationConfig,
    out: Path,
    executor: TrialExecutor | None = None,
    on_progress: Callable[[Progress], None] | None = None,
    trial_fn: Callable[[TrialSpec], TrialRecord] = run_trial,
) -> ValidationRun:
    """Run the trials of *config* not yet in ``out/results.csv``; returns what happened.

    Each finished trial is appended (and synced) as soon as it returns, so an interrupt
    loses no finished row. A trial that raised is reported in ``failed`` and written
    nowhere: a rerun tries it again. A trial whose worker process died twice (a crash in
    a driver) gets a row with stage ``crash`` and the signal, and the others go on. When
    every trial is in the file it is rewritten sorted by setting, scenario and trial.
    """
    started = time.perf_counter()
    out = Path(out)
    results = out / RESULTS_FILE
    with _exclusive(out):
        config = resolve_seed(config, out)
        _check_identity(config, out)
        specs = plan_trials(config, out)
        existing = read_trials(results) if results.is_file() else []
        done = {row_key(r) for r in existing}
        todo = [s for s in specs if s.key not in done]
        run = ValidationRun(results, list(existing), skipped=len(specs) - len(todo), seed=config.seed)
        pool = executor or SerialExecutor()
        for finished, outcome in enumerate(pool.map_unordered(trial_fn, todo), start=1):
            if outcome.crash is not None:
                # Its worker died on every attempt: a row with stage "crash", not a rerun.
                outcome = Outcome(outcome.item, crashed_trial(outcome.item, outcome.crash))
            if outcome.result is not None:
                append_result(outcome.result.result, results)
                run.rows.append(outcome.result.result)
                run.ran.append(outcome.result)
                event = Progress(finished, len(todo), outcome.item, record=outcome.result)
            else:
                run.failed.append((outcome.item, outcome.error or "unknown error"))
                event = Progress(finished, len(todo), outcome.item, error=outcome.error)
            if on_progress is not None:
                on_progress(event)
        wanted = {s.key for s in specs}
        if not run.failed and run.rows and wanted <= {row_key(r) for r in run.rows}:
            run.rows.sort(key=_sort_key(config.conditions, config.settings))
            write_results(run.rows, results)
    run.wall_s = time.perf_counter() - started
    return run
