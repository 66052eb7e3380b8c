"""Where the camera sits on the arm: the camera-to-TCP transform, kept in a file.

The thesis hard-coded an angle and offsets in code; here the mount is configuration
(``camera_mount.json``), written by ``leracs calibrate`` (hand-eye calibration) or by
hand. Frames: T_tcp_camera maps camera coordinates (OpenCV axes: x right, y down,
z forward) to the TCP frame; metres.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from leracs.errors import LeracsError


class MountError(LeracsError):
    """A camera mount file that cannot be read."""


@dataclass(frozen=True)
class CameraMount:
    T_tcp_camera: np.ndarray

    @classmethod
    def default(cls) -> CameraMount:
        """Camera looking along the TCP's approach axis, 6 cm behind and 5 cm beside it."""
        T = np.eye(4)
        T[:3, 3] = (0.05, 0.0, -0.06)
        return cls(T)

    @classmethod
    def load(cls, path: Path) -> CameraMount:
        try:
            data = json.loads(path.read_text())
            T = np.asarray(data["T_tcp_camera"], float)
        except (OSError, KeyError, ValueError, TypeError) as exc:
            raise MountError(f'cannot read camera mount {path}: {exc}; expected {{"T_tcp_camera": 4x4 list}}') from None
        if T.shape != (4, 4) or not np.allclose(T[3], (0, 0, 0, 1)):
            raise MountError(f"camera mount {path}: T_tcp_camera must be a 4x4 homogeneous transform")
        return cls(T)

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"T_tcp_camera": self.T_tcp_camera.round(6).tolist()}, indent=2) + "\n")
