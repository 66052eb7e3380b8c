"""Planning time of the offline (``symbolic``) planner.

Prints ``plan_ms: V ms``, the mean time to plan one of the 20 textual instructions of
thesis Tables 2-3 (over layout seeds 0-4), and ``plan_ms_6``, ``plan_ms_12``,
``plan_ms_24``: the mean over a few instructions on synthetic scenes of 6, 12 and 24
objects. Times are wall clock after the one-off start (importing unified-planning,
printed as ``warm_up_ms``), on the machine that runs it; the ``*_cpu`` lines give the
process CPU time of the same plans, which a busy machine does not inflate. Every thesis
plan is also judged by its scenario's predicate; misses are reported.

    .venv/bin/python bench/offline_planner.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

from leracs.experiments.scenarios import predicted_outcome, scenarios
from leracs.planning.symbolic import SymbolicPlanner, markers_from_layout
from leracs.planning.symbolic.synthetic import synthetic_layout
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment, table_environment
from leracs.scene.layout import Layout
from leracs.scene.settings import make_layout

SYNTHETIC_INSTRUCTIONS = (
    "Sort the blocks in the cases by colour",
    "Give me the blue block",
    "Put the blue rectangle on top of the blue block",
    "Put one of the rectangles in one of the cases",
    "Sort the blue block in the red case and the blue rectangle in the blue case",
)


def environment_of(layout: Layout) -> Environment:
    states: dict[Entity, State] = {
        s.entity: State(kind=StateKind.CLOSED) for s in layout.objects if s.name == "fuse_holder"
    }
    return table_environment([s.entity for s in layout.objects], states)


def timed(
    planner: SymbolicPlanner, text: str, env: Environment, markers: MarkerMap, repeats: int
) -> tuple[float, float]:
    """Mean wall-clock and CPU milliseconds of planning *text*."""
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        planner.plan(text, env, markers)
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return 1e3 * statistics.mean(wall), 1e3 * statistics.mean(cpu)


def report(name: str, times: list[tuple[float, float]]) -> None:
    wall, cpu = [t[0] for t in times], [t[1] for t in times]
    print(f"{name}: {statistics.mean(wall):.1f} ms")
    print(f"{name}_max: {max(wall):.1f} ms")
    print(f"{name}_cpu: {statistics.mean(cpu):.1f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="plans per instruction and scene")
    args = parser.parse_args()
    planner = SymbolicPlanner()
    start = time.perf_counter()
    planner.warm_up()
    print(f"warm_up_ms: {1e3 * (time.perf_counter() - start):.0f} ms")

    thesis: list[tuple[float, float]] = []
    failures = 0
    for row in scenarios():
        if row.setting == "fuse_rack":
            continue
        for seed in range(5):
            layout = make_layout(row.setting, seed)
            env, markers = environment_of(layout), markers_from_layout(layout)
            thesis.append(timed(planner, row.textual_instruction, env, markers, args.repeats))
            plan = planner.plan(row.textual_instruction, env, markers)
            if plan.question or not row.textual_goal.check(predicted_outcome(plan, markers)).ok:
                failures += 1
    report("plan_ms", thesis)
    print(f"thesis_plans_missing_the_goal: {failures} of {len(thesis)}")

    for n in (6, 12, 24):
        layout = synthetic_layout(n)
        env, markers = environment_of(layout), markers_from_layout(layout)
        times = [timed(planner, text, env, markers, args.repeats) for text in SYNTHETIC_INSTRUCTIONS]
        asked = sum(bool(planner.plan(text, env, markers).question) for text in SYNTHETIC_INSTRUCTIONS)
        report(f"plan_ms_{n}", times)
        if asked:
            print(f"plan_{n}_questions: {asked} of {len(SYNTHETIC_INSTRUCTIONS)}")


if __name__ == "__main__":
    main()
