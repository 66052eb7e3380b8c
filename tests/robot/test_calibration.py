"""Hand-eye calibration: the simulated arm shows the marker board to its wrist camera and the
mount comes back within 5 mm and 1 degree; the solver on synthetic data; the CLI."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest
import typer
from scipy.spatial.transform import Rotation
from typer.testing import CliRunner

from leracs.errors import UsageError
from leracs.robot.base import Pose, UnreachableError
from leracs.robot.calibration import (
    HAND_EYE_METHODS,
    MIN_VIEWS,
    REFINED,
    BoardObservation,
    CalibrationBoard,
    CalibrationError,
    CollectedViews,
    HandEyeResult,
    HandEyeView,
    ViewPlan,
    board_layout,
    board_top_m,
    calibrate_hand_eye,
    collect_views,
    estimate_intrinsics,
    plan_tcp_poses,
    pose_matrix,
    solve_hand_eye,
    transform_error,
    with_intrinsics,
)
from leracs.robot.mount import CameraMount
from leracs.robot.mujoco_robot import MujocoRobot
from leracs.sim import World

WIDTH, HEIGHT = 640, 480
BOARD_XY = (0.5, 0.0)
#: The view the test arm cannot reach: motion 5 goes straight to it, motion 6 back above
#: the board for a second try (motion i is the move to view i until then).
REFUSED_VIEW = 5


class RefusingRobot(MujocoRobot):
    """The simulated arm, refusing the motions numbered in *refuse* as if out of reach."""

    def __init__(self, world: World, refuse: frozenset[int]) -> None:
        super().__init__(world)
        self.refuse = refuse
        self.moves = 0

    def move_to(self, pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        self.moves += 1
        if self.moves in self.refuse:
            raise UnreachableError(f"pretend motion {self.moves} is out of reach")
        super().move_to(pose, approach=approach, speed=speed)


@dataclass
class Session:
    world: World
    robot: MujocoRobot
    K: np.ndarray
    collected: CollectedViews
    result: HandEyeResult
    T_tcp_camera_true: np.ndarray


def true_mount(world: World) -> np.ndarray:
    position, rotation = world.tcp_pose()
    T_world_tcp = np.eye(4)
    T_world_tcp[:3, :3], T_world_tcp[:3, 3] = rotation, position
    return np.linalg.inv(T_world_tcp) @ world.T_world_camera("wrist")


@pytest.fixture(scope="module")
def session() -> Iterator[Session]:
    world = World.from_layout(board_layout(BOARD_XY))
    robot = RefusingRobot(world, frozenset({REFUSED_VIEW, REFUSED_VIEW + 1}))
    K = world.camera_intrinsics("wrist", WIDTH, HEIGHT)
    plan = ViewPlan(board_centre_m=(*BOARD_XY, board_top_m()), count=9)
    collected = collect_views(robot, lambda: world.render("wrist", "rgb", WIDTH, HEIGHT), K, plan)
    result = calibrate_hand_eye(collected.views)
    yield Session(world, robot, K, collected, result, true_mount(world))
    world.close()


def test_recovers_the_simulated_wrist_mount(session: Session) -> None:
    error_m, error_deg = transform_error(session.result.T_tcp_camera, session.T_tcp_camera_true)
    assert error_m < 0.005 and error_deg < 1.0
    # The true mount is rotated 180 deg about the optical axis from the default guess and
    # 2.5 cm away from it: the calibration did not just return its starting point.
    guess_m, guess_deg = transform_error(CameraMount.default().T_tcp_camera, session.T_tcp_camera_true)
    assert guess_m > 0.02 and guess_deg > 170
    assert session.result.best.rms_px < 0.5


def test_an_unreachable_view_is_skipped_and_listed(session: Session) -> None:
    assert len(session.collected.views) == 8 and session.result.views_used == 8
    assert session.collected.skipped == [f"view {REFUSED_VIEW}: pretend motion {REFUSED_VIEW + 1} is out of reach"]


def test_a_view_out_of_reach_from_the_last_is_tried_again_from_above(session: Session) -> None:
    session.world.reset()
    robot = RefusingRobot(session.world, frozenset({3}))
    plan = ViewPlan(board_centre_m=(*BOARD_XY, board_top_m()), count=MIN_VIEWS)
    collected = collect_views(robot, lambda: session.world.render("wrist", "rgb", WIDTH, HEIGHT), session.K, plan)
    assert len(collected.views) == MIN_VIEWS and collected.skipped == []
    assert robot.moves == MIN_VIEWS + 2  # the refused motion, and the detour above the board


def test_every_method_is_scored_and_the_lowest_error_wins(session: Session) -> None:
    scores = session.result.scores
    assert {s.method for s in scores} == {*HAND_EYE_METHODS, REFINED}
    # The bundle adjustment is chosen; it started from the closed form with the lowest error.
    assert session.result.method == scores[0].method == REFINED
    assert [s.rms_px for s in scores[1:]] == sorted(s.rms_px for s in scores[1:])
    assert scores[0].rms_px <= scores[1].rms_px
    assert np.array_equal(session.result.T_tcp_camera, scores[0].T_tcp_camera)
    report = "\n".join(session.result.report())
    assert "8 views used" in report and f"by {session.result.method}" in report
    assert all(s.method in report for s in scores)


def test_the_board_is_found_where_the_simulator_put_it(session: Session) -> None:
    board = CalibrationBoard()
    expected = board.T_base_board_on_table((*BOARD_XY, board_top_m()))
    error_m, error_deg = transform_error(session.result.T_base_board, expected)
    assert error_m < 0.002 and error_deg < 0.5


def test_each_view_sees_the_board_from_a_different_tilt(session: Session) -> None:
    board = CalibrationBoard()
    tilts = []
    for view in session.collected.views:
        seen = board.detect(view.image, view.K)
        assert seen is not None and len(seen.image_points) >= board.min_corners
        # Angle between the optical axis and the board's normal (its z points into the table).
        tilts.append(np.degrees(np.arccos(seen.T_camera_board[2, 2])))
    assert min(tilts) < 5 and max(tilts) > 20


def test_intrinsics_estimated_from_the_same_views_are_good_enough(session: Session) -> None:
    estimate = estimate_intrinsics([v.image for v in session.collected.views])
    assert estimate.K[0, 0] == pytest.approx(session.K[0, 0], rel=0.02)
    assert estimate.K[:2, 2] == pytest.approx(session.K[:2, 2], abs=5.0)
    result = calibrate_hand_eye(with_intrinsics(session.collected.views, estimate))
    error_m, error_deg = transform_error(result.T_tcp_camera, session.T_tcp_camera_true)
    assert error_m < 0.005 and error_deg < 1.0


def test_the_mount_file_round_trips(session: Session, tmp_path: Path) -> None:
    path = tmp_path / "camera_mount.json"
    session.result.mount.save(path)
    assert np.allclose(CameraMount.load(path).T_tcp_camera, session.result.T_tcp_camera, atol=1e-6)


def test_a_board_out_of_view_is_a_clear_error(session: Session) -> None:
    plan = ViewPlan(board_centre_m=(0.5, 0.35, 0.0), count=MIN_VIEWS)
    with pytest.raises(CalibrationError, match=r"board is not in view from above \(0.50, 0.35\)"):
        collect_views(session.robot, lambda: session.world.render("wrist", "rgb", WIDTH, HEIGHT), session.K, plan)


# ---- the solver on synthetic views ---------------------------------------------------------
def _random_transform(rng: np.random.Generator, angle_deg: float, offset_m: float) -> np.ndarray:
    """A transform turned by about *angle_deg* and shifted by about *offset_m* per axis."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(rng.normal(size=3) * np.radians(angle_deg) / np.sqrt(3)).as_matrix()
    T[:3, 3] = rng.normal(size=3) * offset_m
    return T


def synthetic_views(
    rng: np.random.Generator,
    T_tcp_camera: np.ndarray,
    *,
    pixel_noise: float,
    pose_noise_m: float = 0.0,
    pose_noise_deg: float = 0.0,
    count: int = 10,
) -> tuple[list[np.ndarray], list[BoardObservation], list[tuple[np.ndarray, None]]]:
    """The board's corners projected into a camera at *T_tcp_camera* from the TCP poses of
    a ViewPlan, with pixel noise, and the poses as an arm with pose noise reports them."""
    board = CalibrationBoard()
    T_base_board = board.T_base_board_on_table((0.5, 0.0, 0.0), yaw_rad=0.3)
    K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])
    corners = np.asarray(board.cv_board.getChessboardCorners(), float)
    poses, observations, cams = [], [], []
    for pose in plan_tcp_poses(ViewPlan(count=count), T_tcp_camera):
        T_base_tcp = pose_matrix(pose)
        T_camera_board = np.linalg.inv(T_base_tcp @ T_tcp_camera) @ T_base_board
        rvec = cv2.Rodrigues(T_camera_board[:3, :3])[0]
        pixels, _ = cv2.projectPoints(corners, rvec, T_camera_board[:3, 3], K, None)
        pixels = pixels.reshape(-1, 2) + rng.normal(scale=pixel_noise, size=(len(corners), 2))
        _, r, t = cv2.solvePnP(corners, pixels, K, None, flags=cv2.SOLVEPNP_IPPE)
        r, t = cv2.solvePnPRefineLM(corners, pixels, K, None, r, t)
        fitted, _ = cv2.projectPoints(corners, r, t, K, None)
        rms_px = float(np.sqrt(np.mean(np.sum((fitted.reshape(-1, 2) - pixels) ** 2, axis=1))))
        T_pnp = np.eye(4)
        T_pnp[:3, :3], T_pnp[:3, 3] = cv2.Rodrigues(r)[0], t.ravel()
        poses.append(T_base_tcp @ _random_transform(rng, pose_noise_deg, pose_noise_m))
        observations.append(BoardObservation(T_pnp, corners, pixels, rms_px))
        cams.append((K, None))
    return poses, observations, cams


def test_solver_copes_with_pixel_noise_and_refinement_helps() -> None:
    rng = np.random.default_rng(7)
    T_true = _random_transform(rng, 20.0, 0.05)
    # 0.3 px corners; an arm as repeatable as a Franka (0.1 mm, 0.01 deg).
    poses, observations, cams = synthetic_views(rng, T_true, pixel_noise=0.3, pose_noise_m=1e-4, pose_noise_deg=0.01)
    result = solve_hand_eye(poses, observations, cams)
    assert result.method == REFINED
    error_m, error_deg = transform_error(result.T_tcp_camera, T_true)
    assert error_m < 0.0015 and error_deg < 0.3
    closed = next(s for s in result.scores if s.method != REFINED)
    assert transform_error(closed.T_tcp_camera, T_true)[0] > error_m
    assert 0.2 < result.best.rms_px < 1.0


def test_solver_stays_within_tolerance_with_a_sloppy_arm() -> None:
    rng = np.random.default_rng(3)
    T_true = _random_transform(rng, 20.0, 0.05)
    poses, observations, cams = synthetic_views(rng, T_true, pixel_noise=0.3, pose_noise_m=5e-4, pose_noise_deg=0.05)
    for refine in (True, False):
        result = solve_hand_eye(poses, observations, cams, refine=refine)
        assert (result.method == REFINED) is refine
        error_m, error_deg = transform_error(result.T_tcp_camera, T_true)
        assert error_m < 0.005 and error_deg < 1.0


def test_too_few_views_or_no_rotation_is_refused() -> None:
    rng = np.random.default_rng(1)
    T_true = _random_transform(rng, 10.0, 0.05)
    poses, observations, cams = synthetic_views(rng, T_true, pixel_noise=0.0)
    with pytest.raises(CalibrationError, match=f"at least {MIN_VIEWS} views; got 3"):
        solve_hand_eye(poses[:3], observations[:3], cams[:3])
    # Pure translations: the mount's rotation cannot be told apart.
    shifted = [poses[0].copy() for _ in range(5)]
    for i, T in enumerate(shifted):
        T[:3, 3] += (0.01 * i, -0.02 * i, 0.005 * i)
    with pytest.raises(CalibrationError, match="about two different axes"):
        solve_hand_eye(shifted, observations[:5], cams[:5])
    with pytest.raises(CalibrationError, match="choose from: tsai, park"):
        solve_hand_eye(poses, observations, cams, methods=["crush"])


def test_views_without_the_board_are_left_out() -> None:
    blank = np.full((HEIGHT, WIDTH, 3), 200, np.uint8)
    K = np.array([[415.0, 0.0, 319.5], [0.0, 415.0, 239.5], [0.0, 0.0, 1.0]])
    with pytest.raises(CalibrationError, match="at least 4 views; got 0"):
        calibrate_hand_eye([HandEyeView(np.eye(4), blank, K)] * 4)
    with pytest.raises(CalibrationError, match="found in 0"):
        estimate_intrinsics([blank] * 4)
    with pytest.raises(CalibrationError, match="one size"):
        estimate_intrinsics([blank, blank[:100]])


def test_the_printable_board_is_a_detectable_board_of_the_right_size() -> None:
    board = CalibrationBoard()
    dpi = 100.0
    image = board.printable_image(dpi=dpi, margin_m=0.01)
    px_per_m = dpi / 0.0254
    assert image.shape == (round(0.20 * px_per_m), round(0.20 * px_per_m))
    K = np.array([[1000.0, 0.0, image.shape[1] / 2], [0.0, 1000.0, image.shape[0] / 2], [0.0, 0.0, 1.0]])
    seen = board.detect(image, K)
    assert seen is not None and len(seen.image_points) == (board.squares[0] - 1) * (board.squares[1] - 1)
    # Neighbouring corners lie one square apart on the print.
    spacing = np.linalg.norm(np.diff(seen.image_points[np.argsort(seen.object_points[:, 0])][:2], axis=0))
    assert spacing == pytest.approx(board.square_m * px_per_m, rel=0.03)


# ---- leracs calibrate ------------------------------------------------------------------------
@pytest.fixture
def cli() -> typer.Typer:
    from leracs.cli import calibrate

    app = typer.Typer()
    app.callback()(lambda: None)
    calibrate.register(app)
    return app


def test_cli_calibrates_the_simulated_arm_and_writes_the_mount(cli: typer.Typer, tmp_path: Path) -> None:
    out = tmp_path / "camera_mount.json"
    result = CliRunner().invoke(cli, ["calibrate", "--views", "6", "--board-at", "0.45,0.05", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "[6/6] taken" in result.output and "error against the simulator's true mount" in result.output
    world = World.from_layout(board_layout())
    error_m, error_deg = transform_error(CameraMount.load(out).T_tcp_camera, true_mount(world))
    assert error_m < 0.005 and error_deg < 1.0


def test_cli_prints_the_board_and_checks_its_options(cli: typer.Typer, tmp_path: Path) -> None:
    png = tmp_path / "board.png"
    result = CliRunner().invoke(cli, ["calibrate", "--print-board", str(png)])
    assert result.exit_code == 0 and "180 x 180 mm" in result.output
    assert cv2.imread(str(png), cv2.IMREAD_GRAYSCALE).shape == (2362, 2362)
    refused = CliRunner().invoke(cli, ["calibrate", "--robot", "franky"])
    assert isinstance(refused.exception, UsageError) and "--robot-address" in str(refused.exception)
    refused = CliRunner().invoke(cli, ["calibrate", "--board-at", "half,way"])
    assert isinstance(refused.exception, UsageError) and "X,Y in metres" in str(refused.exception)
    refused = CliRunner().invoke(cli, ["calibrate", "--robot", "ur5"])
    assert isinstance(refused.exception, UsageError) and "mujoco, franky" in str(refused.exception)
