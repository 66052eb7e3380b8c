"""A real camera by device index through OpenCV (the thesis's "change camera index" button).

OpenCV gives colour only; intrinsics and the camera's pose come from a ``camera.json``
(:class:`CameraInfo`, e.g. from a calibration) or, without one, from a nominal horizontal
field of view with the camera at the world origin (positions are then in the camera frame).
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from leracs.perception.camera import CameraInfo, Frame
from leracs.perception.errors import CameraError

#: Field of view assumed without a calibration file (typical webcam), degrees.
DEFAULT_HFOV_DEG = 60.0


def nominal_intrinsics(width: int, height: int, hfov_deg: float = DEFAULT_HFOV_DEG) -> np.ndarray:
    """K (3, 3) of an ideal pinhole with the given horizontal field of view."""
    f = 0.5 * width / math.tan(math.radians(hfov_deg) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


class OpenCVCamera:
    """Device *index* (0, 1, ...) opened with ``cv2.VideoCapture``."""

    def __init__(
        self,
        index: int = 0,
        *,
        info: CameraInfo | None = None,
        info_path: Path | None = None,
        T_world_camera: np.ndarray | None = None,
        timeout_s: float = 5.0,
    ) -> None:
        if index < 0:
            raise CameraError(f"camera index must be 0 or more, got {index}")
        self.index = index
        self.name = f"opencv{index}"
        self.info = info if info is not None else (CameraInfo.read(info_path) if info_path else None)
        self._T_world_camera = T_world_camera
        self._capture = cv2.VideoCapture(index)
        self._capture.set(cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, timeout_s * 1000.0)
        self._capture.set(cv2.CAP_PROP_READ_TIMEOUT_MSEC, timeout_s * 1000.0)
        if not self._capture.isOpened():
            raise CameraError(
                f"cannot open camera index {index}; try another index (0, 1, ...) or replay a "
                "folder of images instead"
            )
        if self.info is not None:
            self._capture.set(cv2.CAP_PROP_FRAME_WIDTH, self.info.width)
            self._capture.set(cv2.CAP_PROP_FRAME_HEIGHT, self.info.height)

    def set_pose(self, T_world_camera: np.ndarray) -> None:
        """Where the camera is now, (4, 4) m; e.g. from the arm's forward kinematics."""
        self._T_world_camera = np.asarray(T_world_camera, float)

    def frame(self) -> Frame:
        ok, bgr = self._capture.read()
        if not ok or bgr is None:
            raise CameraError(f"camera index {self.index} gave no image")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        h, w = rgb.shape[:2]
        if self.info is not None and (self.info.width, self.info.height) == (w, h):
            K, T = self.info.K_array, self.info.T_array
        else:
            K, T = nominal_intrinsics(w, h), np.eye(4)
        if self._T_world_camera is not None:
            T = self._T_world_camera
        return Frame(rgb=rgb, K=K, T_world_camera=T, camera=self.name)

    def close(self) -> None:
        self._capture.release()
