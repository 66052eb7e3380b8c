"""The calibration board: a ChArUco board, found in an image and posed by solvePnP.

The board frame is OpenCV's: origin at the board's top-left outer chessboard corner, x
along its columns, y down its rows, z into the board (metres).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from leracs.robot.calibration.errors import CalibrationError
from leracs.robot.calibration.transforms import rt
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
        if not self.dictionary.startswith("DICT_") or not hasattr(cv2.aruco, self.dictionary):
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
        return rt(R, np.asarray(centre_m, float) - R @ self.centre_m)

    def printable_image(self, dpi: float = 300.0, margin_m: float = 0.01) -> np.ndarray:
        """The board with a white margin as a (H, W) uint8 image; print at *dpi*, 100% scale."""
        px_per_m = dpi / 0.0254
        w, h = self.size_m
        image = self.cv_board.generateImage((round(w * px_per_m), round(h * px_per_m)), marginSize=0, borderBits=1)
        margin = round(margin_m * px_per_m)
        return cv2.copyMakeBorder(image, margin, margin, margin, margin, cv2.BORDER_CONSTANT, value=(255,))

    def find_corners(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Chessboard corners in *image* ((H, W, 3) RGB or (H, W) uint8): board-frame
        points (N, 3) m and pixels (N, 2); None when fewer than min_corners show."""
        gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image
        corners, ids, _, _ = self._detector.detectBoard(gray)
        if ids is None or len(ids) < self.min_corners:
            return None
        object_points, image_points = self.cv_board.matchImagePoints(corners, ids)
        return np.asarray(object_points, float).reshape(-1, 3), np.asarray(image_points, float).reshape(-1, 2)

    def detect(self, image: np.ndarray, K: np.ndarray, dist: np.ndarray | None = None) -> BoardObservation | None:
        """The board's pose in *image* seen with intrinsics *K* (3, 3) and distortion
        *dist* (OpenCV order); None when fewer than min_corners corners show."""
        found = self.find_corners(image)
        if found is None:
            return None
        object_points, image_points = found
        K = np.asarray(K, float)
        d = np.zeros(5) if dist is None else np.asarray(dist, float)
        # IPPE is made for planar targets; it returns the better of its two solutions first.
        ok, rvec, tvec = cv2.solvePnP(object_points, image_points, K, d, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            return None
        rvec, tvec = cv2.solvePnPRefineLM(object_points, image_points, K, d, rvec, tvec)
        projected, _ = cv2.projectPoints(object_points, rvec, tvec, K, d)
        rms = float(np.sqrt(np.mean(np.sum((projected.reshape(-1, 2) - image_points) ** 2, axis=1))))
        return BoardObservation(rt(cv2.Rodrigues(rvec)[0], tvec), object_points, image_points, rms)


def board_layout(centre_xy_m: tuple[float, float] = (0.5, 0.0), yaw_rad: float = 0.0) -> Layout:
    """A table with only the marker board on it, centred at *centre_xy_m* (base frame, m)."""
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
