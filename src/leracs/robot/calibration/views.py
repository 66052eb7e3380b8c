"""Showing the board to the wrist camera: where to look from, and taking the views with an arm.

Works on any :class:`~leracs.robot.base.Robot`: the simulated arm with rendered images or
the real one with an OpenCV camera. Base frame, metres; poses as Pose (w x y z).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial.transform import Rotation

from leracs.robot.base import Q_DOWN, Pose, Robot, RobotError
from leracs.robot.calibration.board import BoardObservation, CalibrationBoard
from leracs.robot.calibration.errors import CalibrationError
from leracs.robot.calibration.hand_eye import MIN_VIEWS, HandEyeView
from leracs.robot.calibration.intrinsics import CameraIntrinsics
from leracs.robot.calibration.transforms import matrix_pose, pose_matrix, rt
from leracs.robot.mount import CameraMount

#: Robot failure reasons after which a view is skipped (any other failure stops).
SKIPPABLE_REASONS = frozenset({"unreachable", "outside_workspace", "collision", "reflex"})


@dataclass(frozen=True)
class ViewPlan:
    """Where the camera looks from: *count* views of the board centre (3,) in the base frame.

    The first view is straight above at distance_m; the others lie on a cone around it,
    tilted by max_tilt_deg (alternating with 60% of it, and 60% on the robot's side) at
    evenly spread azimuths, rolled about the optical axis by +-roll_deg, at distances
    alternating +-distance_jitter_m.
    """

    board_centre_m: tuple[float, float, float] = (0.5, 0.0, 0.0)
    count: int = 10
    distance_m: float = 0.30
    distance_jitter_m: float = 0.03
    max_tilt_deg: float = 25.0
    roll_deg: float = 20.0


def _look_at(
    target_m: np.ndarray, direction: np.ndarray, distance_m: float, roll_deg: float, R_camera_down: np.ndarray
) -> np.ndarray:
    """T_base_camera (4, 4) *distance_m* from *target_m* along the unit *direction* (from
    the target): *R_camera_down* turned by the least rotation that points its optical axis
    at the target, then rolled about that axis by *roll_deg*."""
    forward = -direction / np.linalg.norm(direction)
    axis0 = R_camera_down[:, 2]
    cross = np.cross(axis0, forward)
    norm = float(np.linalg.norm(cross))
    angle = math.atan2(norm, float(axis0 @ forward))
    turn = Rotation.from_rotvec(cross / norm * angle) if norm > 1e-9 else Rotation.identity()
    roll = Rotation.from_rotvec(forward * math.radians(roll_deg))
    return rt((roll * turn).as_matrix() @ R_camera_down, target_m - forward * distance_m)


def plan_tcp_poses(plan: ViewPlan, T_tcp_camera: np.ndarray) -> list[Pose]:
    """TCP poses that put a camera mounted at *T_tcp_camera* where *plan* says; the first
    is the straight-down view (gripper pointing down, as Q_DOWN)."""
    if plan.count < MIN_VIEWS:
        raise CalibrationError(f"plan at least {MIN_VIEWS} views; got {plan.count}")
    target = np.asarray(plan.board_centre_m, float)
    R_camera_down = pose_matrix(Pose(np.zeros(3), Q_DOWN.copy()))[:3, :3] @ T_tcp_camera[:3, :3]
    cameras = [_look_at(target, np.array([0.0, 0.0, 1.0]), plan.distance_m, 0.0, R_camera_down)]
    ring = plan.count - 1
    for k in range(ring):
        azimuth = 2 * math.pi * k / ring
        # Looking from the robot's side folds the arm up: tilt less there.
        towards_robot = math.cos(azimuth) < -0.7
        tilt = math.radians(plan.max_tilt_deg * (1.0 if k % 2 == 0 and not towards_robot else 0.6))
        direction = np.array([math.sin(tilt) * math.cos(azimuth), math.sin(tilt) * math.sin(azimuth), math.cos(tilt)])
        distance = plan.distance_m + (plan.distance_jitter_m if k % 4 < 2 else -plan.distance_jitter_m)
        roll = plan.roll_deg if k % 3 != 1 else -plan.roll_deg
        cameras.append(_look_at(target, direction, distance, roll, R_camera_down))
    T_camera_tcp = np.linalg.inv(T_tcp_camera)
    return [matrix_pose(T @ T_camera_tcp) for T in cameras]


def coarse_mount(T_base_tcp: np.ndarray, observation: BoardObservation, T_base_board: np.ndarray) -> np.ndarray:
    """A rough T_tcp_camera from one view, taking the board to lie at *T_base_board*
    (only as good as that guess; used to aim the other views)."""
    return np.linalg.inv(T_base_tcp) @ T_base_board @ np.linalg.inv(observation.T_camera_board)


@dataclass
class CollectedViews:
    """Views taken by :func:`collect_views`, and the views skipped with the reason."""

    views: list[HandEyeView] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)


def collect_views(
    robot: Robot,
    grab: Callable[[], np.ndarray],
    K: np.ndarray,
    plan: ViewPlan,
    *,
    board: CalibrationBoard | None = None,
    dist: np.ndarray | None = None,
    T_tcp_camera_guess: np.ndarray | None = None,
    board_yaw_rad: float = 0.0,
    speed: float = 1.0,
    settle_s: float = 0.0,
    on_view: Callable[[int, int, str], None] | None = None,
) -> CollectedViews:
    """Move *robot* through the views of *plan* and grab an image at each.

    The first view, straight above the board as the mount guess (default
    CameraMount.default()) has it, must see the board: from it a coarse mount is worked
    out (the board taken to lie at plan.board_centre_m, turned by *board_yaw_rad*) to aim
    the other views. A view the arm cannot reach straight from the last one is tried
    again by way of the first; if that fails too it is skipped. *grab()* returns the
    current image; *settle_s* waits after each motion before grabbing (a real camera
    lags); *on_view(i, n, text)* reports progress.
    """
    board = board or CalibrationBoard()
    say = on_view or (lambda i, n, text: None)
    guess = CameraMount.default().T_tcp_camera if T_tcp_camera_guess is None else np.asarray(T_tcp_camera_guess)
    first = plan_tcp_poses(plan, guess)[0]
    robot.move_to(first, approach="lift", speed=speed)
    view = _grab_view(robot, grab, K, dist, settle_s)
    seen = board.detect(view.image, K, dist)
    if seen is None:
        x, y, _ = plan.board_centre_m
        raise CalibrationError(
            f"the board is not in view from above ({x:.2f}, {y:.2f}) m; put its centre there or give where it is"
        )
    out = CollectedViews([view])
    say(1, plan.count, f"straight above the board: {len(seen.image_points)} corners")
    aim = coarse_mount(view.T_base_tcp, seen, board.T_base_board_on_table(plan.board_centre_m, board_yaw_rad))
    poses = plan_tcp_poses(plan, aim)
    for i, pose in enumerate(poses[1:], start=2):
        try:
            _move_via(robot, pose, poses[0], speed)
        except RobotError as exc:
            if exc.reason not in SKIPPABLE_REASONS:
                raise
            out.skipped.append(f"view {i}: {exc}")
            say(i, plan.count, f"skipped: {exc}")
            continue
        out.views.append(_grab_view(robot, grab, K, dist, settle_s))
        say(i, plan.count, "taken")
    return out


def _move_via(robot: Robot, pose: Pose, above: Pose, speed: float) -> None:
    """Straight to *pose*; if that fails (skippably), once more by way of *above*."""
    try:
        robot.move_to(pose, approach="direct", speed=speed)
    except RobotError as exc:
        if exc.reason not in SKIPPABLE_REASONS:
            raise
        robot.move_to(above, approach="direct", speed=speed)
        robot.move_to(pose, approach="direct", speed=speed)


def _grab_view(
    robot: Robot, grab: Callable[[], np.ndarray], K: np.ndarray, dist: np.ndarray | None, settle_s: float
) -> HandEyeView:
    if settle_s > 0:
        time.sleep(settle_s)
    T_base_tcp = pose_matrix(robot.tcp_pose())
    return HandEyeView(T_base_tcp, grab(), np.asarray(K, float), dist)


def with_intrinsics(views: Sequence[HandEyeView], intrinsics: CameraIntrinsics) -> list[HandEyeView]:
    """The same views seen through other intrinsics (e.g. estimated from them)."""
    return [replace(v, K=intrinsics.K, dist=intrinsics.dist) for v in views]
