"""Speed of the plan checker and the reply parser, the two steps between a model and the arm.

Run as ``.venv/bin/python bench/planning.py [--repeats N]``. It prints

    check_ms: V ms     median time of check_plan on one 20-step plan (complex setting)
    parse_ms: V ms     median time of parse_task_plan on one model reply (averaged over
                       a fenced JSON reply with prose, a Python-style dict and the
                       thesis's escaped-quote form)
    render_ms: V ms    median time to render the decomposer's six-turn conversation

and exits with status 1 when the checker takes 1 ms or more per 20-step plan (its budget).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from functools import partial

from leracs.planning import prompts
from leracs.planning.check import check_plan
from leracs.planning.plan import TaskCohesion, TaskPlan, parse_task_plan
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment, table_environment
from leracs.scene.settings import make_layout

CHECK_BUDGET_MS = 1.0


def twenty_step_plan(environment: Environment) -> TaskPlan:
    """Three blocks into cases, a push, and the camera pose: 20 steps."""
    steps = ["all_update()", "init_constraints()"]
    for block, case in (("3", "2"), ("4", "1"), ("5", "2")):
        steps += [
            f'move_to_marker("{block}")',
            'grasp("open")',
            f'pick("{block}")',
            f'move_to_marker("{case}")',
            f'place("{case}")',
        ]
    steps += ['move_to_marker("0")', 'push("0", ["left", "left"])', "move_camera_state_low()"]
    assert len(steps) == 20
    plan = TaskPlan(
        task_cohesion=TaskCohesion(task_sequence=steps, step_instructions=[f"step {s}" for s in steps], object_name=[]),
        environment_before=environment,
        environment_after=environment,
        instruction_summary="sort three blocks and push the green rectangle",
    )
    predicted = check_plan(plan, environment).predicted_after
    return plan.model_copy(update={"environment_after": predicted})


def replies(plan: TaskPlan) -> list[str]:
    fenced = f"Here is the plan:\n\n```json\n{prompts.pretty_json(plan.to_thesis_dict())}\n```\n\nAnything else?"
    python_style = plan.dumps().replace('"', "'").replace("\\'", '"').replace(": ''", ": None")
    escaped = "'''\n" + plan.dumps() + "\n'''"
    return [fenced, python_style, escaped]


def median_ms(work: Callable[[], object], repeats: int) -> float:
    work()  # warm up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=300)
    args = parser.parse_args()
    environment = table_environment([s.entity for s in make_layout("complex", 0).objects])
    markers = environment.marker_ids()
    plan = twenty_step_plan(environment)
    result = check_plan(plan, environment, REGISTRY, markers)
    if not result.ok or len(result.calls) != 20:
        print(f"bench plan does not pass the check: {result.issues}", file=sys.stderr)
        return 1
    texts = replies(plan)
    for text in texts:
        if parse_task_plan(text).task_cohesion.task_sequence != plan.task_cohesion.task_sequence:
            print("a bench reply does not parse back to the plan", file=sys.stderr)
            return 1

    check_ms = median_ms(lambda: check_plan(plan, environment, REGISTRY, markers), args.repeats)
    parse_ms = statistics.mean(median_ms(partial(parse_task_plan, text), args.repeats) for text in texts)
    render_ms = median_ms(
        lambda: [*prompts.decomposer_setup(REGISTRY), prompts.decomposer_query(environment, "x")],
        max(10, args.repeats // 10),
    )
    print(f"check_ms: {check_ms:.3f} ms")
    print(f"parse_ms: {parse_ms:.3f} ms")
    print(f"render_ms: {render_ms:.3f} ms")
    print(f"# per 20-step plan (complex setting), per reply ({len(texts)} forms); median of {args.repeats}")
    if check_ms >= CHECK_BUDGET_MS:
        print(
            f"check_plan takes {check_ms:.3f} ms per 20-step plan; the budget is {CHECK_BUDGET_MS} ms", file=sys.stderr
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
