"""The thesis's primitives on the simulated Franka, through the executor (issue: robot execution)."""

from __future__ import annotations

import numpy as np
import pytest

from leracs.robot import StepStatus
from leracs.robot.markers import GroundTruthMarkers
from leracs.robot.primitives import DIRECTION_VECTORS
from tests.robot.sim_plans import pick_place, run_plan

BLOCKS = {"simple": ["3", "4"], "complex": ["3", "4", "5", "0"]}
CASES = ["2", "1"]
TRIALS = 40


@pytest.mark.parametrize("setting", ["simple", "complex"])
def test_pick_and_place_every_block_into_every_case(setting: str) -> None:
    blocks = BLOCKS[setting]
    successes, failures = 0, []
    for trial in range(TRIALS):
        block = blocks[trial % len(blocks)]
        case = CASES[(trial // len(blocks)) % 2]
        run = run_plan(setting, 100 + trial, [*pick_place(block, case), "move_camera_state_low()"])
        state = run.state(int(block))
        case_entity = run.environment.by_marker(case)
        ok = run.result.ok and state == f"inside_something({case_entity})"
        successes += ok
        if not ok:
            failures.append((trial, block, case, state, run.result.failure))
        run.world.close()
    rate = successes / TRIALS
    print(f"{setting}: pick-and-place success {rate:.3f} over {TRIALS} trials")
    assert rate >= 0.95, failures


def test_tower_of_two_blocks() -> None:
    run = run_plan("simple", 7, [*pick_place("4", "3"), "move_camera_state_low()"])
    assert run.result.ok, run.result.failure
    assert run.state(4) == 'on_something(<red_cube(marker_id:"3")>)'
    assert np.linalg.norm(run.position(4)[:2] - run.position(3)[:2]) < 0.015


def test_both_rectangles_stand_in_one_case() -> None:
    run = run_plan("complex", 5, [*pick_place("5", "1"), *pick_place("0", "1"), "move_camera_state_low()"])
    assert run.result.ok, run.result.failure
    for rectangle in (5, 0):
        assert run.state(rectangle) == 'inside_something(<blue_case(marker_id:"1")>)'
        # Still standing: the 9 cm side is vertical.
        _, quat = run.world.object_pose(run.world.layout.by_marker(rectangle))
        w, x, y, z = quat
        up = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
        assert up[2] > 0.95


@pytest.mark.parametrize("direction", ["forward", "backward", "left", "right"])
def test_push_moves_5_cm(direction: str) -> None:
    run0 = run_plan("simple", 3, [])
    start = run0.position(3)
    run0.world.close()
    run = run_plan("simple", 3, ['move_to_marker("3")', 'grasp("open")', f'push("3", "{direction}")'])
    assert run.result.ok, run.result.failure
    moved = (run.position(3) - start)[:2]
    assert np.linalg.norm(moved - 0.05 * DIRECTION_VECTORS[direction]) < 0.01


def test_push_list_chains() -> None:
    run0 = run_plan("simple", 0, [])
    start = run0.position(4)
    run0.world.close()
    run = run_plan("simple", 0, ['move_to_marker("4")', 'grasp("open")', 'push("4", ["right", "right"])'])
    assert run.result.ok, run.result.failure
    assert np.linalg.norm((run.position(4) - start)[:2] - np.array([0.0, -0.10])) < 0.015


def test_hand_over_holds_the_object_out() -> None:
    run = run_plan("simple", 2, ['move_to_marker("3")', 'grasp("open")', 'pick("3")', "hand_over()"])
    assert run.result.ok, run.result.failure
    assert run.state(3) == "inside_hand()"
    assert np.linalg.norm(run.robot.tcp_pose().position_m - run.context.config.hand_over) < 0.01


def test_fuse_rack_case_application() -> None:
    steps = [
        'move_to_marker("0")',
        'opendrawer("0")',
        'move_to_marker("4")',
        'opendrawer("4")',
        *pick_place("2", "0"),
        'grasp("open")',
        "move_camera_state_low()",
    ]
    run = run_plan("fuse_rack", 0, steps)
    assert run.result.ok, run.result.failure
    assert run.state(0) == "open()" and run.state(4) == "open()"
    assert run.state(2) == 'inside_something(<fuse_holder(marker_id:"0")>)'


# ---- failures are failed steps with a reason, not traces ---------------------------------
def test_unknown_marker() -> None:
    run = run_plan("simple", 0, ['move_to_marker("7")'])
    assert run.result.failure is not None and run.result.failure.reason == "unknown_marker"


def test_unreachable_pose() -> None:
    run = run_plan("simple", 0, [])
    markers = GroundTruthMarkers(run.world).markers()
    far = markers["3"].moved_to(np.array([0.79, 0.44, 0.60]))
    run.world.close()
    run = run_plan("simple", 0, ['move_to_marker("3")'], markers={**markers, "3": far})
    assert run.result.failure is not None and run.result.failure.reason in {"unreachable", "outside_workspace"}


def test_grasp_failed_when_the_object_is_not_where_the_map_says() -> None:
    run = run_plan("simple", 0, [])
    markers = GroundTruthMarkers(run.world).markers()
    empty = markers["3"].moved_to(markers["3"].position_m + np.array([0.0, 0.12, 0.0]))
    run.world.close()
    run = run_plan("simple", 0, pick_place("3", "2"), markers={**markers, "3": empty})
    failure = run.result.failure
    assert failure is not None and failure.reason == "grasp_failed" and 'pick("3")' in failure.call
    assert not run.robot.gripper_state().is_grasped


def test_dropped_object() -> None:
    worlds: list[object] = []

    def knock_out(event):  # type: ignore[no-untyped-def]
        # Right after the pick, take the block out of the hand.
        if event.status is StepStatus.DONE and event.call.startswith("pick"):
            world = worlds[0]
            world.set_object_pose(world.layout.by_marker(3), np.array([0.35, -0.30, 0.0225]))  # type: ignore[attr-defined]

    from leracs.robot import ExecutionContext, Executor
    from leracs.robot.mujoco_robot import MujocoRobot
    from leracs.scene.settings import make_layout
    from leracs.sim import World

    world = World.from_layout(make_layout("simple", 0))
    worlds.append(world)
    ctx = ExecutionContext(robot=MujocoRobot(world), source=GroundTruthMarkers(world))
    result = Executor(ctx).run(["all_update()", "init_constraints()", *pick_place("3", "2")], on_event=knock_out)
    failure = result.failure
    assert failure is not None and failure.reason == "dropped" and failure.call == 'move_to_marker("2")'
    assert ctx.held is None


def test_collision_is_reported() -> None:
    run = run_plan("simple", 0, [])
    markers = GroundTruthMarkers(run.world).markers()
    case = markers["2"]
    # Claim block 3 stands on the case's wall: the hand comes down onto the wall.
    on_wall = markers["3"].moved_to(case.position_m + np.array([0.0, 0.072, 0.02]))
    run.world.close()
    run = run_plan(
        "simple", 0, ['move_to_marker("3")', 'grasp("open")', 'pick("3")'], markers={**markers, "3": on_wall}
    )
    failure = run.result.failure
    assert failure is not None and failure.reason in {"collision", "grasp_failed"}
    assert failure.status is StepStatus.FAILED and failure.message


@pytest.mark.parametrize("offset_m", [(0.0, 0.012), (0.0, -0.012), (0.012, 0.0)])
def test_a_cube_off_the_fingers_centre_is_still_grasped(offset_m: tuple[float, float]) -> None:
    """A stored position 12 mm off (a camera a degree out): the first finger stalls on the
    cube, the squeeze slides it onto the second, and the grasp holds it, as on the real hand."""
    import dataclasses

    from leracs.robot import ExecutionContext, Executor
    from leracs.session.rig import SimRigConfig
    from leracs.session.sim_rig import SimRig

    rig = SimRig.create(SimRigConfig(setting="simple", seed=990321, markers="ground_truth"))
    try:
        truth = GroundTruthMarkers(rig.world)

        class Off:
            def markers(self):  # type: ignore[no-untyped-def]
                out = dict(truth.markers())
                out["4"] = dataclasses.replace(out["4"], position_m=out["4"].position_m + np.array([*offset_m, 0.0]))
                return out

        steps = ["all_update()", "init_constraints()", 'move_to_marker("4")', 'grasp("open")', 'pick("4")']
        result = Executor(ExecutionContext(rig.robot, Off())).run(steps)
        assert result.ok, result.failure
        assert rig.robot.gripper_state().is_grasped
    finally:
        rig.close()
