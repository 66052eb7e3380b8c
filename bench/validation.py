"""The full system-validation experiment in simulation, and its comparison with the thesis.

Run as ``.venv/bin/python bench/validation.py [--out out/bench/validation] [--workers 2]
[--trials 5] [--planner symbolic] [--executor local|ray] [--fresh]``. It runs 2 settings
x 10 scenarios x 5 trials (the thesis's design) with the given planner, the offline
perception and the simulated user, and prints

    the metrics table per setting (TSE, EI, TSG, tries, precision, recall, F1, exec s)
    wall_time_s: V            the run's wall-clock time
    targets: ...              TSE, TSG, EI >= 99% and F1 >= 0.95 per setting, time < 600 s

then writes the comparison report of the thesis's published CSV against this run
(``OUT/report/report.md`` and ``.html``, via leracs.experiments.report.write_report).
The thesis's data is read from ``../shared/data`` beside the repository or from
$LERACS_DATA_DIR. The run resumes in OUT unless ``--fresh`` is given.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from pathlib import Path

from leracs.experiments.executors import make_executor
from leracs.experiments.results import read_results
from leracs.experiments.validation import Progress, ValidationConfig, metrics_table, run_validation

ROOT = Path(__file__).resolve().parents[1]
#: Targets of issue 8 (per setting) and the time limit on 2 cores.
RATE_TARGET = 0.99
F1_TARGET = 0.95
TIME_LIMIT_S = 600.0


def thesis_csv() -> Path:
    folder = os.environ.get("LERACS_DATA_DIR")
    base = Path(folder) if folder else ROOT.parent / "shared" / "data"
    return base / "sc_experiment_data.csv"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "bench" / "validation")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--planner", default="symbolic")
    parser.add_argument("--executor", default="local", choices=("local", "ray"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fresh", action="store_true", help="delete OUT first instead of resuming")
    args = parser.parse_args()

    if args.fresh and args.out.exists():
        shutil.rmtree(args.out)
    config = ValidationConfig(settings=("simple", "complex"), trials=args.trials, planner=args.planner, seed=args.seed)

    def show(event: Progress) -> None:
        if event.record is None:
            print(f"[{event.done}/{event.total}] {event.spec.label}: FAILED - {event.error}", flush=True)
        elif event.record.note or event.done % 10 == 0 or event.done == event.total:
            r = event.record.result
            note = f" - {event.record.note}" if event.record.note else ""
            print(f"[{event.done}/{event.total}] {event.spec.label}: TSE {r.tse:.0f} TSG {r.tsg:.2f}{note}", flush=True)

    started = time.perf_counter()
    pool = make_executor(args.executor, args.workers)
    try:
        run = run_validation(config, args.out, pool, on_progress=show)
    finally:
        pool.close()
    wall_s = time.perf_counter() - started

    print()
    print(metrics_table(run.rows, config.settings))
    print()
    print(f"wall_time_s: {wall_s:.1f}  ({len(run.ran)} trials run, {run.skipped} resumed, {len(run.failed)} failed, "
          f"{pool.name} x{pool.workers})")
    misses = []
    for setting in config.settings:
        rows = [r for r in run.rows if r.setting == setting]
        if not rows:
            continue
        for column in ("tse", "tsg", "ei"):
            mean = sum(getattr(r, column) for r in rows) / len(rows)
            if mean < RATE_TARGET:
                misses.append(f"{setting} {column.upper()} {100 * mean:.1f}% < {100 * RATE_TARGET:.0f}%")
        f1 = sum(r.f1 for r in rows) / len(rows)
        if f1 < F1_TARGET:
            misses.append(f"{setting} F1 {f1:.3f} < {F1_TARGET}")
    if run.skipped == 0 and wall_s > TIME_LIMIT_S:
        misses.append(f"wall time {wall_s:.0f} s > {TIME_LIMIT_S:.0f} s")
    print("targets: " + ("met" if not misses else "NOT met: " + "; ".join(misses)))

    reference = thesis_csv()
    if not reference.is_file():
        print(f"no comparison: thesis data not found at {reference} (set LERACS_DATA_DIR)")
        return 1 if run.failed else 0
    from leracs.experiments.report import write_report

    report = write_report(
        [("thesis", read_results(reference)), ("leracs", read_results(run.results))], args.out / "report"
    )
    print(f"comparison report: {report} and {report.with_suffix('.html')}")
    return 1 if run.failed else 0


if __name__ == "__main__":
    sys.exit(main())
