"""The hand's footprint at a grasp, and plans ordered so that the hand can reach down."""

from __future__ import annotations

import math
from typing import cast

import numpy as np
import pytest

from leracs.experiments.scenarios import predicted_outcome, scenario
from leracs.planning.forward import PredictedWorld
from leracs.planning.symbolic import SymbolicPlanner
from leracs.planning.symbolic.hand import first_blocked, grasp_yaw_rad, pick_blockers
from leracs.robot.base import Robot
from leracs.robot.context import ExecutionContext
from leracs.robot.markers import MarkerInfo, StaticMarkers
from leracs.robot.primitives import REGISTRY
from leracs.scene.entities import Entity
from leracs.scene.environment import table_environment
from leracs.scene.footprint import Footprint
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind

from .helpers import scene
from .test_planner import assert_well_formed

PLANNER = SymbolicPlanner()
#: The validation run's complex scenario 10, trial 4: pick("3") was blocked by the yellow
#: rectangle 13 cm away, whichever way the hand turned.
BLOCKED_SEED = 844036


def block(marker_id: str, kind: ObjectKind, x: float, y: float, yaw: float = 0.0) -> MarkerInfo:
    size = DEFAULT_SIZE_M[kind]
    z = 0.006 if kind.container else size[2]
    return MarkerInfo(marker_id, np.array([x, y, z]), yaw, kind, size)


def test_the_grasp_yaw_is_the_robots_own_choice() -> None:
    _, markers = scene("complex", BLOCKED_SEED)
    context = ExecutionContext(robot=cast(Robot, None), source=StaticMarkers({}), markers=dict(markers))
    for key, info in markers.items():
        assert grasp_yaw_rad(info, markers) == context.grasp_yaw(info), key


def test_rectangles_overlap_by_separating_axes() -> None:
    a = Footprint.box(np.array([0.0, 0.0]), (0.02, 0.10), 0.0)
    assert a.overlaps(Footprint.box(np.array([0.0, 0.11]), (0.0225, 0.0225), 0.0))
    assert not a.overlaps(Footprint.box(np.array([0.0, 0.13]), (0.0225, 0.0225), 0.0))
    # Turned by 45 degrees its corner reaches 3.2 cm: still clear at 13.3 cm, not with a 2 cm margin.
    turned = Footprint.box(np.array([0.0, 0.133]), (0.0225, 0.0225), math.pi / 4)
    assert not a.overlaps(turned) and a.overlaps(turned, margin_m=0.02)


def test_a_tall_neighbour_blocks_the_descent_and_a_low_one_does_not() -> None:
    cube = block("3", ObjectKind.CUBE, 0.50, 0.0)
    # The robot turns the finger axis towards the farther neighbour; a rectangle 12 cm out
    # along that axis reaches under the palm, a cube there only comes near the fingertips.
    for kind, expected in ((ObjectKind.RECTANGLE, True), (ObjectKind.CUBE, False)):
        markers = {"3": cube, "5": block("5", kind, 0.50, 0.12), "4": block("4", ObjectKind.CUBE, 0.40, 0.0)}
        world = PredictedWorld.start(markers)
        assert bool(pick_blockers(world, "3")) is expected, kind
    # Once the rectangle is in a case, the hand has room.
    markers = {
        "3": cube,
        "5": block("5", ObjectKind.RECTANGLE, 0.50, 0.12),
        "4": block("4", ObjectKind.CUBE, 0.40, 0.0),
        "2": block("2", ObjectKind.CASE, 0.65, -0.20),
    }
    calls = REGISTRY.parse_all(['pick("5")', 'place("2")', 'pick("3")', 'place("2")'])
    assert first_blocked(calls, markers) is None
    blocked = first_blocked(REGISTRY.parse_all(['pick("3")', 'place("2")']), markers)
    assert blocked is not None and blocked.index == 0 and blocked.blockers == ("5",)


def test_the_validation_failure_is_seen_and_ordered_away() -> None:
    env, markers = scene("complex", BLOCKED_SEED)
    assert pick_blockers(PredictedWorld.start(markers), "3") == ["5"]
    row = scenario("complex", 10)
    plan = PLANNER.plan(row.textual_instruction, env, markers)
    assert_well_formed(plan)
    steps = plan.task_cohesion.task_sequence
    assert first_blocked(REGISTRY.parse_all(steps), markers) is None
    assert steps.index('pick("5")') < steps.index('pick("3")')
    assert "too close to the red cube" in plan.instruction_summary
    assert row.textual_goal.check(predicted_outcome(plan, markers)).ok


def test_a_neighbour_the_goal_leaves_alone_is_stacked_aside_not_boxed() -> None:
    # Complex seed 31: the green rectangle stands 11 cm beside the red cube; sorting the
    # blocks by colour must not put a rectangle into a case (the thesis's "only" the blocks).
    env, markers = scene("complex", 31)
    row = scenario("complex", 5)
    plan = PLANNER.plan(row.textual_instruction, env, markers)
    assert_well_formed(plan)
    assert first_blocked(REGISTRY.parse_all(plan.task_cohesion.task_sequence), markers) is None
    green = plan.environment_after.state_of('<green_rectangle(marker_id:"0")>')
    assert green is not None and green.kind.value == "on_something" and "case" not in str(green)
    assert row.textual_goal.check(predicted_outcome(plan, markers)).ok


def test_an_object_is_pushed_clear_of_a_tall_neighbour_before_the_pick() -> None:
    red, blue = Entity(name="red_cube", marker_id="3"), Entity(name="blue_cube", marker_id="4")
    tall, box = Entity(name="yellow_rectangle", marker_id="5"), Entity(name="red_case", marker_id="2")
    env = table_environment([red, blue, tall, box])
    markers = {
        "3": block("3", ObjectKind.CUBE, 0.50, 0.0),
        "5": block("5", ObjectKind.RECTANGLE, 0.615, 0.0),
        "4": block("4", ObjectKind.CUBE, 0.50, 0.10),
        "2": block("2", ObjectKind.CASE, 0.62, -0.22),
    }
    # The robot turns the fingers towards the rectangle (the cube beside is nearer), so the
    # palm comes down on it; the goal leaves the rectangle alone, so the cube moves instead.
    assert pick_blockers(PredictedWorld.start(markers), "3") == ["5"]
    plan = PLANNER.plan("put the red cube in the red case", env, markers)
    assert_well_formed(plan)
    steps = plan.task_cohesion.task_sequence
    push = next(i for i, step in enumerate(steps) if step.startswith('push("3"'))
    assert push < steps.index('pick("3")') and 'pick("5")' not in steps
    assert first_blocked(REGISTRY.parse_all(steps), markers) is None
    assert "I first push the red cube" in plan.instruction_summary


def test_a_block_boxed_in_by_a_touching_block_is_freed_by_moving_the_tall_one_away_from_both() -> None:
    """The red cube touches the blue cube on one side and has a tall rectangle 11 cm off
    on the other axis: each grasp is blocked by one of them, and the blue cube's own pick
    by the red cube. The rectangle moves first, and not onto the blue cube (a tower there
    would block the hand in turn)."""
    red, blue = Entity(name="red_cube", marker_id="3"), Entity(name="blue_cube", marker_id="4")
    tall, case = Entity(name="yellow_rectangle", marker_id="5"), Entity(name="blue_case", marker_id="1")
    env = table_environment([red, blue, tall, case])
    markers = {
        "3": block("3", ObjectKind.CUBE, 0.45, 0.22, 0.38),
        "4": block("4", ObjectKind.CUBE, 0.45 - 0.046, 0.22 - 0.016, 0.38),
        "5": block("5", ObjectKind.RECTANGLE, 0.395, 0.31, 0.8),
        "1": block("1", ObjectKind.CASE, 0.62, -0.20, -0.2),
    }
    world = PredictedWorld.start(markers)
    assert pick_blockers(world, "3") and pick_blockers(world, "3", grasp_yaw_rad(markers["3"], markers) + math.pi / 2)
    plan = PLANNER.plan("give me one of the blocks", env, markers)
    assert_well_formed(plan)
    steps = plan.task_cohesion.task_sequence
    assert steps.index('pick("5")') < steps.index('pick("3")') < steps.index("hand_over()")
    assert 'place("4")' not in steps
    assert first_blocked(REGISTRY.parse_all(steps), markers) is None


@pytest.mark.parametrize("seed", [BLOCKED_SEED])
def test_the_reordered_plan_runs_in_the_simulator(seed: int) -> None:
    from leracs.experiments.validation import GoalCheck, TableView
    from leracs.robot import ExecutionContext, Executor
    from leracs.robot.markers import GroundTruthMarkers
    from leracs.robot.mujoco_robot import MujocoRobot
    from leracs.scene.settings import make_layout
    from leracs.sim import World

    world = World.from_layout(make_layout("complex", seed))
    try:
        markers = GroundTruthMarkers(world).markers()
        env = world.ground_truth_environment()
        row = scenario("complex", 10)
        plan = PLANNER.plan(row.textual_instruction, env, markers)
        goal = GoalCheck(row.textual_goal, TableView(world))
        run = Executor(ExecutionContext(MujocoRobot(world), GroundTruthMarkers(world))).run(
            list(plan.task_cohesion.task_sequence)
        )
        assert run.ok and goal(world)[0], (run.failure, goal(world)[1])
    finally:
        world.close()
