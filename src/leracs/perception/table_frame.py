"""A table frame for a photo with no known camera pose, from the markers alone.

Markers lying flat face up share the table's normal, and their heights above it are
those the catalogue's kinds give (a case's marker on its floor, a cube's on its top). The
frame: z along the markers' mean normal, its origin under the camera's optical centre on
the table plane that best explains the markers' heights, x along the image's right.
Positions described in it are relative to the table; :func:`camera_positions` turns
them back into the camera frame, the only frame such a photo knows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from leracs.perception.catalogue import Catalogue
from leracs.perception.kinds import KIND_MODELS
from leracs.perception.markers import MarkerDetection

#: Markers whose normal is further than this from the mean (cos) are not lying flat.
FLAT_COS = 0.9


def table_from_camera(detections: Sequence[MarkerDetection], catalogue: Catalogue) -> np.ndarray | None:
    """T_table_camera (4, 4) from markers detected in a frame whose pose was the
    identity (their poses are in the camera frame); None without markers."""
    if not detections:
        return None
    normals = np.array([d.T_camera_marker[:3, 2] for d in detections])
    centres = np.array([d.T_camera_marker[:3, 3] for d in detections])
    mean = normals.mean(axis=0)
    mean /= np.linalg.norm(mean)
    flat = normals @ mean >= FLAT_COS
    if flat.any():
        mean = normals[flat].mean(axis=0)
        mean /= np.linalg.norm(mean)
    z_axis = mean  # in the camera frame, pointing up from the table (towards the camera)
    heights = centres[flat] @ z_axis if flat.any() else centres @ z_axis
    offset = _table_offset(heights, sorted({KIND_MODELS[e.kind].marker_height_m for e in catalogue.kinds}))
    x_axis = np.array([1.0, 0.0, 0.0]) - z_axis * z_axis[0]
    x_axis /= np.linalg.norm(x_axis)
    y_axis = np.cross(z_axis, x_axis)
    R_camera_table = np.column_stack([x_axis, y_axis, z_axis])
    origin_camera = z_axis * offset  # the foot of the camera centre on the table plane
    T_camera_table = np.eye(4)
    T_camera_table[:3, :3], T_camera_table[:3, 3] = R_camera_table, origin_camera
    return np.linalg.inv(T_camera_table)


def _table_offset(heights: np.ndarray, marker_heights_m: Sequence[float]) -> float:
    """The plane height (along the normal, camera frame) below which the markers at
    *heights* best sit at the catalogue's marker heights."""
    candidates = [float(h) - m for h in heights for m in marker_heights_m]
    best, best_cost = candidates[0], float("inf")
    for c in candidates:
        cost = sum(min(abs(float(h) - c - m) for m in marker_heights_m) for h in heights)
        if cost < best_cost - 1e-9 or (abs(cost - best_cost) <= 1e-9 and c < best):
            best, best_cost = c, cost
    return best


def camera_positions(positions_table_m: np.ndarray, T_table_camera: np.ndarray) -> np.ndarray:
    """Table-frame points (N, 3) m in the camera frame."""
    T_camera_table = np.linalg.inv(T_table_camera)
    pts = np.atleast_2d(np.asarray(positions_table_m, float))
    return pts @ T_camera_table[:3, :3].T + T_camera_table[:3, 3]
