"""Reprojection through the arm, and the bundle adjustment that refines a mount with it.

Reprojection error alone would blame every error of the arm's reported poses on the
camera: when all views look at the board's centre, turning the mount about that point and
shifting it sideways barely changes the images, so the mount's rotation absorbs the arm's
errors (seen on synthetic views: 1.6 degrees off with 0.5 mm, 0.05 degree pose noise).
The bundle adjustment therefore also corrects each reported TCP pose a little, weighing
corrections by how precisely the arm reports its poses and pixels by the image noise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from scipy.optimize import least_squares

from leracs.robot.calibration.board import BoardObservation
from leracs.robot.calibration.transforms import from_vec, to_vec

#: The least pixel noise assumed (px): rendered images fit their board almost exactly.
MIN_PIXEL_SIGMA_PX = 0.02

Intrinsics = tuple[np.ndarray, np.ndarray]


def reprojection(
    T_tcp_camera: np.ndarray,
    T_base_board: np.ndarray,
    T_base_tcp: Sequence[np.ndarray],
    observations: Sequence[BoardObservation],
    intrinsics: Sequence[Intrinsics],
) -> np.ndarray:
    """Pixel residuals (2N,) of every observed corner projected base -> TCP -> camera."""
    T_camera_tcp = np.linalg.inv(T_tcp_camera)
    out: list[np.ndarray] = []
    for T_bt, obs, (K, d) in zip(T_base_tcp, observations, intrinsics, strict=True):
        T_cb = T_camera_tcp @ np.linalg.inv(T_bt) @ T_base_board
        projected, _ = cv2.projectPoints(obs.object_points, cv2.Rodrigues(T_cb[:3, :3])[0], T_cb[:3, 3], K, d)
        out.append((projected.reshape(-1, 2) - obs.image_points).ravel())
    return np.concatenate(out)


def pixel_sigma_px(observations: Sequence[BoardObservation]) -> float:
    """Image noise (px) from the views' own board fits (a 6-parameter fit of 2N
    coordinates leaves sqrt((2N - 6) / 2N) of the noise in its rms)."""
    fits = []
    for obs in observations:
        n = 2 * len(obs.object_points)
        fits.append(obs.rms_px * math.sqrt(n / max(n - 6, 1)))
    return max(float(np.sqrt(np.mean(np.square(fits)))), MIN_PIXEL_SIGMA_PX)


def bundle_adjust(
    T_tcp_camera: np.ndarray,
    T_base_board: np.ndarray,
    T_base_tcp: Sequence[np.ndarray],
    observations: Sequence[BoardObservation],
    intrinsics: Sequence[Intrinsics],
    *,
    pose_sigma_m: float,
    pose_sigma_rad: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Refined (T_tcp_camera, T_base_board) from a starting guess of both.

    Minimises the corners' reprojection errors in units of the image noise plus, for each
    view, a correction of the reported TCP pose (applied in the TCP frame) in units of
    *pose_sigma_m* / *pose_sigma_rad* (the arm's pose noise, 1 sigma per axis).
    """
    n = len(observations)
    sigma_px = pixel_sigma_px(observations)
    sigma_m, sigma_rad = max(pose_sigma_m, 1e-9), max(pose_sigma_rad, 1e-12)

    def unpack(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return from_vec(x[:6]), from_vec(x[6:12]), x[12:].reshape(n, 6)

    def residual(x: np.ndarray) -> np.ndarray:
        X, B, corrections = unpack(x)
        poses = [T @ from_vec(c) for T, c in zip(T_base_tcp, corrections, strict=True)]
        return np.concatenate(
            [
                reprojection(X, B, poses, observations, intrinsics) / sigma_px,
                (corrections[:, :3] / sigma_rad).ravel(),
                (corrections[:, 3:] / sigma_m).ravel(),
            ]
        )

    x0 = np.concatenate([to_vec(T_tcp_camera), to_vec(T_base_board), np.zeros(6 * n)])
    fit = least_squares(residual, x0, method="trf", jac_sparsity=_sparsity(observations), x_scale="jac")
    X, B, _ = unpack(fit.x)
    return X, B


def _sparsity(observations: Sequence[BoardObservation]) -> np.ndarray:
    """Which residual depends on which parameter: a view's pixels on the mount, the board
    and that view's correction; each correction term on itself."""
    n = len(observations)
    counts = [2 * len(o.object_points) for o in observations]
    rows = sum(counts)
    pattern = np.zeros((rows + 6 * n, 12 + 6 * n), dtype=bool)
    row = 0
    for i, count in enumerate(counts):
        pattern[row : row + count, :12] = True
        pattern[row : row + count, 12 + 6 * i : 18 + 6 * i] = True
        row += count
    for i in range(n):
        for j in range(3):
            pattern[rows + 3 * i + j, 12 + 6 * i + j] = True
            pattern[rows + 3 * n + 3 * i + j, 12 + 6 * i + 3 + j] = True
    return pattern
