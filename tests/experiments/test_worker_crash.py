"""A worker process that dies mid-trial is replaced; its trial is run once more, a trial
that kills its worker twice is recorded with stage ``crash``, and every other trial goes on."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

from leracs.experiments.executors import LocalProcessExecutor
from leracs.experiments.results import TrialResult, read_trials
from leracs.experiments.validation import ValidationConfig, run_validation
from leracs.experiments.validation.spec import TrialSpec
from leracs.experiments.validation.trial import TrialRecord


def crash_once(item: tuple[str, int]) -> int:
    """Kills its own worker with SIGSEGV the first time *item* runs (a marker file remembers)."""
    folder, value = item
    marker = Path(folder) / f"{value}.started"
    if value == 3 and not marker.exists():
        marker.write_text("x")
        os.kill(os.getpid(), signal.SIGSEGV)
    if value == 5:
        os.kill(os.getpid(), signal.SIGKILL)
    return value * 10


def test_a_dead_worker_is_replaced_and_its_item_retried_once(tmp_path: Path) -> None:
    with LocalProcessExecutor(2) as executor:
        outcomes = list(executor.map_unordered(crash_once, [(str(tmp_path), v) for v in range(8)]))
        again = list(executor.map_unordered(crash_once, [(str(tmp_path), 1)]))
    by_value = {o.item[1]: o for o in outcomes}
    assert sorted(by_value) == list(range(8))
    assert {v: o.result for v, o in by_value.items() if v != 5} == {v: v * 10 for v in range(8) if v != 5}
    assert by_value[3].crash is None  # crashed once, then succeeded
    assert by_value[5].crash == "SIGKILL" and by_value[5].result is None
    assert by_value[5].error is not None and "SIGKILL" in by_value[5].error
    assert [o.result for o in again] == [10]


def fake_trial(spec: TrialSpec) -> TrialRecord:
    """A trial of a few tenths of a second; trial 2 of scenario 6 writes its pid and waits to be killed."""
    if spec.folder is None:
        raise AssertionError("the run gives every trial a folder")
    folder = Path(spec.folder)
    folder.mkdir(parents=True, exist_ok=True)
    if (spec.setting, spec.trial) == ("simple", 2):
        (folder / "pid").write_text(str(os.getpid()))
        time.sleep(30)  # killed by the test long before this ends
    time.sleep(0.1)
    row = TrialResult(
        setting=spec.setting,
        scenario=spec.scenario,
        trial=spec.trial,
        tse=1.0,
        ei=1.0,
        tsg=1.0,
        exec_time_s=1.0,
        tries=1,
        precision=1.0,
        recall=1.0,
        f1=1.0,
        task_type=1,
        condition=spec.condition,
    )
    return TrialRecord(row, 0.1, 1.0)


def test_killing_a_worker_mid_trial_ends_only_that_trial(tmp_path: Path) -> None:
    """The kill comes from outside (os.kill of the worker's pid), on both attempts of one trial."""
    config = ValidationConfig(settings=("simple", "complex"), scenarios=(6,), trials=3, seed=5)
    out = tmp_path / "run"
    pid_file = out / "trials" / "clean" / "simple-s06-t02" / "pid"
    killed: list[int] = []
    done = threading.Event()

    def killer() -> None:
        while not done.is_set() and len(killed) < 2:
            if pid_file.is_file() and pid_file.read_text():
                pid = int(pid_file.read_text())
                pid_file.unlink()
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.02)

    thread = threading.Thread(target=killer, daemon=True)
    thread.start()
    try:
        with LocalProcessExecutor(2) as executor:
            run = run_validation(config, out, executor, trial_fn=fake_trial)
    finally:
        done.set()
        thread.join()
    assert len(killed) == 2 and len(set(killed)) == 2  # the retry ran on a fresh worker
    rows = {(r.setting, r.trial): r for r in read_trials(run.results)}
    assert len(rows) == 6 and not run.failed
    crashed = rows[("simple", 2)]
    assert crashed.stage == "crash" and crashed.tse == 0.0 and "SIGKILL" in str(crashed.reason)
    assert all(r.tse == 1.0 for key, r in rows.items() if key != ("simple", 2))
