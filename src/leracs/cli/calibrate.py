"""``leracs calibrate``: hand-eye calibration of the wrist camera, written to a mount file.

With the simulated arm (the default) the board lies in a simulated world, the wrist camera
renders the views, and the result is compared with the simulator's true mount. With
``--robot franky`` the real arm shows a printed board (``--print-board``) to an OpenCV
camera; intrinsics come from ``--intrinsics`` or are estimated from the same views.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import typer

from leracs.errors import UsageError


def _parse_xy(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"--board-at must be X,Y in metres (e.g. 0.5,0.0), got {text!r}") from None
    return x, y


def _read_intrinsics(path: Path) -> Any:
    from leracs.robot.calibration import CameraIntrinsics

    try:
        data = json.loads(path.read_text())
        K = np.asarray(data["K"], float)
        dist = np.asarray(data.get("dist", [0.0] * 5), float).reshape(-1)
    except (OSError, KeyError, ValueError, TypeError) as exc:
        expected = '{"K": 3x3, "dist": [k1, k2, p1, p2, k3]}'
        raise UsageError(f"cannot read intrinsics {path}: {exc}; expected {expected}") from None
    if K.shape != (3, 3):
        raise UsageError(f"intrinsics {path}: K must be 3x3")
    return CameraIntrinsics(K, dist)


def calibrate(
    robot: str = typer.Option("mujoco", help="mujoco (simulated, default) or franky (real arm)"),
    robot_address: str = typer.Option("", help="FCI address of the real arm (franky)"),
    camera: int = typer.Option(0, help="OpenCV index of the wrist camera (franky)"),
    intrinsics: Path | None = typer.Option(
        None, help='camera intrinsics JSON {"K": 3x3, "dist": [...]} (franky); estimated from the views if absent'
    ),
    views: int = typer.Option(10, min=4, max=40, help="number of arm poses"),
    distance: float = typer.Option(0.30, min=0.15, max=0.6, help="camera-to-board distance (m)"),
    max_tilt: float = typer.Option(25.0, min=5.0, max=40.0, help="largest tilt of the views (deg)"),
    board_at: str = typer.Option("0.5,0.0", help="board centre X,Y on the table, base frame (m)"),
    board_yaw: float = typer.Option(0.0, help="board rotation about z (deg); 0: columns along base x"),
    out: Path = typer.Option(Path("camera_mount.json"), help="where to write the camera mount"),
    realtime: bool = typer.Option(False, help="enforce real-time scheduling (real-time kernels only)"),
    print_board: Path | None = typer.Option(None, help="write a printable board PNG (300 dpi) here and stop"),
) -> None:
    """Estimate where the camera sits on the arm (T_tcp_camera) from views of a marker board."""
    from leracs.robot.calibration import CalibrationBoard, ViewPlan, board_top_m

    board = CalibrationBoard()
    if print_board is not None:
        import cv2

        print_board.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(print_board), board.printable_image(dpi=300.0)):
            raise UsageError(f"cannot write {print_board}; give a .png path in a writable folder")
        w, h = board.size_m
        size = f"{w * 1000:.0f} x {h * 1000:.0f} mm"
        typer.echo(f"wrote {print_board}: print at 300 dpi, 100% scale; the chessboard must measure {size}")
        return
    from leracs.robot.backends import ROBOTS

    ROBOTS.check(robot)
    x, y = _parse_xy(board_at)
    yaw_rad = math.radians(board_yaw)
    # The simulated board is a 4 mm plate; a printed one lies practically on the table.
    z = board_top_m() if robot == "mujoco" else 0.0
    plan = ViewPlan(board_centre_m=(x, y, z), count=views, distance_m=distance, max_tilt_deg=max_tilt)
    if robot == "mujoco":
        _calibrate_simulated(plan, yaw_rad, board, out)
        return
    if not robot_address:
        raise UsageError("--robot franky needs --robot-address HOST (the arm's FCI address)")
    _calibrate_real(robot_address, realtime, camera, intrinsics, plan, yaw_rad, board, out)


def _progress(i: int, n: int, text: str) -> None:
    typer.echo(f"[{i}/{n}] {text}")


def _calibrate_simulated(plan: Any, yaw_rad: float, board: Any, out: Path) -> None:
    from leracs.robot.backends import ROBOTS, MujocoRobotConfig
    from leracs.robot.calibration import (
        board_layout,
        calibrate_hand_eye,
        collect_views,
        pose_matrix,
        transform_error,
    )
    from leracs.sim import World

    width, height = 640, 480
    x, y, _ = plan.board_centre_m
    world = World.from_layout(board_layout((x, y), yaw_rad))
    try:
        arm = ROBOTS.create(MujocoRobotConfig(world=world))
        K = world.camera_intrinsics("wrist", width, height)
        typer.echo(f"simulated arm: {plan.count} views of the board at ({x:.2f}, {y:.2f}) m")
        collected = collect_views(
            arm,
            lambda: world.render("wrist", "rgb", width, height),
            K,
            plan,
            board=board,
            board_yaw_rad=yaw_rad,
            on_view=_progress,
        )
        result = calibrate_hand_eye(collected.views, board)
        T_true = np.linalg.inv(pose_matrix(arm.tcp_pose())) @ world.T_world_camera("wrist")
    finally:
        world.close()
    _finish(result, collected.skipped, out)
    error_m, error_deg = transform_error(result.T_tcp_camera, T_true)
    typer.echo(f"error against the simulator's true mount: {error_m * 1000:.2f} mm, {error_deg:.3f} deg")


def _calibrate_real(
    address: str,
    realtime: bool,
    camera: int,
    intrinsics_path: Path | None,
    plan: Any,
    yaw_rad: float,
    board: Any,
    out: Path,
) -> None:
    from leracs.perception.opencv_camera import OpenCVCamera
    from leracs.robot.backends import ROBOTS, FrankyRobotConfig
    from leracs.robot.calibration import calibrate_hand_eye, collect_views, estimate_intrinsics, with_intrinsics

    known = _read_intrinsics(intrinsics_path) if intrinsics_path is not None else None
    device = OpenCVCamera(camera)
    try:
        arm = ROBOTS.create(FrankyRobotConfig(address=address, realtime=realtime))
        first = device.frame()
        K = known.K if known is not None else first.K
        dist = known.dist if known is not None else None

        def grab() -> np.ndarray:
            # Drop the frames the driver buffered while the arm moved.
            for _ in range(4):
                device.frame()
            return device.frame().rgb

        typer.echo(f"arm at {address}, camera {camera}: {plan.count} views; keep a hand on the stop button")
        collected = collect_views(
            arm, grab, K, plan, board=board, dist=dist, board_yaw_rad=yaw_rad, settle_s=1.0, on_view=_progress
        )
    finally:
        device.close()
    views = collected.views
    if known is None:
        estimate = estimate_intrinsics([v.image for v in views], board)
        k = estimate.K
        typer.echo(
            f"intrinsics estimated from the views: fx {k[0, 0]:.1f}, fy {k[1, 1]:.1f}, "
            f"cx {k[0, 2]:.1f}, cy {k[1, 2]:.1f} px ({estimate.rms_px:.2f} px rms)"
        )
        views = with_intrinsics(views, estimate)
    _finish(calibrate_hand_eye(views, board), collected.skipped, out)


def _finish(result: Any, skipped: list[str], out: Path) -> None:
    for line in skipped:
        typer.echo(f"skipped {line}")
    for line in result.report():
        typer.echo(line)
    result.mount.save(out)
    typer.echo(f"wrote {out}")


def register(app: typer.Typer) -> None:
    app.command()(calibrate)
