"""Hand-eye calibration of the wrist camera: where the camera sits on the arm.

Eye in hand: a ChArUco board lies still on the table and the arm shows it to the camera
from several poses. Each view gives the TCP pose in the base frame (from the arm) and the
board's pose in the camera frame (ChArUco corners + solvePnP). The mount
X = T_tcp_camera is the transform that keeps the board still in the base frame,
``T_base_tcp_i @ X @ T_camera_board_i = T_base_board`` for every view i. OpenCV's
``calibrateHandEye`` solves this in closed form by several methods (Tsai, Park, Horaud,
Andreff, Daniilidis); every candidate is scored by the board corners' reprojection error
through the whole chain, the best one is refined by least squares on that error, and the
lowest error wins. The input is (T_base_tcp, image, K) per view, so the same code serves
the real arm (FrankyRobot.tcp_pose and an OpenCV camera) and the simulated one.

Frames and units: metres, pixels; degrees only in reports. Camera frames use OpenCV axes
(x right, y down, z forward). The board frame is OpenCV's: origin at the board's top-left
outer chessboard corner, x along its columns, y down its rows, z into the board.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import cv2
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from leracs.errors import LeracsError
from leracs.robot.base import Q_DOWN, Pose, Robot, RobotError
from leracs.robot.mount import CameraMount
from leracs.scene.layout import (
    BOARD_DICTIONARY,
    BOARD_MARKER_M,
    BOARD_SQUARE_M,
    BOARD_SQUARES,
    DEFAULT_SIZE_M,
    Layout,
    ObjectKind,
    ObjectSpec,
)

#: OpenCV's closed-form eye-in-hand solvers, by the name reports use.
HAND_EYE_METHODS: dict[str, int] = {
    "tsai": cv2.CALIB_HAND_EYE_TSAI,
    "park": cv2.CALIB_HAND_EYE_PARK,
    "horaud": cv2.CALIB_HAND_EYE_HORAUD,
    "andreff": cv2.CALIB_HAND_EYE_ANDREFF,
    "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
#: Name of the least-squares refinement of the best closed-form solution.
REFINED = "refined"
#: Fewest usable views, and the least rotation (deg) the views must span about two axes.
MIN_VIEWS = 4
MIN_ROTATION_SPREAD_DEG = 5.0
#: A view whose board fit is worse than this (rms, px) is dropped.
MAX_VIEW_RMS_PX = 2.0
#: Robot failure reasons after which a view is skipped (others stop the calibration).
SKIPPABLE_REASONS = frozenset({"unreachable", "outside_workspace", "collision", "reflex"})


class CalibrationError(LeracsError):
    """Calibration could not be done (too few views, board not seen, degenerate motion)."""


# ---- transforms ---------------------------------------------------------------------------
def pose_matrix(pose: Pose) -> np.ndarray:
    """(4, 4) homogeneous transform of a Pose (position m, quaternion w x y z)."""
    w, x, y, z = (float(v) for v in pose.quat_wxyz)
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat([x, y, z, w]).as_matrix()
    T[:3, 3] = pose.position_m
    return T


def matrix_pose(T: np.ndarray) -> Pose:
    """The Pose of a (4, 4) transform."""
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return Pose(np.array(T[:3, 3], float), np.array([w, x, y, z]))


def transform_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """Translation (m) and rotation (deg) between two (4, 4) transforms."""
    translation = float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]))
    rotation = float(np.degrees(Rotation.from_matrix(T_a[:3, :3].T @ T_b[:3, :3]).magnitude()))
    return translation, rotation


def _rt(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(t, float).reshape(3)
    return T


def _from_vec(v: np.ndarray) -> np.ndarray:
    """(4, 4) from a 6-vector (rotation vector, translation)."""
    return _rt(Rotation.from_rotvec(v[:3]).as_matrix(), v[3:])


def _to_vec(T: np.ndarray) -> np.ndarray:
    return np.concatenate([Rotation.from_matrix(T[:3, :3]).as_rotvec(), T[:3, 3]])


# ---- the board ----------------------------------------------------------------------------
@dataclass(frozen=True)
class BoardObservation:
    """The board in one image: T_camera_board (4, 4) m, the matched corners (N, 3) m in
    the board frame and (N, 2) px in the image, and the fit's rms reprojection error (px)."""

    T_camera_board: np.ndarray
    object_points: np.ndarray
    image_points: np.ndarray
    rms_px: float


@dataclass(frozen=True)
class CalibrationBoard:
    """A ChArUco board: squares (columns, rows) of square_m with marker_m ArUco markers.

    The default is the board the simulator prints on a MARKER_BOARD plate
    (:mod:`leracs.scene.layout`); print it with :meth:`printable_image`.
    """

    squares: tuple[int, int] = BOARD_SQUARES
    square_m: float = BOARD_SQUARE_M
    marker_m: float = BOARD_MARKER_M
    dictionary: str = BOARD_DICTIONARY
    #: Fewest chessboard corners a view must show.
    min_corners: int = 6

    @cached_property
    def cv_board(self) -> Any:
        """The OpenCV CharucoBoard."""
        if not hasattr(cv2.aruco, self.dictionary):
            raise CalibrationError(f"unknown ArUco dictionary {self.dictionary!r}; use e.g. DICT_5X5_100")
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary))
        return cv2.aruco.CharucoBoard(self.squares, self.square_m, self.marker_m, dictionary)

    @cached_property
    def _detector(self) -> Any:
        return cv2.aruco.CharucoDetector(self.cv_board)

    @property
    def size_m(self) -> tuple[float, float]:
        """Width (along columns) and height (along rows) of the chessboard, m."""
        return self.squares[0] * self.square_m, self.squares[1] * self.square_m

    @property
    def centre_m(self) -> np.ndarray:
        """The board's centre (3,) in the board frame."""
        w, h = self.size_m
        return np.array([w / 2, h / 2, 0.0])

    def T_base_board_on_table(self, centre_m: Sequence[float], yaw_rad: float = 0.0) -> np.ndarray:
        """Pose (4, 4) of a board lying face up with its centre at *centre_m* (3,) and its
        columns along the base x axis turned by *yaw_rad* about z (rows along -y)."""
        R = Rotation.from_euler("z", yaw_rad).as_matrix() @ np.diag([1.0, -1.0, -1.0])
        return _rt(R, np.asarray(centre_m, float) - R @ self.centre_m)

    def printable_image(self, dpi: float = 300.0, margin_m: float = 0.01) -> np.ndarray:
        """The board with a white margin as a (H, W) uint8 image; print at *dpi*, 100% scale."""
        px_per_m = dpi / 0.0254
        w, h = self.size_m
        size = (round(w * px_per_m), round(h * px_per_m))
        image = self.cv_board.generateImage(size, marginSize=0, borderBits=1)
        margin = round(margin_m * px_per_m)
        return cv2.copyMakeBorder(image, margin, margin, margin, margin, cv2.BORDER_CONSTANT, value=(255,))

    def detect(self, image: np.ndarray, K: np.ndarray, dist: np.ndarray | None = None) -> BoardObservation | None:
        """The board's pose in *image* ((H, W, 3) or (H, W) uint8) seen with intrinsics
        *K* (3, 3) and distortion *dist*; None when fewer than min_corners corners show."""
        gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image
        corners, ids, _, _ = self._detector.detectBoard(gray)
        if ids is None or len(ids) < self.min_corners:
            return None
        object_points, image_points = self.cv_board.matchImagePoints(corners, ids)
        object_points = np.asarray(object_points, float).reshape(-1, 3)
        image_points = np.asarray(image_points, float).reshape(-1, 2)
        K = np.asarray(K, float)
        d = np.zeros(5) if dist is None else np.asarray(dist, float)
        # IPPE is made for planar targets; it returns the better of its two solutions first.
        ok, rvec, tvec = cv2.solvePnP(object_points, image_points, K, d, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            return None
        rvec, tvec = cv2.solvePnPRefineLM(object_points, image_points, K, d, rvec, tvec)
        projected, _ = cv2.projectPoints(object_points, rvec, tvec, K, d)
        rms = float(np.sqrt(np.mean(np.sum((projected.reshape(-1, 2) - image_points) ** 2, axis=1))))
        T = _rt(cv2.Rodrigues(rvec)[0], tvec)
        return BoardObservation(T, object_points, image_points, rms)


def board_layout(centre_xy_m: tuple[float, float] = (0.5, 0.0), yaw_rad: float = 0.0) -> Layout:
    """A table with only the marker board on it, centred at *centre_xy_m* (base frame)."""
    board = ObjectSpec(
        name="calibration_board",
        kind=ObjectKind.MARKER_BOARD,
        colour="white",
        size_m=DEFAULT_SIZE_M[ObjectKind.MARKER_BOARD],
        position_m=(centre_xy_m[0], centre_xy_m[1], 0.0),
        yaw_rad=yaw_rad,
        is_asset=True,
    )
    return Layout(setting="calibration", seed=0, configuration="marker_board", objects=[board])


def board_top_m() -> float:
    """Height (m) of the simulated board's printed face above the table."""
    return DEFAULT_SIZE_M[ObjectKind.MARKER_BOARD][2]


# ---- intrinsics -----------------------------------------------------------------------------
@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole matrix K (3, 3) px, distortion coefficients (5,) (OpenCV order), fit rms px."""

    K: np.ndarray
    dist: np.ndarray
    rms_px: float = 0.0


def estimate_intrinsics(images: Sequence[np.ndarray], board: CalibrationBoard | None = None) -> CameraIntrinsics:
    """K and distortion from views of the board at different tilts (OpenCV calibrateCamera)."""
    board = board or CalibrationBoard()
    object_points: list[np.ndarray] = []
    image_points: list[np.ndarray] = []
    size: tuple[int, int] | None = None
    for image in images:
        gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image
        size = (gray.shape[1], gray.shape[0])
        corners, ids, _, _ = board._detector.detectBoard(gray)
        if ids is None or len(ids) < board.min_corners:
            continue
        obj, img = board.cv_board.matchImagePoints(corners, ids)
        object_points.append(np.asarray(obj, np.float32).reshape(-1, 1, 3))
        image_points.append(np.asarray(img, np.float32).reshape(-1, 1, 2))
    if size is None or len(object_points) < MIN_VIEWS:
        raise CalibrationError(
            f"intrinsics need the board in at least {MIN_VIEWS} images; it was found in {len(object_points)}"
        )
    # Square pixels and no tangential or higher radial terms: what a few views can pin down.
    flags = cv2.CALIB_FIX_ASPECT_RATIO | cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3
    K0 = np.array([[size[0], 0.0, (size[0] - 1) / 2], [0.0, size[0], (size[1] - 1) / 2], [0.0, 0.0, 1.0]])
    rms, K, dist, _, _ = cv2.calibrateCamera(
        object_points, image_points, size, K0, np.zeros(5), flags=flags | cv2.CALIB_USE_INTRINSIC_GUESS
    )
    return CameraIntrinsics(np.asarray(K, float), np.asarray(dist, float).reshape(-1)[:5], float(rms))


# ---- solving ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class HandEyeView:
    """One view: TCP pose (4, 4) in the base frame, the image, K (3, 3) px and distortion."""

    T_base_tcp: np.ndarray
    image: np.ndarray
    K: np.ndarray
    dist: np.ndarray | None = None


@dataclass(frozen=True)
class MethodScore:
    """How well one solution explains the views.

    rms_px: board corners reprojected through base -> TCP -> camera with the board at
    its mean base pose; spread_mm, spread_deg: rms scatter of the per-view board poses in
    the base frame (0 for a perfect mount and perfect data).
    """

    method: str
    T_tcp_camera: np.ndarray
    T_base_board: np.ndarray
    rms_px: float
    spread_mm: float
    spread_deg: float


@dataclass(frozen=True)
class HandEyeResult:
    """The chosen mount, every method's score (best first) and the views left out."""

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
        """Where the board lies in the base frame (4, 4), by the chosen mount."""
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


def _reprojection(
    T_tcp_camera: np.ndarray,
    T_base_board: np.ndarray,
    T_base_tcp: Sequence[np.ndarray],
    observations: Sequence[BoardObservation],
    intrinsics: Sequence[tuple[np.ndarray, np.ndarray]],
) -> np.ndarray:
    """Pixel residuals (2N,) of every corner through the chain."""
    T_camera_tcp = np.linalg.inv(T_tcp_camera)
    out: list[np.ndarray] = []
    for T_bt, obs, (K, d) in zip(T_base_tcp, observations, intrinsics, strict=True):
        T_cb = T_camera_tcp @ np.linalg.inv(T_bt) @ T_base_board
        rvec = cv2.Rodrigues(T_cb[:3, :3])[0]
        projected, _ = cv2.projectPoints(obs.object_points, rvec, T_cb[:3, 3], K, d)
        out.append((projected.reshape(-1, 2) - obs.image_points).ravel())
    return np.concatenate(out)


def _score(
    method: str,
    T_tcp_camera: np.ndarray,
    T_base_tcp: Sequence[np.ndarray],
    observations: Sequence[BoardObservation],
    intrinsics: Sequence[tuple[np.ndarray, np.ndarray]],
    T_base_board: np.ndarray | None = None,
) -> MethodScore:
    boards = [T_bt @ T_tcp_camera @ obs.T_camera_board for T_bt, obs in zip(T_base_tcp, observations, strict=True)]
    mean_rotation = Rotation.from_matrix(np.array([B[:3, :3] for B in boards])).mean()
    mean_t = np.mean([B[:3, 3] for B in boards], axis=0)
    if T_base_board is None:
        T_base_board = _rt(mean_rotation.as_matrix(), mean_t)
    residual = _reprojection(T_tcp_camera, T_base_board, T_base_tcp, observations, intrinsics)
    rms = float(np.sqrt(np.mean(residual.reshape(-1, 2) ** 2) * 2))
    spread_m = float(np.sqrt(np.mean([np.sum((B[:3, 3] - mean_t) ** 2) for B in boards])))
    angles = [(mean_rotation.inv() * Rotation.from_matrix(B[:3, :3])).magnitude() for B in boards]
    spread_deg = float(np.degrees(np.sqrt(np.mean(np.square(angles)))))
    return MethodScore(method, T_tcp_camera, T_base_board, rms, spread_m * 1000, spread_deg)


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
    rejected: Sequence[str] = (),
) -> HandEyeResult:
    """The mount T_tcp_camera from TCP poses (4, 4) and board observations, one per view;
    *intrinsics* holds (K, dist) per view. Each method in *methods* is tried (and, with
    *refine*, the least-squares refinement of the best); the lowest rms error wins."""
    unknown = [m for m in methods if m not in HAND_EYE_METHODS]
    if unknown or not methods:
        known = ", ".join(HAND_EYE_METHODS)
        raise CalibrationError(f"unknown hand-eye method {unknown or methods}; choose from: {known}")
    if len(T_base_tcp) != len(observations) or len(observations) != len(intrinsics):
        raise CalibrationError("one TCP pose, one board observation and one K per view are needed")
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
        X = _rt(np.asarray(R, float), np.asarray(t, float))
        if np.all(np.isfinite(X)) and abs(np.linalg.det(X[:3, :3]) - 1.0) < 1e-3:
            scores.append(_score(name, X, T_base_tcp, observations, cams))
    if not scores:
        raise CalibrationError("no hand-eye method found a solution; add views with larger, more varied tilts")
    scores.sort(key=lambda s: s.rms_px)
    if refine:
        scores.append(_refine(scores[0], T_base_tcp, observations, cams))
        scores.sort(key=lambda s: s.rms_px)
    best = scores[0]
    return HandEyeResult(best.T_tcp_camera, best.method, tuple(scores), len(observations), tuple(rejected))


def _refine(
    start: MethodScore,
    T_base_tcp: Sequence[np.ndarray],
    observations: Sequence[BoardObservation],
    intrinsics: Sequence[tuple[np.ndarray, np.ndarray]],
) -> MethodScore:
    """Least squares on the corners' reprojection over the mount and the board pose."""
    x0 = np.concatenate([_to_vec(start.T_tcp_camera), _to_vec(start.T_base_board)])

    def residual(x: np.ndarray) -> np.ndarray:
        return _reprojection(_from_vec(x[:6]), _from_vec(x[6:]), T_base_tcp, observations, intrinsics)

    fit = least_squares(residual, x0, method="lm", x_scale="jac")
    return _score(REFINED, _from_vec(fit.x[:6]), T_base_tcp, observations, intrinsics, _from_vec(fit.x[6:]))


def calibrate_hand_eye(
    views: Sequence[HandEyeView],
    board: CalibrationBoard | None = None,
    *,
    methods: Sequence[str] = tuple(HAND_EYE_METHODS),
    refine: bool = True,
) -> HandEyeResult:
    """Estimate T_tcp_camera from views of a still board (see the module docstring).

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
    return solve_hand_eye(poses, observations, intrinsics, methods=methods, refine=refine, rejected=rejected)


# ---- collecting views with an arm ------------------------------------------------------------
@dataclass(frozen=True)
class ViewPlan:
    """Where the camera looks from: *count* views of the board centre (3,) in the base frame.

    The first view is straight above at distance_m; the others lie on a cone around it,
    tilted by max_tilt_deg (alternating with 60% of it) at evenly spread azimuths, rolled
    about the optical axis by +-roll_deg, at distances alternating +-distance_jitter_m.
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
    """T_base_camera (4, 4) of a camera *distance_m* from *target_m* along the unit
    *direction* (from the target), looking at it: *R_camera_down* turned by the least
    rotation that points its optical axis at the target, then rolled about that axis."""
    forward = -direction / np.linalg.norm(direction)
    axis0 = R_camera_down[:, 2]
    cross = np.cross(axis0, forward)
    angle = math.atan2(float(np.linalg.norm(cross)), float(axis0 @ forward))
    norm = float(np.linalg.norm(cross))
    turn = Rotation.from_rotvec(cross / norm * angle) if norm > 1e-9 else Rotation.identity()
    roll = Rotation.from_rotvec(forward * math.radians(roll_deg))
    R = (roll * turn).as_matrix() @ R_camera_down
    return _rt(R, target_m + direction / np.linalg.norm(direction) * distance_m)


def plan_tcp_poses(plan: ViewPlan, T_tcp_camera: np.ndarray) -> list[Pose]:
    """TCP poses (base frame) that put a camera mounted at *T_tcp_camera* where *plan* says;
    the first is the straight-down view."""
    if plan.count < MIN_VIEWS:
        raise CalibrationError(f"plan at least {MIN_VIEWS} views; got {plan.count}")
    target = np.asarray(plan.board_centre_m, float)
    R_camera_down = pose_matrix(Pose(np.zeros(3), Q_DOWN.copy()))[:3, :3] @ T_tcp_camera[:3, :3]
    T_camera_tcp = np.linalg.inv(T_tcp_camera)
    cameras = [_look_at(target, np.array([0.0, 0.0, 1.0]), plan.distance_m, 0.0, R_camera_down)]
    ring = plan.count - 1
    for k in range(ring):
        tilt = math.radians(plan.max_tilt_deg * (1.0 if k % 2 == 0 else 0.6))
        azimuth = 2 * math.pi * k / ring
        direction = np.array([math.sin(tilt) * math.cos(azimuth), math.sin(tilt) * math.sin(azimuth), math.cos(tilt)])
        distance = plan.distance_m + (plan.distance_jitter_m if k % 4 < 2 else -plan.distance_jitter_m)
        roll = plan.roll_deg if k % 3 != 1 else -plan.roll_deg
        cameras.append(_look_at(target, direction, distance, roll, R_camera_down))
    return [matrix_pose(T @ T_camera_tcp) for T in cameras]


def coarse_mount(T_base_tcp: np.ndarray, observation: BoardObservation, T_base_board: np.ndarray) -> np.ndarray:
    """A rough T_tcp_camera from one view, taking the board to lie at *T_base_board*
    (only as good as that guess; used to aim the remaining views)."""
    return np.linalg.inv(T_base_tcp) @ T_base_board @ np.linalg.inv(observation.T_camera_board)


@dataclass
class CollectedViews:
    """Views taken by :func:`collect_views` and the poses that were skipped, with why."""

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

    The first view, straight above the board with the mount guess (default
    CameraMount.default()), must see the board: from it a coarse mount is computed (board
    assumed at plan.board_centre_m, turned by *board_yaw_rad*) to aim the other views.
    A pose the arm cannot reach is skipped. *grab* returns the current image; *settle_s*
    waits after each motion before grabbing (a real camera lags). *on_view(i, n, text)*
    reports progress.
    """
    board = board or CalibrationBoard()
    say = on_view or (lambda i, n, text: None)
    guess = CameraMount.default().T_tcp_camera if T_tcp_camera_guess is None else np.asarray(T_tcp_camera_guess)
    out = CollectedViews()
    first = plan_tcp_poses(plan, guess)[0]
    robot.move_to(first, approach="lift", speed=speed)
    view = _grab_view(robot, grab, K, dist, settle_s)
    seen = board.detect(view.image, K, dist)
    if seen is None:
        c = plan.board_centre_m
        raise CalibrationError(
            f"the board is not in view from above ({c[0]:.2f}, {c[1]:.2f}) m; place its centre there, "
            "or give its position"
        )
    out.views.append(view)
    say(1, plan.count, f"straight above the board: {len(seen.image_points)} corners")
    T_base_board = board.T_base_board_on_table(plan.board_centre_m, board_yaw_rad)
    aim = coarse_mount(view.T_base_tcp, seen, T_base_board)
    for i, pose in enumerate(plan_tcp_poses(plan, aim)[1:], start=2):
        try:
            robot.move_to(pose, approach="direct", speed=speed)
        except RobotError as exc:
            if exc.reason not in SKIPPABLE_REASONS:
                raise
            out.skipped.append(f"view {i}: {exc}")
            say(i, plan.count, f"skipped: {exc}")
            continue
        out.views.append(_grab_view(robot, grab, K, dist, settle_s))
        say(i, plan.count, "taken")
    return out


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
