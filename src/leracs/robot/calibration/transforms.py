"""Homogeneous transforms (4, 4) to and from poses, 6-vectors and errors (metres, radians)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from leracs.robot.base import Pose


def rt(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(4, 4) from a rotation (3, 3) and a translation (3,) in m."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(t, float).reshape(3)
    return T


def pose_matrix(pose: Pose) -> np.ndarray:
    """(4, 4) of a Pose (position m, quaternion w x y z)."""
    w, x, y, z = (float(v) for v in pose.quat_wxyz)
    return rt(Rotation.from_quat([x, y, z, w]).as_matrix(), pose.position_m)


def matrix_pose(T: np.ndarray) -> Pose:
    """The Pose of a (4, 4) transform."""
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return Pose(np.array(T[:3, 3], float), np.array([w, x, y, z]))


def from_vec(v: np.ndarray) -> np.ndarray:
    """(4, 4) from a 6-vector: rotation vector (rad), then translation (m)."""
    return rt(Rotation.from_rotvec(v[:3]).as_matrix(), v[3:])


def to_vec(T: np.ndarray) -> np.ndarray:
    """The 6-vector (rotation vector, translation) of a (4, 4) transform."""
    return np.concatenate([Rotation.from_matrix(T[:3, :3]).as_rotvec(), T[:3, 3]])


def transform_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """Translation (m) and rotation (deg) between two (4, 4) transforms."""
    translation = float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]))
    rotation = float(np.degrees(Rotation.from_matrix(T_a[:3, :3].T @ T_b[:3, :3]).magnitude()))
    return translation, rotation
