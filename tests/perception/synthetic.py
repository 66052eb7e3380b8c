"""Synthetic frames without the simulator: marker plates warped into a pinhole camera.

A camera looks at the table plane z = 0 (world frame: the robot base frame); each marker
plate lies flat at its own height. The depth image is the exact plane depth, so the depth
refinement can be checked against the true centre.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from leracs.perception.camera import Frame, project
from leracs.scene.layout import MARKER_DICTIONARY, MARKER_SIZE_M


def look_down_camera(
    position_m: tuple[float, float, float] = (0.5, 0.0, 0.8),
    tilt_rad: float = 0.0,
) -> np.ndarray:
    """T_world_camera (4, 4): optical axis down, image right = world -y, image down = -x;
    *tilt_rad* rotates the camera about its own x axis."""
    R = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    c, s = math.cos(tilt_rad), math.sin(tilt_rad)
    R = R @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, position_m
    return T


def intrinsics(width: int = 640, height: int = 480, fovy_deg: float = 45.0) -> np.ndarray:
    f = 0.5 * height / math.tan(math.radians(fovy_deg) / 2)
    return np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2], [0, 0, 1.0]])


def plate_image(marker_id: int, cell_px: int = 20) -> np.ndarray:
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, MARKER_DICTIONARY))
    square = cv2.aruco.generateImageMarker(dictionary, marker_id, 6 * cell_px, borderBits=1)
    return cv2.copyMakeBorder(square, cell_px, cell_px, cell_px, cell_px, cv2.BORDER_CONSTANT, value=255)


def marker_frame(
    markers: list[tuple[int, tuple[float, float, float], float]],
    *,
    T_world_camera: np.ndarray | None = None,
    width: int = 640,
    height: int = 480,
    with_depth: bool = True,
    background: tuple[int, int, int] = (150, 120, 90),
) -> Frame:
    """A frame showing each (id, centre (m), yaw (rad)) marker lying face-up."""
    T = look_down_camera() if T_world_camera is None else T_world_camera
    K = intrinsics(width, height)
    rgb = np.empty((height, width, 3), np.uint8)
    rgb[:] = background
    cam = T[:3, 3]
    rays = _pixel_rays(K, T, width, height)
    depth = np.full((height, width), np.nan, np.float32)
    # table plane z = 0 first, then plates from far to near
    depth[:] = _plane_depth(rays, cam, T, 0.0)
    plate_edge = MARKER_SIZE_M * 8 / 6
    for marker_id, centre, yaw in sorted(markers, key=lambda m: m[1][2]):
        plate = plate_image(marker_id)
        n = plate.shape[0]
        c, s = math.cos(yaw), math.sin(yaw)
        h = plate_edge / 2
        # image corners of the plate: tl, tr, br, bl with marker x along yaw, y along yaw+90°
        local = [(-h, h), (h, h), (h, -h), (-h, -h)]
        world = np.array(
            [[centre[0] + c * x - s * y, centre[1] + s * x + c * y, centre[2]] for x, y in local]
        )
        uv = project(world, K, T).astype(np.float32)
        src = np.array([[-0.5, -0.5], [n - 0.5, -0.5], [n - 0.5, n - 0.5], [-0.5, n - 0.5]], np.float32)
        H = cv2.getPerspectiveTransform(src, uv)
        warped = cv2.warpPerspective(plate, H, (width, height), flags=cv2.INTER_NEAREST)
        inside = cv2.warpPerspective(np.ones_like(plate), H, (width, height), flags=cv2.INTER_NEAREST) > 0
        rgb[inside] = warped[inside][:, None]
        depth[inside] = _plane_depth(rays, cam, T, centre[2])[inside]
    return Frame(rgb=rgb, K=K, T_world_camera=T, depth=depth if with_depth else None, camera="synthetic")


def _pixel_rays(K: np.ndarray, T: np.ndarray, width: int, height: int) -> np.ndarray:
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u, float)], -1)
    return cam  # camera-frame rays with z = 1


def _plane_depth(rays_cam: np.ndarray, cam_pos: np.ndarray, T: np.ndarray, z_plane: float) -> np.ndarray:
    world_dirs = rays_cam @ T[:3, :3].T
    t = (z_plane - cam_pos[2]) / world_dirs[..., 2]
    return t.astype(np.float32)  # rays have camera z = 1, so t is the depth


def crop(frame: Frame, x0: int, y0: int, x1: int, y1: int) -> Frame:
    """The part [y0:y1, x0:x1] of *frame* as a frame of its own: the same camera with its
    principal point moved, so world positions read from it are unchanged."""
    K = np.asarray(frame.K, float).copy()
    K[0, 2] -= x0
    K[1, 2] -= y0
    depth = None if frame.depth is None else frame.depth[y0:y1, x0:x1].copy()
    rgb = np.ascontiguousarray(frame.rgb[y0:y1, x0:x1])
    return Frame(rgb=rgb, K=K, T_world_camera=frame.T_world_camera, depth=depth, camera=frame.camera)
