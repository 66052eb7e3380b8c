"""Solving AX = XB for the wrist camera: OpenCV's closed forms, scored and refined."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from leracs.robot.calibration.board import BoardObservation, CalibrationBoard
from leracs.robot.calibration.errors import CalibrationError
from leracs.robot.calibration.refine import Intrinsics, bundle_adjust, reprojection
from leracs.robot.calibration.transforms import rt
from leracs.robot.mount import CameraMount

#: OpenCV's closed-form eye-in-hand solvers, by the name reports use.
HAND_EYE_METHODS: dict[str, int] = {
    "tsai": cv2.CALIB_HAND_EYE_TSAI,
    "park": cv2.CALIB_HAND_EYE_PARK,
    "horaud": cv2.CALIB_HAND_EYE_HORAUD,
    "andreff": cv2.CALIB_HAND_EYE_ANDREFF,
    "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
#: Name of the bundle adjustment that refines the best closed-form solution.
REFINED = "refined"
#: How precisely the arm reports its TCP pose, 1 sigma per axis (a Franka repeats to
#: 0.1 mm); the bundle adjustment weighs pose corrections by it.
ARM_POSE_SIGMA_M = 2e-4
ARM_POSE_SIGMA_DEG = 0.02
#: Fewest usable views, and the least rotation (deg) the views must span about two axes.
MIN_VIEWS = 4
MIN_ROTATION_SPREAD_DEG = 5.0
#: A view whose board fit is worse than this (rms, px) is left out.
MAX_VIEW_RMS_PX = 2.0


@dataclass(frozen=True)
class HandEyeView:
    """One view: TCP pose (4, 4) in the base frame, the image ((H, W, 3) RGB or (H, W)
    uint8), intrinsics K (3, 3) px and distortion (OpenCV order; None for none)."""

    T_base_tcp: np.ndarray
    image: np.ndarray
    K: np.ndarray
    dist: np.ndarray | None = None


@dataclass(frozen=True)
class MethodScore:
    """How well one solution explains the views.

    rms_px: the corners reprojected base -> TCP -> camera with the board at T_base_board
    (the solution's own, or the mean of the per-view board poses); spread_mm, spread_deg:
    rms scatter of the per-view board poses in the base frame (0 for perfect data).
    """

    method: str
    T_tcp_camera: np.ndarray
    T_base_board: np.ndarray
    rms_px: float
    spread_mm: float
    spread_deg: float


@dataclass(frozen=True)
class HandEyeResult:
    """The chosen mount, every method's score (the chosen first, the others by rms), how
    many views were used and why the others were left out."""

    T_tcp_camera: np.ndarray
    method: str
    scores: tuple[MethodScore, ...]
    views_used: int
    rejected: tuple[str, ...] = ()

    @property
    def best(self) -> MethodScore:
        return self.scores[0]

    @property
    def T_base_board(self) -> np.ndarray:
        """Where the board lies in the base frame (4, 4), by the chosen solution."""
        return self.best.T_base_board

    @property
    def mount(self) -> CameraMount:
        return CameraMount(self.T_tcp_camera.copy())

    def report(self) -> list[str]:
        """Human-readable lines: the mount, then each method's residuals."""
        t = self.T_tcp_camera[:3, 3] * 1000
        rx, ry, rz = Rotation.from_matrix(self.T_tcp_camera[:3, :3]).as_euler("xyz", degrees=True)
        lines = [
            f"{self.views_used} views used" + (f", {len(self.rejected)} left out" if self.rejected else ""),
            *(f"  left out: {why}" for why in self.rejected),
            f"T_tcp_camera by {self.method}: translation ({t[0]:.1f}, {t[1]:.1f}, {t[2]:.1f}) mm, "
            f"rotation xyz ({rx:.2f}, {ry:.2f}, {rz:.2f}) deg",
            "residuals (reprojection rms; board pose scatter in the base frame):",
        ]
        for s in self.scores:
            lines.append(f"  {s.method:<10} {s.rms_px:7.3f} px  {s.spread_mm:6.2f} mm  {s.spread_deg:5.2f} deg")
        return lines


def _score(
    method: str,
    T_tcp_camera: np.ndarray,
    T_base_tcp: Sequence[np.ndarray],
    observations: Sequence[BoardObservation],
    intrinsics: Sequence[Intrinsics],
    T_base_board: np.ndarray | None = None,
) -> MethodScore:
    boards = [T_bt @ T_tcp_camera @ obs.T_camera_board for T_bt, obs in zip(T_base_tcp, observations, strict=True)]
    mean_rotation = Rotation.from_matrix(np.array([B[:3, :3] for B in boards])).mean()
    mean_t = np.mean([B[:3, 3] for B in boards], axis=0)
    if T_base_board is None:
        T_base_board = rt(mean_rotation.as_matrix(), mean_t)
    residual = reprojection(T_tcp_camera, T_base_board, T_base_tcp, observations, intrinsics).reshape(-1, 2)
    rms_px = float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))
    spread_m = float(np.sqrt(np.mean([np.sum((B[:3, 3] - mean_t) ** 2) for B in boards])))
    angles = [(mean_rotation.inv() * Rotation.from_matrix(B[:3, :3])).magnitude() for B in boards]
    spread_deg = float(np.degrees(np.sqrt(np.mean(np.square(angles)))))
    return MethodScore(method, T_tcp_camera, T_base_board, rms_px, spread_m * 1000, spread_deg)


def _check_rotations(T_base_tcp: Sequence[np.ndarray]) -> None:
    """The views must turn the hand about at least two clearly different axes."""
    R0 = Rotation.from_matrix(T_base_tcp[0][:3, :3])
    relative = [(R0.inv() * Rotation.from_matrix(T[:3, :3])).as_rotvec() for T in T_base_tcp[1:]]
    big = [v for v in relative if np.degrees(np.linalg.norm(v)) >= MIN_ROTATION_SPREAD_DEG]
    for i, a in enumerate(big):
        for b in big[i + 1 :]:
            sine = np.linalg.norm(np.cross(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b))
            if sine > math.sin(math.radians(MIN_ROTATION_SPREAD_DEG)):
                return
    raise CalibrationError(
        f"the views must tilt the hand by at least {MIN_ROTATION_SPREAD_DEG:g} deg about two different axes; "
        "these rotate it about one axis or not at all"
    )


def solve_hand_eye(
    T_base_tcp: Sequence[np.ndarray],
    observations: Sequence[BoardObservation],
    intrinsics: Sequence[tuple[np.ndarray, np.ndarray | None]],
    *,
    methods: Sequence[str] = tuple(HAND_EYE_METHODS),
    refine: bool = True,
    pose_sigma_m: float = ARM_POSE_SIGMA_M,
    pose_sigma_deg: float = ARM_POSE_SIGMA_DEG,
    rejected: Sequence[str] = (),
) -> HandEyeResult:
    """The mount T_tcp_camera from TCP poses (4, 4) and board observations, one of each
    per view, with (K, dist) per view in *intrinsics*.

    Every closed-form method in *methods* is tried and scored. Without *refine* the one
    with the lowest reprojection error is chosen; with it, that one starts the bundle
    adjustment (:mod:`leracs.robot.calibration.refine`), whose result is chosen.
    *pose_sigma_m* and *pose_sigma_deg* say how precisely the arm reports its poses.
    """
    unknown = [m for m in methods if m not in HAND_EYE_METHODS]
    if unknown or not methods:
        known = ", ".join(HAND_EYE_METHODS)
        raise CalibrationError(f"unknown hand-eye method {unknown or list(methods)}; choose from: {known}")
    if not len(T_base_tcp) == len(observations) == len(intrinsics):
        raise CalibrationError("one TCP pose, one board observation and one (K, dist) per view are needed")
    if len(observations) < MIN_VIEWS:
        raise CalibrationError(
            f"hand-eye calibration needs the board in at least {MIN_VIEWS} views; got {len(observations)}"
        )
    _check_rotations(T_base_tcp)
    cams = [(np.asarray(K, float), np.zeros(5) if d is None else np.asarray(d, float)) for K, d in intrinsics]
    R_gripper = [T[:3, :3] for T in T_base_tcp]
    t_gripper = [T[:3, 3].reshape(3, 1) for T in T_base_tcp]
    R_target = [o.T_camera_board[:3, :3] for o in observations]
    t_target = [o.T_camera_board[:3, 3].reshape(3, 1) for o in observations]
    scores: list[MethodScore] = []
    for name in methods:
        try:
            R, t = cv2.calibrateHandEye(R_gripper, t_gripper, R_target, t_target, method=HAND_EYE_METHODS[name])
        except cv2.error:
            continue
        X = rt(np.asarray(R, float), np.asarray(t, float))
        if np.all(np.isfinite(X)) and abs(np.linalg.det(X[:3, :3]) - 1.0) < 1e-3:
            scores.append(_score(name, X, T_base_tcp, observations, cams))
    if not scores:
        raise CalibrationError("no hand-eye method found a solution; add views with larger, more varied tilts")
    scores.sort(key=lambda s: s.rms_px)
    if refine:
        start = scores[0]
        X, B = bundle_adjust(
            start.T_tcp_camera,
            start.T_base_board,
            T_base_tcp,
            observations,
            cams,
            pose_sigma_m=pose_sigma_m,
            pose_sigma_rad=math.radians(pose_sigma_deg),
        )
        scores.insert(0, _score(REFINED, X, T_base_tcp, observations, cams, B))
    best = scores[0]
    return HandEyeResult(best.T_tcp_camera, best.method, tuple(scores), len(observations), tuple(rejected))


def calibrate_hand_eye(
    views: Sequence[HandEyeView],
    board: CalibrationBoard | None = None,
    *,
    methods: Sequence[str] = tuple(HAND_EYE_METHODS),
    refine: bool = True,
    pose_sigma_m: float = ARM_POSE_SIGMA_M,
    pose_sigma_deg: float = ARM_POSE_SIGMA_DEG,
) -> HandEyeResult:
    """Estimate T_tcp_camera from views of a board that lay still (see :func:`solve_hand_eye`).

    Views where the board is not found, or fits worse than MAX_VIEW_RMS_PX, are left out
    and listed in the result; fewer than MIN_VIEWS usable views is a CalibrationError.
    """
    board = board or CalibrationBoard()
    poses: list[np.ndarray] = []
    observations: list[BoardObservation] = []
    intrinsics: list[tuple[np.ndarray, np.ndarray | None]] = []
    rejected: list[str] = []
    for i, view in enumerate(views, start=1):
        obs = board.detect(view.image, view.K, view.dist)
        if obs is None:
            rejected.append(f"view {i}: board not found (fewer than {board.min_corners} corners)")
        elif obs.rms_px > MAX_VIEW_RMS_PX:
            rejected.append(f"view {i}: board fit {obs.rms_px:.1f} px rms, more than {MAX_VIEW_RMS_PX:g} px")
        else:
            poses.append(np.asarray(view.T_base_tcp, float))
            observations.append(obs)
            intrinsics.append((view.K, view.dist))
    return solve_hand_eye(
        poses,
        observations,
        intrinsics,
        methods=methods,
        refine=refine,
        pose_sigma_m=pose_sigma_m,
        pose_sigma_deg=pose_sigma_deg,
        rejected=rejected,
    )
