"""The Camera protocol and the Frame it delivers.

Frames use the OpenCV camera convention: x right, y down, z forward (optical axis).
``T_world_camera`` maps camera coordinates to world coordinates (the robot base frame,
metres); for a wrist camera it comes from the arm's forward kinematics.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from leracs.perception.errors import CameraError


class CameraInfo(BaseModel):
    """What a ``camera.json`` holds: intrinsics K (3x3, px), pose (4x4, m), image size (px)."""

    model_config = ConfigDict(frozen=True)

    K: list[list[float]] = Field(description="pinhole matrix, pixels")
    T_world_camera: list[list[float]] = Field(
        default_factory=lambda: np.eye(4).tolist(), description="world-from-camera, OpenCV frame"
    )
    width: int
    height: int
    name: str = "camera"

    @field_validator("K")
    @classmethod
    def _k_shape(cls, value: list[list[float]]) -> list[list[float]]:
        if np.asarray(value, dtype=float).shape != (3, 3):
            raise ValueError("K must be a 3x3 matrix")
        return value

    @field_validator("T_world_camera")
    @classmethod
    def _t_shape(cls, value: list[list[float]]) -> list[list[float]]:
        if np.asarray(value, dtype=float).shape != (4, 4):
            raise ValueError("T_world_camera must be a 4x4 matrix")
        return value

    @classmethod
    def read(cls, path: Path) -> CameraInfo:
        """Read a ``camera.json``; a missing or malformed file is a :class:`CameraError`."""
        try:
            data = json.loads(path.read_text())
            if isinstance(data, dict) and "name" not in data and isinstance(data.get("camera"), str):
                data["name"] = data["camera"]
            return cls.model_validate(data)
        except (OSError, json.JSONDecodeError, ValueError) as exc:
            raise CameraError(
                f"cannot read camera file {path}: {str(exc).splitlines()[0]}; expected JSON with "
                "K (3x3), T_world_camera (4x4), width, height"
            ) from None

    def write(self, path: Path) -> None:
        path.write_text(self.model_dump_json(indent=2))

    @property
    def K_array(self) -> np.ndarray:
        return np.asarray(self.K, dtype=float)

    @property
    def T_array(self) -> np.ndarray:
        return np.asarray(self.T_world_camera, dtype=float)


@dataclass(frozen=True)
class Frame:
    """One image from a camera.

    rgb: (H, W, 3) uint8; depth: (H, W) float32 metres along the optical axis (0 or NaN
    where unknown), or None; K: (3, 3) pixels; T_world_camera: (4, 4) metres.
    """

    rgb: np.ndarray
    K: np.ndarray
    T_world_camera: np.ndarray = field(default_factory=lambda: np.eye(4))
    depth: np.ndarray | None = None
    camera: str = "camera"

    def __post_init__(self) -> None:
        if self.rgb.ndim != 3 or self.rgb.shape[2] != 3 or self.rgb.dtype != np.uint8:
            raise CameraError(f"rgb must be (H, W, 3) uint8, got {self.rgb.shape} {self.rgb.dtype}")
        if self.depth is not None and self.depth.shape != self.rgb.shape[:2]:
            raise CameraError(
                f"depth must be (H, W) = {self.rgb.shape[:2]} like the rgb image, got {self.depth.shape}"
            )
        if np.asarray(self.K).shape != (3, 3) or np.asarray(self.T_world_camera).shape != (4, 4):
            raise CameraError("K must be 3x3 and T_world_camera 4x4")

    @property
    def width(self) -> int:
        return int(self.rgb.shape[1])

    @property
    def height(self) -> int:
        return int(self.rgb.shape[0])

    @property
    def info(self) -> CameraInfo:
        return CameraInfo(
            K=np.asarray(self.K, float).tolist(),
            T_world_camera=np.asarray(self.T_world_camera, float).tolist(),
            width=self.width,
            height=self.height,
            name=self.camera,
        )

    def camera_position_m(self) -> np.ndarray:
        """Camera centre in the world frame, (3,) m."""
        return np.asarray(self.T_world_camera, float)[:3, 3].copy()

    def points_world(self) -> np.ndarray:
        """Back-projected depth as world points, (H, W, 3) m; NaN where depth is unknown."""
        if self.depth is None:
            raise CameraError(f"frame from {self.camera} has no depth image")
        return backproject(self.depth, self.K, self.T_world_camera)


def backproject(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray) -> np.ndarray:
    """World points (H, W, 3) m of a depth image (H, W) m; NaN where depth <= 0 or NaN."""
    h, w = depth.shape
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    z = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan).astype(np.float64)
    us = (np.arange(w, dtype=np.float64) - cx) / fx
    vs = (np.arange(h, dtype=np.float64) - cy) / fy
    cam = np.empty((h, w, 3))
    cam[..., 0] = us[None, :] * z
    cam[..., 1] = vs[:, None] * z
    cam[..., 2] = z
    R, t = T_world_camera[:3, :3], T_world_camera[:3, 3]
    return cam @ R.T + t


def project(points_world: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray) -> np.ndarray:
    """Pixel coordinates (N, 2) of world points (N, 3); NaN for points behind the camera."""
    T_camera_world = np.linalg.inv(T_world_camera)
    cam = np.asarray(points_world, float) @ T_camera_world[:3, :3].T + T_camera_world[:3, 3]
    z = cam[:, 2:3]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = (cam @ np.asarray(K, float).T)[:, :2] / z
    uv[(z[:, 0] <= 1e-9)] = np.nan
    return uv


class Camera(Protocol):
    """Anything that delivers frames: a simulated, a real or a replayed camera."""

    name: str

    def frame(self) -> Frame:
        """The next frame; a camera that cannot deliver one raises :class:`CameraError`."""
        ...

    def close(self) -> None: ...
