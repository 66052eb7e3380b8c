"""The system-validation experiment in simulation under each condition, and its report.

Run as ``nice .venv/bin/python bench/validation.py [--out out/bench/validation] [--workers 2]
[--trials 5] [--scenarios 1,3] [--conditions clean,sensor,...] [--view wrist] [--seed N] [--executor local|ray]
[--fresh]``. For each condition it runs 2 settings x 10 scenarios x 5 trials (the thesis's
design) through the chat session, with the offline planner and perception and the
simulated user (``--user human``, the default: short answers and edits, the whole goal
only after two; ``restating``: the whole goal each time), then (for ``disturbance``)
the same trials once more without recovery.
It prints, per condition, ``name: value`` lines

    tse_<condition>: V  ei_<condition>: V  tsg_<condition>: V  tries_<condition>: V
    f1_<condition>: V   wall_time_s_<condition>: V   (sum of the trials' wall-clock times)
    plan_tries_<condition>: V (plans shown until the approved one)  first_plan_<condition>: V (plan tries = 1)
    feedback_<kind>_<condition>: N (plan feedback given, by kind: approve, answer, destination, ...)
    tse_disturbance_no_recovery: V
    cpu_time_s_<condition>: V  (the trials' CPU seconds; clean_cpu_bound_wall_s: that over the workers)
    clean_wall_time_s: V       load_average_1min: V (the machine may be shared)
    run_seed: N          wall_time_s: V (the whole bench)

then the table per condition and setting, the table per condition (with the failure
stages), the targets of issue 14, and writes the comparison report of the thesis's
published CSV against the clean run (``OUT/report/report.md`` and ``.html``). The run seed
is drawn fresh unless ``--seed`` is given; a rerun resumes in OUT with the stored seed
unless ``--fresh`` is given. The thesis's data is read from ``../shared/data`` beside the
repository or from $LERACS_DATA_DIR.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import sys
import time
from pathlib import Path

from leracs.experiments.conditions import CONDITION_NAMES, parse_conditions
from leracs.experiments.executors import make_executor
from leracs.experiments.results import TrialResult, read_results
from leracs.experiments.validation import (
    USER_KINDS,
    Progress,
    ValidationConfig,
    conditions_table,
    feedback_kind_counts,
    metrics_table,
    name_value_lines,
    resolve_seed,
    run_validation,
    summarise,
)

ROOT = Path(__file__).resolve().parents[1]
#: Targets of issue 14 on the default view: clean >= 0.95 on every metric, the others TSE >= 0.90.
CLEAN_TARGET = 0.95
CONDITION_TSE_TARGET = 0.90
CLEAN_TIME_LIMIT_S = 600.0
BENCH_TIME_LIMIT_S = 3600.0


def thesis_csv() -> Path:
    folder = os.environ.get("LERACS_DATA_DIR")
    base = Path(folder) if folder else ROOT.parent / "shared" / "data"
    return base / "sc_experiment_data.csv"


#: CPU seconds of the trials run now, by condition (a resumed trial is not counted)
CPU_S: dict[str, float] = {}


def show(event: Progress) -> None:
    if event.record is not None:
        name = event.spec.condition + ("" if event.spec.recovery else "_no_recovery")
        CPU_S[name] = CPU_S.get(name, 0.0) + event.record.cpu_s
    if event.record is None:
        print(f"[{event.done}/{event.total}] {event.spec.label}: FAILED - {event.error}", flush=True)
    elif event.record.note or event.done % 20 == 0 or event.done == event.total:
        r = event.record.result
        note = f" - {r.stage}: {event.record.note}" if event.record.note else ""
        print(f"[{event.done}/{event.total}] {event.spec.label}: TSE {r.tse:.0f} TSG {r.tsg:.2f}{note}", flush=True)


def targets(rows: list[TrialResult], conditions: tuple[str, ...], clean_wall_s: float | None) -> list[str]:
    misses = []
    for name in conditions:
        s = summarise(rows, name)
        if not s.trials:
            continue
        if name == "clean":
            for metric in ("tse", "ei", "tsg", "f1"):
                if getattr(s, metric) < CLEAN_TARGET:
                    misses.append(f"clean {metric.upper()} {getattr(s, metric):.3f} < {CLEAN_TARGET}")
        elif name != "disturbance" and s.tse < CONDITION_TSE_TARGET:
            misses.append(f"{name} TSE {s.tse:.3f} < {CONDITION_TSE_TARGET}")
    if clean_wall_s is not None and clean_wall_s > CLEAN_TIME_LIMIT_S:
        misses.append(f"clean run {clean_wall_s:.0f} s > {CLEAN_TIME_LIMIT_S:.0f} s")
    return misses


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "bench" / "validation")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--scenarios", default="", help="scenario ids, e.g. 1,3,5 (default: all 10)")
    parser.add_argument("--planner", default="symbolic")
    parser.add_argument("--view", default="wrist", choices=("wrist", "fused", "top"))
    parser.add_argument("--conditions", default=",".join(CONDITION_NAMES))
    parser.add_argument("--executor", default="local", choices=("local", "ray"))
    parser.add_argument("--seed", type=int, default=None, help="run seed (default: drawn fresh, or the stored one)")
    parser.add_argument("--no-baseline", action="store_true", help="skip disturbance without recovery")
    parser.add_argument("--fresh", action="store_true", help="delete OUT first instead of resuming")
    parser.add_argument(
        "--user", default="human", choices=USER_KINDS,
        help="simulated user: short answers and edits (human) or the whole goal each time (restating)",
    )
    args = parser.parse_args()
    conditions = parse_conditions(args.conditions)

    if args.fresh and args.out.exists():
        shutil.rmtree(args.out)
    config = ValidationConfig(
        settings=("simple", "complex"),
        trials=args.trials,
        scenarios=tuple(int(v) for v in args.scenarios.split(",") if v.strip()) or None,
        planner=args.planner,
        seed=args.seed,
        view=args.view,
        conditions=conditions,
        user=args.user,
        save_files=False,
    )
    config = resolve_seed(config, args.out)
    print(f"run_seed: {config.seed}", flush=True)

    # A plain kill ends the run through the finally below, so the workers end with it.
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    started = time.perf_counter()
    pool = make_executor(args.executor, args.workers)
    clean_wall_s: float | None = None
    try:
        rows: list[TrialResult] = []
        failed = 0
        for name in conditions:
            # One folder per condition: each resumes by itself, and its wall time is its own.
            begun = time.perf_counter()
            part = config.model_copy(update={"conditions": (name,)})
            run = run_validation(part, args.out / name.replace("+", "_"), pool, on_progress=show)
            rows += run.rows
            failed += len(run.failed)
            if name == "clean" and not run.skipped:
                clean_wall_s = time.perf_counter() - begun
            print(f"condition_wall_time_s_{name.replace('+', '_')}: {time.perf_counter() - begun:.1f}", flush=True)
        baseline: list[TrialResult] = []
        if "disturbance" in conditions and not args.no_baseline:
            part = config.model_copy(update={"conditions": ("disturbance",), "recovery": False})
            run = run_validation(part, args.out / "disturbance_no_recovery", pool, on_progress=show)
            baseline = run.rows
            failed += len(run.failed)
    finally:
        pool.close()
    wall_s = time.perf_counter() - started

    print()
    print(metrics_table(rows, config.settings))
    print()
    print(conditions_table(rows, conditions))
    print()
    for line in name_value_lines(rows, conditions):
        print(line)
    for name in conditions:
        for kind, count in feedback_kind_counts(rows, name).items():
            print(f"feedback_{kind}_{name.replace('+', '_')}: {count}")
    if baseline:
        print(f"tse_disturbance_no_recovery: {summarise(baseline, 'disturbance').tse:.3f}")
    for name, cpu_s in CPU_S.items():
        print(f"cpu_time_s_{name.replace('+', '_')}: {cpu_s:.1f}")
    if clean_wall_s is not None:
        print(f"clean_wall_time_s: {clean_wall_s:.1f}")
        if "clean" in CPU_S:
            # What the clean run takes on the workers' cores when no one else uses them.
            print(f"clean_cpu_bound_wall_s: {CPU_S['clean'] / pool.workers:.1f}")
    print(f"load_average_1min: {os.getloadavg()[0]:.2f}")
    print(f"wall_time_s: {wall_s:.1f}  ({pool.name} x{pool.workers}, {failed} failed)")
    misses = targets(rows, conditions, clean_wall_s)
    if wall_s > BENCH_TIME_LIMIT_S:
        misses.append(f"bench {wall_s:.0f} s > {BENCH_TIME_LIMIT_S:.0f} s")
    print("targets: " + ("met" if not misses else "NOT met: " + "; ".join(misses)))

    reference = thesis_csv()
    clean = args.out / "clean" / "results.csv"
    if not reference.is_file() or not clean.is_file():
        print(f"no comparison: thesis data not found at {reference} (set LERACS_DATA_DIR) or no clean run")
        return 1 if failed else 0
    from leracs.experiments.report import write_report

    report = write_report([("thesis", read_results(reference)), ("leracs", read_results(clean))], args.out / "report")
    print(f"comparison report: {report} and {report.with_suffix('.html')}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
