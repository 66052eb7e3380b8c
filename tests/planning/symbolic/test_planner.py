"""The symbolic planner end to end: instruction -> verified TaskPlan, judged by the scenarios."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from leracs.experiments.scenarios import predicted_outcome, scenario, scenarios
from leracs.planning.check import check_plan
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import Planner, PlannerOptions
from leracs.planning.symbolic import Goal, SymbolicPlanner, markers_from_layout, plan_from_goal
from leracs.planning.symbolic.planner import symbolic_planner
from leracs.planning.symbolic.synthetic import synthetic_layout
from leracs.robot.calls import read_call
from leracs.robot.dryrun import dry_run
from leracs.robot.primitives import REGISTRY
from leracs.scene.entities import State, StateKind
from leracs.scene.environment import table_environment

from .helpers import PRIMITIVES_OF_THE_REGISTRY, persona_file, scene

PLANNER = SymbolicPlanner()
SEEDS = range(5)


def names(plan: TaskPlan) -> list[str]:
    return [read_call(step)[0] for step in plan.task_cohesion.task_sequence]


def assert_well_formed(plan: TaskPlan) -> None:
    """Thesis pattern, registry primitives only, checker clean, environment_after from the dry run."""
    steps = plan.task_cohesion.task_sequence
    assert steps[:2] == ["all_update()", "init_constraints()"]
    assert steps[-1] in ("move_camera_state_low()", "hand_over()")
    assert set(names(plan)) <= PRIMITIVES_OF_THE_REGISTRY
    assert len(plan.task_cohesion.step_instructions) == len(steps)
    report = check_plan(plan, plan.environment_before)
    assert report.ok, report.report()
    assert not report.differences, report.report()
    after = dry_run(REGISTRY.parse_all(steps), plan.environment_before, REGISTRY).environment_after
    assert after is not None and after.same_as(plan.environment_after, case_on_equals_inside=False)
    for index, step in enumerate(steps):
        if step.startswith("pick("):
            assert steps[index - 2 : index] == [f"move_to_marker({step[5:]}", 'grasp("open")']


@pytest.mark.parametrize("row", scenarios(), ids=lambda s: s.key)
def test_every_textual_instruction_reaches_its_goal_on_five_seeds(row) -> None:  # type: ignore[no-untyped-def]
    for seed in SEEDS:
        env, markers = scene(row.setting, seed)
        plan = PLANNER.plan(row.textual_instruction, env, markers)
        assert plan.question == "", (seed, plan.question)
        assert plan.environment_before == env
        assert_well_formed(plan)
        verdict = row.textual_goal.check(predicted_outcome(plan, markers))
        assert verdict.ok, (seed, verdict.reason, plan.task_cohesion.task_sequence)


def test_persona_instructions_reach_the_goal_instruction(capsys: pytest.CaptureFixture[str]) -> None:
    path = persona_file()
    if not path.is_file():
        pytest.skip(f"persona instructions not found at {path}; set LERACS_DATA_DIR")
    rows = list(csv.DictReader(path.open(encoding="utf-8"), delimiter="\t"))
    assert len(rows) == 50
    reached = asked = 0
    for index, row in enumerate(rows):
        seed = index % 5
        env, markers = scene("simple", seed)
        plan = PLANNER.plan(row["instruction"], env, markers)
        goal = scenario("simple", int(row["scenario"])).goal
        if goal.check(predicted_outcome(plan, markers)).ok:
            reached += 1
            assert_well_formed(plan)
        else:
            # not reached: the plan asks instead of doing something else
            assert plan.question and plan.task_cohesion.task_sequence == [], row["instruction"]
            asked += 1
    rate = reached / len(rows)
    with capsys.disabled():
        print(f"\npersona instructions (simple): goal reached {reached}/{len(rows)} = {rate:.0%}, asked {asked}")
    assert rate >= 0.9


def test_the_fuse_rack_case_gives_the_fig22_plan() -> None:
    env, markers = scene("fuse_rack", 0)
    plan = PLANNER.plan(
        "Can you prepare the fuse holders and then place the dummy fuse in the middle holder", env, markers
    )
    assert plan.task_cohesion.task_sequence == [
        "all_update()",
        "init_constraints()",
        'move_to_marker("0")',
        'opendrawer("0")',
        'move_to_marker("4")',
        'opendrawer("4")',
        'move_to_marker("2")',
        'grasp("open")',
        'pick("2")',
        'move_to_marker("0")',
        'place("0")',
        "move_camera_state_low()",
    ]
    after = plan.environment_after
    assert str(after.state_of('<fuse_holder(marker_id:"0")>')) == "open()"
    assert str(after.state_of('<fuse_holder(marker_id:"4")>')) == "open()"
    assert str(after.state_of('<dummy_fuse(marker_id:"2")>')) == 'inside_something(<fuse_holder(marker_id:"0")>)'
    assert plan.task_cohesion.step_instructions[3] == "open the fuse holder (marker 0) by pulling out its drawer."


def test_step_instructions_read_like_the_thesis() -> None:
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("Place the red block on top of the yellow rectangle.", env, markers)
    assert plan.task_cohesion.step_instructions == [
        "update the marker and world positions.",
        "initialize constraints.",
        "move the end-effector to the red cube.",
        "open the gripper.",
        "pick the red cube by grasping with the end-effector.",
        "move the end-effector to the yellow rectangle.",
        "place the red cube on the yellow rectangle by releasing with the end-effector.",
        "move the end-effector to the low camera position.",
    ]
    assert plan.task_cohesion.object_name == ['<red_cube(marker_id:"3")>', '<yellow_rectangle(marker_id:"5")>']
    assert plan.instruction_summary == "Stack the red cube on the yellow rectangle."


@pytest.mark.parametrize(
    "text",
    [
        "crush the red cube",
        "Make a full rotation with the blue cube",
        "Give me the block",
        "dance for me",
        "wiggle the red cube",
    ],
)
def test_impossible_or_ambiguous_instructions_ask_and_invent_nothing(text: str) -> None:
    env, markers = scene("simple", 1)
    plan = PLANNER.plan(text, env, markers)
    assert plan.task_cohesion.task_sequence == []
    assert plan.question.strip()
    assert plan.environment_after == env


def test_a_refused_part_is_reported_and_the_rest_planned() -> None:
    env, markers = scene("simple", 2)
    plan = PLANNER.plan("Put the red cube into the red case, then crush the blue cube", env, markers)
    assert_well_formed(plan)
    assert "crush" in plan.question
    assert "crush" not in " ".join(plan.task_cohesion.task_sequence)


def test_a_wrong_marker_id_is_reported_in_the_summary() -> None:
    env, markers = scene("simple", 0)
    plan = PLANNER.plan("Hey robot, can you please give me the red block with the number '1' on it?", env, markers)
    assert plan.task_cohesion.task_sequence[-3:] == ['grasp("open")', 'pick("3")', "hand_over()"]
    assert "Marker 1 is the blue case" in plan.instruction_summary


def test_swaps_push_one_block_aside_and_both_end_in_place() -> None:
    env, markers = scene("simple", 0)
    plan = PLANNER.plan("Swap the red and the blue cube", env, markers)
    assert_well_formed(plan)
    outcome = predicted_outcome(plan, markers)
    for mover, target in (("3", "4"), ("4", "3")):
        end, start = outcome.positions_m[mover], outcome.initial_positions_m[target]
        assert max(abs(end[0] - start[0]), abs(end[1] - start[1])) <= 0.025 + 1e-9
    assert "pick" not in names(plan)


def test_what_is_in_the_way_or_in_the_hand_is_moved_first() -> None:
    env, markers = scene("simple", 0)
    red, blue = env.by_marker("3"), env.by_marker("4")
    assert red is not None and blue is not None
    stacked = env.with_states({blue: State.on(red)})
    plan = PLANNER.plan("give me the red cube", stacked, markers)
    assert_well_formed(plan)
    assert names(plan).index("pick") < names(plan).index("place")
    holding = env.with_states({red: State.held()})
    plan = PLANNER.plan("put the blue cube in the blue case", holding, markers)
    assert_well_formed(plan)
    assert names(plan)[2:6] == ["move_to_marker", "place", "move_to_marker", "grasp"]
    assert str(plan.environment_after.state_of(red)).startswith(("inside_something", "on_something(<blue_cube"))


def test_a_block_lifted_off_the_one_to_push_is_put_down_before_the_push() -> None:
    """Regression (clutter): the red cube stands on the blue cube that must be pushed; the
    plan lifted it off and would have dropped it to push. A push needs an empty hand."""
    env, markers = scene("complex", 0)
    red, blue = env.by_marker("3"), env.by_marker("4")
    assert red is not None and blue is not None
    stacked = env.with_states({red: State.on(blue)})
    markers["3"] = markers["3"].moved_to(markers["4"].position_m + np.array([0.0, 0.0, 0.045]))
    plan = PLANNER.plan("Push the blue block to the position of the yellow rectangle.", stacked, markers)
    assert_well_formed(plan)
    steps = names(plan)
    assert steps.index("pick") < steps.index("place") < steps.index("push")
    assert not str(plan.environment_after.state_of(red)).startswith("inside_hand")


@pytest.mark.parametrize(
    ("setting", "text", "last"),
    [
        ("complex", "push the green rectangle forward once, then hand me the yellow rectangle", "hand_over"),
        ("fuse_rack", "push the fuse forward once and then hand it to me", "hand_over"),
        ("simple", "push the blue cube left once, then put it in the red case", "place"),
        ("simple", "push the red cube forward, then pick up the blue cube and hold it", "pick"),
    ],
)
def test_a_push_then_a_pick_runs_the_push_first(setting: str, text: str, last: str) -> None:
    """Regression: a push and a hand-over, hold or placement after it planned nothing (the
    push's empty hand was kept as a goal to the end)."""
    env, markers = scene(setting, 0)
    plan = PLANNER.plan(text, env, markers)
    assert_well_formed(plan)
    steps = names(plan)
    assert steps.index("push") < len(steps) - 1 - steps[::-1].index(last)
    assert "pick" in steps[steps.index("push") :]


def test_a_full_case_and_an_impossible_goal_give_a_question() -> None:
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("put the cubes and the rectangles in the red case", env, markers)
    assert plan.task_cohesion.task_sequence == [] and plan.question
    plan = PLANNER.plan("put the red cube on the blue cube and the blue cube on the red cube", env, markers)
    assert plan.task_cohesion.task_sequence == [] and "cannot" in plan.question


def test_pushes_need_a_marker_map() -> None:
    env, _ = scene("simple", 0)
    plan = PLANNER.plan("Push the red block to the position of the blue block.", env, None)
    assert plan.task_cohesion.task_sequence == [] and "marker" in plan.question
    assert PLANNER.plan("Give me the red block.", env, None).question == ""


def test_llm_plus_p_plans_a_filled_goal() -> None:
    env, markers = scene("complex", 1)
    goal = Goal.model_validate(
        {
            "literals": [
                {"type": "inside", "object": ["5", "0"], "container": "1"},
                {"type": "on_top", "object": "3", "support": "4"},
            ],
            "summary": "one rectangle into the blue case and a tower",
        }
    )
    plan = plan_from_goal(goal, env, markers)
    assert_well_formed(plan)
    after = plan.environment_after
    assert str(after.state_of('<red_cube(marker_id:"3")>')) == 'on_something(<blue_cube(marker_id:"4")>)'
    assert plan.instruction_summary.startswith("One rectangle into the blue case")
    bad = plan_from_goal(Goal.model_validate({"literals": [{"type": "hand_over", "object": "9"}]}), env, markers)
    assert bad.task_cohesion.task_sequence == [] and 'marker "9"' in bad.question
    asked = plan_from_goal(Goal(question="Which case?"), env, markers)
    assert asked.question == "Which case?" and asked.task_cohesion.task_sequence == []


def test_a_large_scene_plans_only_what_the_goal_involves() -> None:
    layout = synthetic_layout(24)
    env, markers = table_environment([s.entity for s in layout.objects]), markers_from_layout(layout)
    plan = PLANNER.plan("Sort the blocks in the cases by colour", env, markers)
    assert_well_formed(plan)
    after = plan.environment_after
    inside = [o for o in after.objects if str(after.state_of(o)).startswith(StateKind.INSIDE_SOMETHING.value)]
    assert sorted(str(o) for o in inside) == sorted(
        str(o) for o in env.objects if o.kind == "cube" and o.colour in ("red", "blue", "yellow", "green")
    )


def test_the_registry_factory_gives_a_planner() -> None:
    planner = symbolic_planner(PlannerOptions())
    assert isinstance(planner, Planner) and planner.name == "symbolic"


def test_two_towers_from_the_blocks_as_in_thesis_fig17() -> None:
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("Build two towers from the blocks", env, markers)
    assert_well_formed(plan)
    after = plan.environment_after
    # Each cube on its own rectangle, the rectangles on the table (the thesis's plan).
    cubes = (("red", "3"), ("blue", "4"))
    supports = {cube: str(after.state_of(f'<{cube}_cube(marker_id:"{m}")>')) for cube, m in cubes}
    assert all("rectangle" in s for s in supports.values()) and len(set(supports.values())) == 2
    for name, m in (("yellow", "5"), ("green", "0")):
        assert str(after.state_of(f'<{name}_rectangle(marker_id:"{m}")>')) == "on_something(<table>)"
    assert names(plan).count("pick") == 2
    ask = PLANNER.plan("Build two towers from the blocks", *scene("simple", 0))
    assert ask.task_cohesion.task_sequence == [] and "how many towers" in ask.question


@pytest.mark.parametrize(
    ("text", "axis", "sign"),
    [
        ("push the red cube to the left of the blue cube", 1, 1.0),
        ("push the red cube behind the blue cube", 0, -1.0),
        ("put the red cube next to the blue cube", None, 0.0),
    ],
)
def test_beside_pushes_end_next_to_the_target(text: str, axis: int | None, sign: float) -> None:
    env, markers = scene("simple", 0)
    plan = PLANNER.plan(text, env, markers)
    assert_well_formed(plan)
    assert "pick" not in names(plan) and "push" in names(plan)
    end = np.array(predicted_outcome(plan, markers).positions_m["3"][:2])
    blue = markers["4"].position_m[:2]
    offset = end - blue
    along = int(np.argmax(np.abs(offset))) if axis is None else axis
    gap = abs(offset[along]) - 0.045  # between the two 4.5 cm cubes
    assert 0.005 <= gap <= 0.06 and abs(offset[1 - along]) <= 0.025 + 1e-9
    if axis is not None:
        assert np.sign(offset[axis]) == sign


def test_an_object_the_robot_cannot_see_is_asked_about_only_when_needed() -> None:
    env, markers = scene("complex", 0)
    unseen = {k: v for k, v in markers.items() if k != "0"}  # the green rectangle was added by feedback
    plan = PLANNER.plan("Sort the rectangles in the blue case", env, unseen)
    assert plan.task_cohesion.task_sequence == []
    assert plan.question == (
        "I cannot see marker 0 (the green rectangle); move it into view or tell me where it is."
    )
    assert "marker 0" in PLANNER.plan("Give me the green rectangle", env, unseen).question
    # Choices and everything else plan as usual, around it.
    for text in ("Give me one of the rectangles", "Put the red cube in the red case", "Sort the blocks by colour"):
        plan = PLANNER.plan(text, env, unseen)
        assert_well_formed(plan)
        assert '"0"' not in " ".join(plan.task_cohesion.task_sequence), text
        assert check_plan(plan, env, markers=list(unseen)).ok


@pytest.mark.parametrize("seed", [293354, 104, 110, 118])
def test_pushes_that_found_no_way_before(seed: int) -> None:
    # Validation / sweep seeds: a case counted as tall as the rectangle put into it, the
    # hand's box grown around turned neighbours was 3 cm too wide, the blocker search
    # looked at the last way of making room instead of the first, and two neighbours had to
    # go (seed 118: the green rectangle and the red cube).
    env, markers = scene("complex", seed)
    row = scenario("complex", 9)
    plan = PLANNER.plan(row.textual_instruction, env, markers)
    assert plan.question == ""
    assert_well_formed(plan)
    assert row.textual_goal.check(predicted_outcome(plan, markers)).ok
