"""Time-parameterised paths: minimum-jerk timing, straight Cartesian lines, joint moves.

Positions in metres, orientations as unit quaternions (w, x, y, z), times in seconds.
A path starts and ends at rest (zero velocity and acceleration), so segments can be
chained at their end points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Peak speed of a minimum-jerk profile divided by its mean speed.
MIN_JERK_PEAK_RATIO = 1.875


def min_jerk(s: float) -> float:
    """Minimum-jerk blend 10s^3 - 15s^4 + 6s^5 of a phase s in [0, 1] (clipped)."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def min_jerk_duration_s(distance: float, peak_speed: float, minimum_s: float = 0.0) -> float:
    """Duration of a minimum-jerk move over *distance* that peaks at *peak_speed*."""
    if peak_speed <= 0.0:
        raise ValueError("peak_speed must be positive")
    return max(minimum_s, MIN_JERK_PEAK_RATIO * abs(distance) / peak_speed)


def quat_normalized(quat_wxyz: np.ndarray) -> np.ndarray:
    """The unit quaternion (4,) with non-negative w representing the same rotation."""
    q = np.asarray(quat_wxyz, dtype=float).reshape(4)
    norm = float(np.linalg.norm(q))
    if not math.isfinite(norm) or norm < 1e-9:
        raise ValueError("a quaternion needs a non-zero finite norm")
    q = q / norm
    return -q if q[0] < 0.0 else q


def quat_angle_rad(q_a: np.ndarray, q_b: np.ndarray) -> float:
    """Angle (rad, 0..pi) of the rotation between two unit quaternions."""
    dot = abs(float(np.dot(q_a, q_b)))
    return 2.0 * math.acos(min(1.0, dot))


def slerp(q_a: np.ndarray, q_b: np.ndarray, s: float) -> np.ndarray:
    """Spherical interpolation along the shorter arc from unit q_a (s=0) to q_b (s=1);
    *s* a rounding error outside 0..1 (a timed profile's last sample) is taken as the end."""
    from mink.lie import SO3  # imported when first needed: mink takes seconds to import

    s = min(1.0, max(0.0, float(s)))
    return np.asarray(SO3(wxyz=np.asarray(q_a, float)).interpolate(SO3(wxyz=np.asarray(q_b, float)), s).wxyz)


@dataclass(frozen=True)
class CartesianSegment:
    """A straight line of the TCP with a slerped orientation, minimum-jerk timed."""

    start_m: np.ndarray
    end_m: np.ndarray
    start_quat_wxyz: np.ndarray
    end_quat_wxyz: np.ndarray
    duration_s: float

    @staticmethod
    def between(
        start_m: np.ndarray,
        start_quat_wxyz: np.ndarray,
        end_m: np.ndarray,
        end_quat_wxyz: np.ndarray,
        *,
        max_speed_mps: float,
        max_angular_speed_rps: float,
        minimum_s: float = 0.2,
    ) -> CartesianSegment:
        """The segment from start to end, as slow as the slower of its two motions."""
        q_a, q_b = quat_normalized(start_quat_wxyz), quat_normalized(end_quat_wxyz)
        distance = float(np.linalg.norm(np.asarray(end_m) - np.asarray(start_m)))
        duration = max(
            min_jerk_duration_s(distance, max_speed_mps, minimum_s),
            min_jerk_duration_s(quat_angle_rad(q_a, q_b), max_angular_speed_rps, minimum_s),
        )
        return CartesianSegment(np.asarray(start_m, float), np.asarray(end_m, float), q_a, q_b, duration)

    @property
    def length_m(self) -> float:
        return float(np.linalg.norm(self.end_m - self.start_m))

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) and quaternion (4,) at time t_s after the segment's start."""
        s = min_jerk(t_s / self.duration_s) if self.duration_s > 0.0 else 1.0
        position = self.start_m + s * (self.end_m - self.start_m)
        return position, slerp(self.start_quat_wxyz, self.end_quat_wxyz, s)


@dataclass(frozen=True)
class JointSegment:
    """A minimum-jerk move between two joint configurations (rad)."""

    start_rad: np.ndarray
    end_rad: np.ndarray
    duration_s: float

    @staticmethod
    def between(
        start_rad: np.ndarray,
        end_rad: np.ndarray,
        *,
        max_joint_speed_rps: float,
        minimum_s: float = 0.3,
    ) -> JointSegment:
        largest = float(np.max(np.abs(np.asarray(end_rad) - np.asarray(start_rad))))
        duration = min_jerk_duration_s(largest, max_joint_speed_rps, minimum_s)
        return JointSegment(np.asarray(start_rad, float), np.asarray(end_rad, float), duration)

    def sample(self, t_s: float) -> np.ndarray:
        s = min_jerk(t_s / self.duration_s) if self.duration_s > 0.0 else 1.0
        return np.asarray(self.start_rad + s * (self.end_rad - self.start_rad))
