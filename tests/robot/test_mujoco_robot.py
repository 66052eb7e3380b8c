"""MujocoRobot on a simulated tabletop: reaching, lifting over things, limits, grasping,
carrying, pick-and-place into a case, pushing, and failures that are errors, not hangs."""

from __future__ import annotations

import contextlib
import math
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest

from leracs.errors import UsageError
from leracs.robot.base import (
    CollisionError,
    Pose,
    Robot,
    UnreachableError,
    Workspace,
    WorkspaceError,
)
from leracs.robot.clearance import surroundings_of
from leracs.robot.markers import GroundTruthMarkers, MarkerInfo
from leracs.robot.mujoco_robot import MotionLimits, MujocoRobot, SimWorld
from leracs.robot.trajectory import quat_angle_rad
from leracs.scene.entities import State
from leracs.scene.layout import DEFAULT_SIZE_M, Layout, ObjectKind, ObjectSpec
from leracs.sim import World
from tests.robot.mujoco_world import MinimalWorld

CUBE_HALF_M = DEFAULT_SIZE_M[ObjectKind.CUBE][2] / 2


def _spec(name: str, kind: ObjectKind, colour: str, marker: int, x: float, y: float) -> ObjectSpec:
    return ObjectSpec(
        name=name,
        kind=kind,
        colour=colour,
        size_m=DEFAULT_SIZE_M[kind],
        position_m=(x, y, 0.0),
        marker_id=marker,
    )


def _layout(*objects: ObjectSpec) -> Layout:
    return Layout(setting="robot_test", seed=0, configuration="test", objects=list(objects))


#: "sim" is leracs.sim.World (gravity-compensated arm, stiffer gripper, elliptic cones);
#: "bare" is franky-sim's FR3 as shipped on a plain table (tests/robot/mujoco_world.py).
WORLD_KINDS = ("sim", "bare")


def build_world(layout: Layout, kind: str = "sim") -> SimWorld:
    if kind == "sim":
        world: SimWorld = World.from_layout(layout)
        return world
    return MinimalWorld(layout)


def body_position(world: SimWorld, spec: ObjectSpec) -> np.ndarray:
    return np.array(world.data.body(f"obj_{spec.name}_{spec.marker_id}").xpos)


def record_contacts(world: SimWorld, body: str, others: np.ndarray) -> list[float]:
    """Wrap world.step so it records the times at which *body* touches any body in the
    mask *others* (nbody,)."""
    body_id = world.model.body(body).id
    touches: list[float] = []
    step = world.step

    def recording_step(n: int = 1) -> None:
        step(n)
        d = world.data
        b1, b2 = world.model.geom_bodyid[d.contact.geom[: d.ncon]].T.reshape(2, -1)
        if np.any((b1 == body_id) & others[b2]) or np.any((b2 == body_id) & others[b1]):
            touches.append(float(d.time))

    world.step = recording_step  # type: ignore[method-assign]
    return touches


def robot_body_mask(model: mujoco.MjModel) -> np.ndarray:
    """Mask (nbody,) of the FR3's bodies (the subtree of fr3_link0): the simulator's truth
    the tests check the arm against, which the arm itself never reads."""
    mask = np.zeros(model.nbody, dtype=bool)
    mask[model.body("fr3_link0").id] = True
    for b in range(1, model.nbody):
        mask[b] |= bool(mask[model.body_parentid[b]])
    return mask


def held_body(world: SimWorld) -> int | None:
    """The body both fingers touch (the simulator's truth of what is held), or None."""
    m, d = world.model, world.data
    robot = robot_body_mask(m)
    touching: list[set[int]] = []
    for finger in ("left_finger", "right_finger"):
        fid = m.body(finger).id
        found: set[int] = set()
        for g1, g2 in d.contact.geom[: d.ncon]:
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            for mine, other in ((b1, b2), (b2, b1)):
                if mine == fid and not robot[other] and other != 0:
                    found.add(other)
        touching.append(found)
    both = touching[0] & touching[1]
    return min(both) if both else None


RED_CUBE = _spec("red_cube", ObjectKind.CUBE, "red", 3, 0.50, 0.0)


@pytest.fixture(scope="module", params=WORLD_KINDS)
def empty_robot(request: pytest.FixtureRequest) -> MujocoRobot:
    """A robot with one cube far off to the side (shared by the tests that only move)."""
    cube = _spec("red_cube", ObjectKind.CUBE, "red", 3, 0.35, 0.33)
    return MujocoRobot(build_world(_layout(cube), request.param))


@pytest.fixture(params=WORLD_KINDS)
def kind(request: pytest.FixtureRequest) -> str:
    return str(request.param)


def test_is_a_robot(empty_robot: MujocoRobot) -> None:
    assert isinstance(empty_robot, Robot)


@pytest.mark.parametrize(
    ("position", "yaw_deg"),
    [((0.45, 0.15, 0.20), 0.0), ((0.62, -0.20, 0.08), 30.0), ((0.35, 0.0, 0.45), -60.0)],
)
def test_move_to_reaches_pose(empty_robot: MujocoRobot, position: tuple[float, float, float], yaw_deg: float) -> None:
    yaw = math.radians(yaw_deg)
    # Q_DOWN followed by a yaw about the world z axis.
    quat = np.array([0.0, math.cos(yaw / 2), math.sin(yaw / 2), 0.0])
    empty_robot.move_to(Pose.at(*position, quat_wxyz=quat), approach="direct")
    pose = empty_robot.tcp_pose()
    assert np.linalg.norm(pose.position_m - np.array(position)) < 0.005
    assert quat_angle_rad(pose.quat_wxyz, quat) < math.radians(3.0)
    lo, hi = empty_robot.ik.joint_range_rad.T
    q = empty_robot.joint_positions()
    assert np.all(q >= lo - 1e-3) and np.all(q <= hi + 1e-3)


def test_home_returns_to_home_joints(empty_robot: MujocoRobot) -> None:
    empty_robot.move_to(Pose.at(0.55, 0.2, 0.10))
    empty_robot.home()
    assert np.max(np.abs(empty_robot.joint_positions() - empty_robot.home_rad)) < 0.01


def test_workspace_violation_raises_before_moving(empty_robot: MujocoRobot) -> None:
    q0, t0 = empty_robot.joint_positions(), empty_robot.data.time
    for outside in ((0.95, 0.0, 0.2), (0.5, 0.0, -0.05), (0.5, 0.6, 0.2)):
        with pytest.raises(WorkspaceError, match="outside the workspace"):
            empty_robot.move_to(Pose.at(*outside))
    assert empty_robot.data.time == t0
    assert np.allclose(empty_robot.joint_positions(), q0)


def test_unreachable_pose_raises_quickly_and_does_not_move(empty_robot: MujocoRobot) -> None:
    empty_robot.home()
    q0 = empty_robot.joint_positions()
    start = time.perf_counter()
    with pytest.raises(UnreachableError):
        # Inside the workspace box but beyond the arm's reach with the gripper down.
        empty_robot.move_to(Pose.at(0.80, 0.45, 0.02))
    assert time.perf_counter() - start < 5.0
    assert np.max(np.abs(empty_robot.joint_positions() - q0)) < 1e-3


def test_unreachable_orientation_raises() -> None:
    robot = MujocoRobot(build_world(_layout(RED_CUBE)), workspace=Workspace())
    q0 = robot.joint_positions()
    # Gripper pointing straight up at table height: the hand would be inside the table.
    up = np.array([1.0, 0.0, 0.0, 0.0])
    with pytest.raises((UnreachableError, CollisionError)):
        robot.move_to(Pose.at(0.40, -0.30, 0.03, quat_wxyz=up))
    assert np.max(np.abs(robot.joint_positions() - q0)) < 1e-3


def test_table_collision_raises(kind: str) -> None:
    robot = MujocoRobot(build_world(_layout(RED_CUBE), kind))
    # The fingertips reach ~1 cm below the TCP: 5 mm above the table they are in it.
    with pytest.raises(CollisionError, match="table"):
        robot.move_to(Pose.at(0.40, -0.25, 0.005))
    # The arm stops at the table instead of pressing through it.
    assert robot.tcp_pose().position_m[2] > 0.0


def test_T_base_camera_follows_the_hand(empty_robot: MujocoRobot) -> None:
    empty_robot.move_to(Pose.at(0.45, 0.0, 0.45))
    T = empty_robot.T_base_camera()
    R = T[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-6) and np.isclose(np.linalg.det(R), 1.0)
    # Gripper down: the camera's optical axis (OpenCV z) points down too.
    assert R[:, 2] @ np.array([0.0, 0.0, -1.0]) > 0.95
    assert np.linalg.norm(T[:3, 3] - empty_robot.tcp_pose().position_m) < 0.25


def test_T_base_camera_is_the_worlds_wrist_camera() -> None:
    world = World.from_layout(_layout(RED_CUBE))
    robot = MujocoRobot(world)
    robot.move_to(Pose.at(0.45, -0.1, 0.40, quat_wxyz=np.array([0.0, 0.97, 0.24, 0.0])))
    assert np.allclose(robot.T_base_camera(), world.T_world_camera("wrist"), atol=1e-9)


def test_lift_carries_a_held_block_over_a_case() -> None:
    cube = _spec("red_cube", ObjectKind.CUBE, "red", 3, 0.50, 0.22)
    case = _spec("blue_case", ObjectKind.CASE, "blue", 1, 0.50, 0.0)
    world = World.from_layout(_layout(cube, case))
    robot = MujocoRobot(world, limits=MotionLimits(lift_height_m=0.0))  # only the clearance rule lifts it
    assert _pick(robot, body_position(world, cube)) is True
    robot.move_to(Pose.at(0.50, 0.22, 0.06))
    # What the executor would report: the located markers and how far the block hangs.
    hang_m = robot.tcp_pose().position_m[2] - (body_position(world, cube)[2] - CUBE_HALF_M)
    robot.surroundings = surroundings_of(GroundTruthMarkers(world).markers(), "3", hang_m)
    case_body = np.zeros(world.model.nbody, dtype=bool)
    case_body[world.model.body("obj_blue_case_1").id] = True
    touches = record_contacts(world, "obj_red_cube_3", case_body)
    robot.move_to(Pose.at(0.50, -0.22, 0.06), approach="lift")
    assert not touches
    assert robot.gripper_state().is_grasped
    assert body_position(world, cube)[1] == pytest.approx(-0.22, abs=0.01)
    # Straight back at the same height the hanging block runs into the case's rim.
    with contextlib.suppress(CollisionError):
        robot.move_to(Pose.at(0.50, 0.22, 0.06))
    assert touches


def test_grasp_on_empty_air_is_false(empty_robot: MujocoRobot) -> None:
    empty_robot.move_to(Pose.at(0.45, 0.0, 0.30))
    empty_robot.open_gripper()
    assert empty_robot.gripper_state().width_m > 0.075
    assert empty_robot.grasp() is False
    state = empty_robot.gripper_state()
    assert state.width_m < 0.01 and not state.is_grasped
    empty_robot.open_gripper(0.05)
    assert abs(empty_robot.gripper_state().width_m - 0.05) < 0.003


def _pick(robot: MujocoRobot, position: np.ndarray, force_n: float = 30.0) -> bool:
    robot.open_gripper()
    above = Pose.at(position[0], position[1], 0.12)
    robot.move_to(above, approach="lift")
    robot.move_to(Pose.at(position[0], position[1], position[2]), speed=0.5)
    held = robot.grasp(force_n=force_n)
    robot.move_to(above, speed=0.5)
    return held


def test_grasp_lift_and_carry_a_block(kind: str) -> None:
    world = build_world(_layout(RED_CUBE), kind)
    robot = MujocoRobot(world)
    start = body_position(world, RED_CUBE)
    robot.open_gripper()
    robot.move_to(Pose.at(start[0], start[1], 0.12), approach="lift")
    robot.move_to(Pose.at(start[0], start[1], start[2]), speed=0.5)
    assert robot.grasp(width_m=0.045, force_n=30.0) is True
    assert robot.gripper_state().is_grasped
    held = held_body(world)  # the simulator's truth, to check the width's verdict
    assert held is not None and world.model.body(held).name == "obj_red_cube_3"
    grip_offset = body_position(world, RED_CUBE) - robot.tcp_pose().position_m
    robot.move_to(Pose.at(start[0], start[1], start[2] + 0.10))
    assert body_position(world, RED_CUBE)[2] == pytest.approx(start[2] + 0.10, abs=0.01)
    # A fast 20 cm move sideways: the block stays in the hand.
    robot.move_to(Pose.at(start[0], start[1] - 0.20, start[2] + 0.10), speed=1.0)
    offset = body_position(world, RED_CUBE) - robot.tcp_pose().position_m
    assert np.linalg.norm(offset - grip_offset) < 0.01
    assert robot.gripper_state().is_grasped
    robot.open_gripper()
    robot.move_to(Pose.at(start[0], start[1] - 0.20, 0.20))
    # Released, it falls back onto the table.
    assert body_position(world, RED_CUBE)[2] == pytest.approx(CUBE_HALF_M, abs=0.005)
    assert not robot.gripper_state().is_grasped


def test_lift_approach_clears_a_box_in_the_way(kind: str) -> None:
    wall = _spec("blue_case", ObjectKind.CASE, "blue", 1, 0.50, 0.0)
    world = build_world(_layout(wall), kind)
    robot = MujocoRobot(world)
    case_start = body_position(world, wall)
    robot.move_to(Pose.at(0.50, 0.20, 0.04))
    touches = record_contacts(world, "obj_blue_case_1", robot_body_mask(world.model))
    robot.move_to(Pose.at(0.50, -0.20, 0.04), approach="lift")
    assert not touches
    assert np.linalg.norm(body_position(world, wall) - case_start) < 0.002
    assert np.linalg.norm(robot.tcp_pose().position_m - np.array([0.50, -0.20, 0.04])) < 0.005
    # The same move in a straight line runs into the case: the test can tell the difference.
    robot.move_to(Pose.at(0.50, 0.20, 0.04), approach="direct")
    assert touches


def _inside_footprint(point: np.ndarray, case: np.ndarray, half_interior_m: float) -> bool:
    return bool(np.all(np.abs(point[:2] - case[:2]) < half_interior_m))


def test_pick_and_place_into_a_case() -> None:
    cube = _spec("red_cube", ObjectKind.CUBE, "red", 3, 0.42, 0.18)
    case = _spec("red_case", ObjectKind.CASE, "red", 2, 0.58, -0.15)
    world = World.from_layout(_layout(cube, case))
    robot = MujocoRobot(world)
    assert _pick(robot, body_position(world, cube)) is True
    case_pos = body_position(world, case)
    robot.move_to(Pose.at(case_pos[0], case_pos[1], 0.14), approach="lift")
    robot.move_to(Pose.at(case_pos[0], case_pos[1], 0.006 + CUBE_HALF_M + 0.015), speed=0.5)
    robot.open_gripper()
    robot.move_to(Pose.at(case_pos[0], case_pos[1], 0.20))
    block = body_position(world, cube)
    interior_half = DEFAULT_SIZE_M[ObjectKind.CASE][0] / 2 - 0.006
    assert _inside_footprint(block, body_position(world, case), interior_half - CUBE_HALF_M + 0.005)
    assert block[2] < DEFAULT_SIZE_M[ObjectKind.CASE][2]
    assert world.ground_truth_environment().state_of(cube.entity) == State.inside(case.entity)


@pytest.mark.parametrize(
    ("kind", "direction"),
    [("sim", (1.0, 0.0)), ("bare", (1.0, 0.0)), ("bare", (0.0, -1.0)), ("bare", (-1.0, 0.0))],
)
def test_push_with_closed_gripper_moves_block_5cm(kind: str, direction: tuple[float, float]) -> None:
    world = build_world(_layout(RED_CUBE), kind)
    robot = MujocoRobot(world)
    start = body_position(world, RED_CUBE)
    robot.grasp()  # close the fingers on nothing: a closed gripper pushes
    d = np.array(direction)
    # Half the closed fingers' extent along the push: across the fingers or along them.
    tool_half_m = 0.011 if d[0] else 0.02
    contact = start[:2] - d * (CUBE_HALF_M + tool_half_m)
    z = 0.015
    before, after = contact - 0.02 * d, contact + 0.05 * d
    robot.move_to(Pose.at(before[0], before[1], 0.12), approach="lift")
    robot.move_to(Pose.at(before[0], before[1], z), speed=0.5)
    robot.move_to(Pose.at(after[0], after[1], z), speed=0.3)
    robot.move_to(Pose.at(after[0], after[1], 0.12), speed=0.5)
    moved = (body_position(world, RED_CUBE) - start)[:2]
    assert moved @ d == pytest.approx(0.05, abs=0.01)
    assert abs(moved @ np.array([-d[1], d[0]])) < 0.01


def test_bad_arguments_are_usage_errors(empty_robot: MujocoRobot) -> None:
    target = Pose.at(0.5, 0.0, 0.3)
    with pytest.raises(UsageError, match="allowed: direct, lift"):
        empty_robot.move_to(target, approach="teleport")
    with pytest.raises(UsageError, match="speed"):
        empty_robot.move_to(target, speed=0.0)
    with pytest.raises(UsageError, match="force"):
        empty_robot.grasp(force_n=-1.0)
    with pytest.raises(UsageError, match="width"):
        empty_robot.open_gripper(-0.01)


def test_upright_constraint_refuses_tilted_targets(empty_robot: MujocoRobot) -> None:
    tilted = np.array([0.0, math.cos(math.radians(15)), 0.0, math.sin(math.radians(15))])
    empty_robot.upright = True
    try:
        q0 = empty_robot.joint_positions()
        with pytest.raises(WorkspaceError, match="upright"):
            empty_robot.move_to(Pose.at(0.5, 0.0, 0.3, quat_wxyz=tilted))
        assert np.allclose(empty_robot.joint_positions(), q0)
    finally:
        empty_robot.upright = False
    empty_robot.move_to(Pose.at(0.5, 0.0, 0.3, quat_wxyz=tilted))
    assert quat_angle_rad(empty_robot.tcp_pose().quat_wxyz, tilted) < math.radians(3.0)


def test_realtime_keeps_pace_with_the_wall_clock() -> None:
    world = World.from_layout(_layout(RED_CUBE))
    robot = MujocoRobot(world, realtime=True)
    sim0, wall0 = world.data.time, time.perf_counter()
    robot.move_to(Pose.at(0.52, 0.03, 0.47))
    sim_s, wall_s = world.data.time - sim0, time.perf_counter() - wall0
    assert sim_s > 0.3
    assert wall_s == pytest.approx(sim_s, rel=0.25)


def test_world_reset_and_copy_keep_the_gripper_consistent() -> None:
    world = World.from_layout(_layout(RED_CUBE))
    robot = MujocoRobot(world)
    assert _pick(robot, body_position(world, RED_CUBE)) is True
    # A dry-run copy sees the grasp; driving the copy leaves the original alone.
    dry = MujocoRobot(world.copy())
    assert dry.gripper_state().is_grasped
    dry.move_to(Pose.at(0.45, -0.15, 0.15))
    assert dry.gripper_state().is_grasped
    assert np.linalg.norm(robot.tcp_pose().position_m - np.array([0.50, 0.0, 0.12])) < 0.005
    world.reset()
    robot.move_to(Pose.at(0.45, 0.10, 0.30))
    state = robot.gripper_state()
    assert not state.is_grasped and state.width_m > 0.075
    assert body_position(world, RED_CUBE)[2] == pytest.approx(CUBE_HALF_M, abs=0.003)


def test_pressing_onto_an_object_stops_with_collision_error(kind: str) -> None:
    case = _spec("blue_case", ObjectKind.CASE, "blue", 1, 0.50, 0.0)
    world = build_world(_layout(case), kind)
    robot = MujocoRobot(world)
    wall_x = 0.50 + DEFAULT_SIZE_M[ObjectKind.CASE][0] / 2 - 0.003
    robot.move_to(Pose.at(wall_x, 0.0, 0.12))
    # Straight down onto the rim of the case wall: the fingertips land on it. Without
    # surroundings the arm knows nothing there; told of the case's marker, it names it.
    with pytest.raises(CollisionError, match="blocked by an unknown obstacle"):
        robot.move_to(Pose.at(wall_x, 0.0, 0.02))
    robot.move_to(Pose.at(wall_x, 0.0, 0.12))
    marker = MarkerInfo("1", np.array([0.50, 0.0, 0.003]), 0.0, ObjectKind.CASE, DEFAULT_SIZE_M[ObjectKind.CASE])
    robot.surroundings = surroundings_of({"1": marker})
    with pytest.raises(CollisionError, match='blocked by the case with marker "1"'):
        robot.move_to(Pose.at(wall_x, 0.0, 0.02))
    rim_z = DEFAULT_SIZE_M[ObjectKind.CASE][2]
    # Stopped on the rim instead of pressing on through the case.
    assert robot.tcp_pose().position_m[2] > rim_z


def test_a_grasp_that_closes_on_nothing_leaves_fingers_that_open_again() -> None:
    from leracs.scene.settings import make_layout

    with World.from_layout(make_layout("simple", 6)) as world:
        robot = MujocoRobot(world)
        robot.move_to(Pose.at(0.5, 0.0, 0.15))
        assert not robot.grasp(width_m=0.0, force_n=60.0), "nothing between the fingers"
        assert robot.gripper_state().width_m > -1e-3, "the fingers did not squeeze into each other"
        robot.open_gripper()
        assert robot.gripper_state().width_m > 0.075, "open again for the next grasp"


def test_motion_limits_refuse_a_speed_that_is_not_positive() -> None:
    assert MotionLimits().max_speed_mps > 0
    for field in ("max_speed_mps", "max_angular_speed_rps", "max_joint_speed_rps"):
        with pytest.raises(UsageError, match="maximum speeds must be positive"):
            MotionLimits(**{field: 0.0})


def test_motion_planning_and_messages_use_no_simulator_geometry() -> None:
    """The arm plans and explains with what the rig observes: its own kinematics (the TCP
    site, the hand, the wrist camera), the surroundings the executor reports and the
    reflex's yes or no; never the world's contacts, geoms or other bodies."""
    import leracs.robot.mujoco_robot as module

    source = Path(module.__file__).read_text(encoding="utf-8").lower()
    for word in ("contact", "geom", "mjobj_body", "nbody", "body_", "bodies"):
        found = [n for n, line in enumerate(source.splitlines(), 1) if word in line]
        assert not found, f"mujoco_robot.py uses {word!r} on lines {found}"
