"""FrankyRobot over the real Franka network protocol, against franky-sim on loopback."""

from __future__ import annotations

import time

import numpy as np
import pytest

pytest.importorskip("franky", reason="franky-control is not installed (pip install -e '.[real]')")

from leracs.robot import REGISTRY, ExecutionContext, Executor, Pose, StepStatus
from leracs.robot.base import Q_DOWN, Workspace, WorkspaceError
from leracs.robot.franky_robot import FrankyConfig, FrankyRobot
from leracs.robot.markers import MarkerInfo, StaticMarkers
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind
from tests.robot.franky_server import SimServer, start_server

BLOCK_CENTRE = (0.50, 0.10, 0.0225)


@pytest.fixture(scope="module")
def sim_server():  # type: ignore[no-untyped-def]
    server = start_server({"block": BLOCK_CENTRE})
    yield server
    server.stop()


@pytest.fixture
def robot(sim_server: SimServer) -> FrankyRobot:
    return FrankyRobot(FrankyConfig(sim_server.address, timeout_s=20.0))


def test_state_read(robot: FrankyRobot) -> None:
    q = robot.joint_positions()
    assert q.shape == (7,)
    pose = robot.tcp_pose()
    assert 0.3 < pose.position_m[0] < 0.7 and pose.position_m[2] > 0.2
    assert robot.T_base_camera().shape == (4, 4)


def test_move_to_pose_is_reached(robot: FrankyRobot) -> None:
    target = Pose.at(0.45, -0.10, 0.30)
    robot.move_to(target, approach="lift")
    assert np.linalg.norm(robot.tcp_pose().position_m - target.position_m) < 0.01


def test_workspace_violation_is_refused_before_motion(robot: FrankyRobot) -> None:
    before = robot.joint_positions()
    robot.workspace = Workspace(min_m=(0.2, -0.3, 0.01), max_m=(0.7, 0.3, 0.6))
    with pytest.raises(WorkspaceError, match="outside the workspace"):
        robot.move_to(Pose.at(0.95, 0.0, 0.3))
    robot.upright = True
    tilted = np.array([-0.3827, 0.9239, 0.0, 0.0])  # 225° about x: 45° off straight down
    with pytest.raises(WorkspaceError, match="from upright"):
        robot.move_to(Pose(np.array([0.45, 0.0, 0.3]), tilted))
    assert np.allclose(robot.joint_positions(), before, atol=1e-3)


def test_thesis_pick_and_place_sequence(robot: FrankyRobot) -> None:
    x, y, z = BLOCK_CENTRE
    markers = {
        "3": MarkerInfo("3", np.array([x, y, z + 0.0225]), 0.0, ObjectKind.CUBE, DEFAULT_SIZE_M[ObjectKind.CUBE]),
        "2": MarkerInfo("2", np.array([0.50, -0.15, 0.0]), 0.0, ObjectKind.CASE, DEFAULT_SIZE_M[ObjectKind.CASE]),
    }
    ctx = ExecutionContext(robot=robot, source=StaticMarkers(markers))
    steps = [
        "all_update()",
        "init_constraints()",
        'move_to_marker("3")',
        'grasp("open")',
        'pick("3")',
        'move_to_marker("2")',
        'place("2")',
        "move_camera_state_low()",
    ]
    reached: list[np.ndarray] = []
    result = Executor(ctx).run(
        steps,
        on_event=lambda e: reached.append(robot.tcp_pose().position_m) if e.status is StepStatus.DONE else None,
    )
    assert result.ok, result.failure
    # Above the block, above the case, then at the low camera state.
    assert np.linalg.norm(reached[2][:2] - (x, y)) < 0.01
    assert np.linalg.norm(reached[5][:2] - (0.50, -0.15)) < 0.01
    assert np.linalg.norm(reached[7] - ctx.config.low_camera) < 0.01
    assert robot.gripper_state().width_m > 0.05  # released


def test_server_disappearing_is_a_failed_step_within_the_timeout() -> None:
    server = start_server()
    robot = FrankyRobot(FrankyConfig(server.address, timeout_s=3.0))
    ctx = ExecutionContext(robot=robot, source=StaticMarkers({}))
    steps = ["init_constraints()", "move_camera_state_low()", "move_camera_state_low()"]
    events = []

    def on_event(event):  # type: ignore[no-untyped-def]
        events.append(event)
        if event.index == 0 and event.status is StepStatus.DONE:
            server.stop()

    start = time.monotonic()
    result = Executor(ctx).run(steps, on_event=on_event)
    assert time.monotonic() - start < 15.0
    assert not result.ok
    assert result.failure is not None and result.failure.reason in {
        "timeout",
        "connection_lost",
        "reflex",
        "robot_error",
    }

    # Reconnect to a fresh server.
    again = start_server()
    try:
        robot.config.address = again.address
        # The short limit was for noticing the dead server; a fresh server's first motion
        # can take longer than 3 s on a busy machine.
        robot.config.timeout_s = 20.0
        robot.connect()
        robot.move_to(Pose(np.array([0.45, 0.0, 0.35]), Q_DOWN), approach="lift")
    finally:
        again.stop()


def test_same_primitives_registry() -> None:
    assert "pick" in REGISTRY
