"""Camera intrinsics from the same board views (for a camera without a calibration)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from leracs.robot.calibration.board import CalibrationBoard
from leracs.robot.calibration.errors import CalibrationError

#: Fewest images with the board in them.
MIN_IMAGES = 4


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole matrix K (3, 3) px, distortion coefficients (5,) in OpenCV order, fit rms px."""

    K: np.ndarray
    dist: np.ndarray
    rms_px: float = 0.0


def estimate_intrinsics(images: Sequence[np.ndarray], board: CalibrationBoard | None = None) -> CameraIntrinsics:
    """K and distortion from images of the board at different tilts (cv2.calibrateCamera).

    Square pixels, no tangential distortion and two radial terms: what a few views can pin
    down. All images must have the same size.
    """
    board = board or CalibrationBoard()
    object_points: list[np.ndarray] = []
    image_points: list[np.ndarray] = []
    sizes = {(int(image.shape[1]), int(image.shape[0])) for image in images}
    if len(sizes) > 1:
        raise CalibrationError(f"intrinsics need images of one size; got {', '.join(f'{w}x{h}' for w, h in sizes)}")
    for image in images:
        found = board.find_corners(image)
        if found is not None:
            object_points.append(found[0].astype(np.float32).reshape(-1, 1, 3))
            image_points.append(found[1].astype(np.float32).reshape(-1, 1, 2))
    if len(object_points) < MIN_IMAGES:
        raise CalibrationError(
            f"intrinsics need the board in at least {MIN_IMAGES} images; it was found in {len(object_points)}"
        )
    width, height = sizes.pop()
    K0 = np.array([[width, 0.0, (width - 1) / 2], [0.0, width, (height - 1) / 2], [0.0, 0.0, 1.0]])
    flags = cv2.CALIB_USE_INTRINSIC_GUESS | cv2.CALIB_FIX_ASPECT_RATIO | cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3
    rms, K, dist, _, _ = cv2.calibrateCamera(object_points, image_points, (width, height), K0, np.zeros(5), flags=flags)
    return CameraIntrinsics(np.asarray(K, float), np.asarray(dist, float).reshape(-1)[:5], float(rms))
