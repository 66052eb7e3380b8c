"""The Camera protocol and the Frame it delivers.

Frames use the OpenCV camera convention: x right, y down, z forward (optical axis).
``T_world_camera`` maps camera coordinates to world coordinates (the robot base frame,
metres); for a wrist camera it comes from the arm's forward kinematics.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Protocol

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from leracs.perception.errors import CameraError

#: How many OpenCV distortion coefficients a camera.json may give (k1 k2 p1 p2 [k3 [k4 k5 k6
#: [s1 s2 s3 s4 [tx ty]]]]).
DIST_LENGTHS = (4, 5, 8, 12, 14)


class CameraInfo(BaseModel):
    """What a ``camera.json`` holds: intrinsics K (3x3, px), OpenCV distortion
    coefficients ``dist`` (k1 k2 p1 p2 k3, optionally k4-k6; none for a pinhole), pose
    (4x4, m; leave it out for a photo with no known pose) and image size (px)."""

    model_config = ConfigDict(frozen=True)

    K: list[list[float]] = Field(description="pinhole matrix, pixels")
    dist: list[float] | None = Field(None, description="OpenCV distortion coefficients k1 k2 p1 p2 k3 [k4 k5 k6]")
    T_world_camera: list[list[float]] | None = Field(
        default_factory=lambda: np.eye(4).tolist(), description="world-from-camera, OpenCV frame; null: unknown"
    )
    width: int
    height: int
    name: str = "camera"

    @field_validator("dist")
    @classmethod
    def _dist_length(cls, value: list[float] | None) -> list[float] | None:
        if value is not None and len(value) not in DIST_LENGTHS:
            raise ValueError(f"dist must hold 4, 5, 8, 12 or 14 coefficients (k1 k2 p1 p2 k3 ...), got {len(value)}")
        return value

    @field_validator("K")
    @classmethod
    def _k_shape(cls, value: list[list[float]]) -> list[list[float]]:
        if np.asarray(value, dtype=float).shape != (3, 3):
            raise ValueError("K must be a 3x3 matrix")
        return value

    @field_validator("T_world_camera")
    @classmethod
    def _t_shape(cls, value: list[list[float]] | None) -> list[list[float]] | None:
        if value is not None and np.asarray(value, dtype=float).shape != (4, 4):
            raise ValueError("T_world_camera must be a 4x4 matrix")
        return value

    @classmethod
    def read(cls, path: Path) -> CameraInfo:
        """Read a ``camera.json``; a missing or malformed file is a :class:`CameraError`."""
        try:
            data = json.loads(path.read_text())
            if isinstance(data, dict) and "name" not in data and isinstance(data.get("camera"), str):
                data["name"] = data["camera"]
            if isinstance(data, dict) and "T_world_camera" not in data:
                data["T_world_camera"] = None  # a photo with no pose
            return cls.model_validate(data)
        except (OSError, json.JSONDecodeError, ValueError) as exc:
            raise CameraError(
                f"cannot read camera file {path}: {_first_problem(exc)}; expected JSON with "
                "K (3x3), width, height, optional dist (k1 k2 p1 p2 k3 ...) and T_world_camera (4x4)"
            ) from None

    def write(self, path: Path) -> None:
        path.write_text(self.model_dump_json(indent=2))

    @property
    def K_array(self) -> np.ndarray:
        return np.asarray(self.K, dtype=float)

    @property
    def T_array(self) -> np.ndarray:
        """The pose, or the identity when the file gives none (see ``has_pose``)."""
        return np.eye(4) if self.T_world_camera is None else np.asarray(self.T_world_camera, dtype=float)

    @property
    def has_pose(self) -> bool:
        return self.T_world_camera is not None

    @property
    def dist_array(self) -> np.ndarray | None:
        return None if self.dist is None else np.asarray(self.dist, dtype=float)


def _first_problem(exc: Exception) -> str:
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    if len(lines) >= 3 and "validation error" in lines[0]:
        return f"{lines[1]}: {lines[2]}"
    return lines[0] if lines else type(exc).__name__


@dataclass(frozen=True)
class Frame:
    """One image from a camera.

    rgb: (H, W, 3) uint8; depth: (H, W) float32 metres along the optical axis (0 or NaN
    where unknown), or None; K: (3, 3) pixels; T_world_camera: (4, 4) metres (the
    identity with ``has_pose`` False when the pose is unknown); dist: OpenCV distortion
    coefficients of the lens, or None for a pinhole image (see :func:`undistorted`).
    """

    rgb: np.ndarray
    K: np.ndarray
    T_world_camera: np.ndarray = field(default_factory=lambda: np.eye(4))
    depth: np.ndarray | None = None
    camera: str = "camera"
    dist: np.ndarray | None = None
    has_pose: bool = True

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
            dist=None if self.dist is None else np.asarray(self.dist, float).ravel().tolist(),
            T_world_camera=np.asarray(self.T_world_camera, float).tolist() if self.has_pose else None,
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


def undistorted(frame: Frame) -> Frame:
    """*frame* resampled to the ideal pinhole camera of the same K (rgb bilinear, depth
    nearest), so that every pixel maps to its ray through K alone: marker PnP, depth
    back-projection and masks on the plane then need no distortion model. A frame
    without distortion comes back as it is."""
    if frame.dist is None or not np.any(np.asarray(frame.dist, float)):
        return frame
    map_x, map_y = _undistort_maps(
        np.asarray(frame.K, float).tobytes(), np.asarray(frame.dist, float).ravel().tobytes(), frame.width, frame.height
    )
    rgb = cv2.remap(frame.rgb, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
    depth = None
    if frame.depth is not None:
        depth = cv2.remap(frame.depth.astype(np.float32), map_x, map_y, cv2.INTER_NEAREST,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    return dataclasses.replace(frame, rgb=np.ascontiguousarray(rgb), depth=depth, dist=None)


@lru_cache(maxsize=8)
def _undistort_maps(K_bytes: bytes, dist_bytes: bytes, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    K = np.frombuffer(K_bytes, float).reshape(3, 3)
    dist = np.frombuffer(dist_bytes, float)
    map_x, map_y = cv2.initUndistortRectifyMap(K, dist, None, K, (width, height), cv2.CV_32FC1)
    return map_x, map_y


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
