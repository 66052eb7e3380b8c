"""The AI persona experiment offline: profile personas, the offline planner, the simulated FR3.

Run as ``MUJOCO_GL=egl .venv/bin/python bench/personas.py [--personas 5] [--settings simple]
[--camera top] [--out DIR]``. It runs ``leracs experiment personas`` with the offline
profile personas (recorded instructions of thesis Table 6 on the simple setting; composed
ones elsewhere) against real sessions (perception on the simulated table, the
``symbolic`` planner), prints

    <category>  task conversion V%  environment conversion V%  (n trials)
    all         task conversion V%  ...
    plan_tries: V  first_plan: V           plans shown until the approved one; first plan approved and right
    plan_tries_<category>: V  first_plan_<category>: V
    feedback_<kind>: N                     the personas' turns on a plan by kind (approve, answer,
                                           destination, ..., restate, other)
    wall_s: V                              the whole run, persona generation included

and exits with status 1 when the task conversion of any category is at or below the
thesis's best (64.29%, thesis Table 4) or the run takes 5 minutes or more (for 5 personas
x the 10 simple scenarios on 2 cores).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from leracs.experiments.personas.rows import PersonaRow, feedback_kind_counts
from leracs.experiments.personas.runner import (
    THESIS_TASK_CONVERSION,
    PersonaRunConfig,
    category_rates,
    rates_text,
    run_experiment,
)

BUDGET_S = 300.0


def feedback_lines(rows: Sequence[PersonaRow]) -> list[str]:
    """``name: value`` lines of the plan tries, the first plan and the turns by kind."""
    ran = [r for r in rows if not r.failed]
    if not ran:
        return []
    lines = [
        f"plan_tries: {statistics.fmean(r.plan_tries for r in ran):.2f}",
        f"first_plan: {statistics.fmean(r.first_plan for r in ran):.3f}",
    ]
    for category in dict.fromkeys(r.category for r in ran):
        mine = [r for r in ran if r.category == category]
        lines.append(f"plan_tries_{category}: {statistics.fmean(r.plan_tries for r in mine):.2f}")
        lines.append(f"first_plan_{category}: {statistics.fmean(r.first_plan for r in mine):.3f}")
    lines += [f"feedback_{kind}: {count}" for kind, count in feedback_kind_counts(ran).items()]
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--personas", type=int, default=5)
    parser.add_argument("--settings", default="simple")
    parser.add_argument("--camera", default="top", help="snapshot camera: top or wrist")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="keep the run here (default: a temporary folder)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="leracs-personas-") as scratch:
        out = args.out or Path(scratch) / "personas"
        config = PersonaRunConfig(
            out=out,
            personas=args.personas,
            settings=tuple(s.strip() for s in args.settings.split(",") if s.strip()),
            camera=args.camera,
            seed=args.seed,
            report=args.out is not None,
        )
        summary = run_experiment(config)
    print(rates_text(summary.rows))
    for line in feedback_lines(summary.rows):
        print(line)
    print(f"wall_s: {summary.wall_s:.1f}")
    best = THESIS_TASK_CONVERSION[1]
    slow = summary.wall_s >= BUDGET_S and args.personas <= 5 and config.settings == ("simple",)
    behind = [c for c, (_env, task, _n) in category_rates(summary.rows).items() if task <= best]
    if behind:
        print(f"task conversion at or below the thesis's best ({best:.2%}): {', '.join(behind)}")
    if slow:
        print(f"the run took {summary.wall_s:.0f} s; the budget is {BUDGET_S:.0f} s")
    return 1 if behind or slow or any(r.failed for r in summary.rows) else 0


if __name__ == "__main__":
    sys.exit(main())
