"""``calibration``: the camera's pose and intrinsics are known only as well as a hand-eye
calibration leaves them.

The image is rendered by the true camera; perception is handed a frame whose
``T_world_camera`` is off by a few millimetres and about one degree, and whose focal
length is off by 1-2 % (the principal point by up to 2 px). The error is drawn once per
camera and trial (a calibration is wrong the same way every time).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from leracs.experiments.conditions.base import Condition

if TYPE_CHECKING:
    from leracs.perception.camera import Frame

#: Ranges of the error: translation (m), rotation (deg), relative focal error, principal point (px).
TRANSLATION_M = (0.002, 0.005)
ROTATION_DEG = (0.5, 1.5)
FOCAL = (0.01, 0.02)
CENTRE_PX = 2.0


def _axis(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def rotation(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rodrigues' rotation matrix (3, 3)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle_rad) * k + (1 - math.cos(angle_rad)) * (k @ k)


class Calibration(Condition):
    name = "calibration"
    summary = "camera mount off by 2-5 mm and 0.5-1.5 deg, focal length by 1-2 %"

    def __init__(self, seed: int) -> None:
        super().__init__(seed)
        self._errors: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    def _error(self, camera: str) -> tuple[np.ndarray, np.ndarray]:
        if camera not in self._errors:
            rng = np.random.default_rng(self.rng.getrandbits(32))
            T_true_believed = np.eye(4)
            angle_deg = rng.uniform(*ROTATION_DEG)
            T_true_believed[:3, :3] = rotation(_axis(rng), math.radians(angle_deg))
            shift_m = rng.uniform(*TRANSLATION_M)
            T_true_believed[:3, 3] = _axis(rng) * shift_m
            focal = 1.0 + rng.choice([-1.0, 1.0]) * rng.uniform(*FOCAL)
            centre = rng.uniform(-CENTRE_PX, CENTRE_PX, size=2)
            K_err = np.array([[focal, 0.0, centre[0]], [0.0, focal, centre[1]], [0.0, 0.0, 1.0]])
            self._errors[camera] = (T_true_believed, K_err)
            self.applied[camera] = {
                "translation_mm": round(1000 * shift_m, 2),
                "rotation_deg": round(angle_deg, 3),
                "focal_scale": round(float(focal), 4),
                "centre_px": [round(float(c), 2) for c in centre],
            }
        return self._errors[camera]

    def frame(self, frame: Frame) -> Frame:
        T_err, K_err = self._error(frame.camera)
        K = np.asarray(frame.K, float).copy()
        K[0, 0] *= K_err[0, 0]
        K[1, 1] *= K_err[1, 1]
        K[0, 2] += K_err[0, 2]
        K[1, 2] += K_err[1, 2]
        T = np.asarray(frame.T_world_camera, float) @ T_err
        return replace(frame, K=K, T_world_camera=T)
