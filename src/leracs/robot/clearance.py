"""What the arm knows of its surroundings while it moves, and the travel height it gives.

An arm knows the table only from its observations: the markers perception located (each
with its object's size, so its top), the unknown obstacles depth showed, and what the hand
holds (how far the held object hangs below the TCP, from where it was grasped). The
executor hands these to the robot before every step (:class:`Surroundings`); both robots,
simulated and real, travel at :func:`travel_height_m` and word a blocked motion with
:meth:`Surroundings.describe_near`. Lengths in metres, in the robot base frame.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from leracs.robot.markers import MarkerInfo, MarkerMap, is_unmarked

#: How far the fingertips reach below the TCP (m), for lift clearance.
FINGERTIP_BELOW_TCP_M = 0.012
#: A blocked TCP this close to an object's footprint (m) is said to be near it.
NEAR_M = 0.06
UNKNOWN_OBSTACLE = "an unknown obstacle"


@dataclass(frozen=True)
class Obstacle:
    """Something perception reports on the table: a footprint (centre, half sizes, yaw) and its top."""

    label: str
    centre_m: tuple[float, float]
    half_size_m: tuple[float, float]
    top_z_m: float
    yaw_rad: float = 0.0

    def distance_m(self, xy: np.ndarray) -> float:
        """Distance (m) in the table plane from *xy* to the footprint (0 inside)."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        dx, dy = float(xy[0]) - self.centre_m[0], float(xy[1]) - self.centre_m[1]
        u, v = abs(c * dx + s * dy), abs(-s * dx + c * dy)
        return math.hypot(max(u - self.half_size_m[0], 0.0), max(v - self.half_size_m[1], 0.0))


@dataclass(frozen=True)
class Surroundings:
    """The known obstacles and how far what the hand holds hangs below the TCP (0: nothing)."""

    obstacles: tuple[Obstacle, ...] = ()
    held_hang_m: float = 0.0
    held_label: str = ""

    def tallest_top_m(self) -> float:
        """The highest known top (m; 0, the table, when nothing is known)."""
        return max((o.top_z_m for o in self.obstacles), default=0.0)

    def describe_near(self, tcp_m: np.ndarray) -> str:
        """What known obstacle is nearest the TCP in the table plane (within NEAR_M), or
        "an unknown obstacle"."""
        nearest = min(self.obstacles, key=lambda o: o.distance_m(tcp_m), default=None)
        if nearest is None or nearest.distance_m(tcp_m) > NEAR_M:
            return UNKNOWN_OBSTACLE
        return nearest.label


def travel_height_m(
    start_m: np.ndarray,
    target_m: np.ndarray,
    *,
    floor_m: float,
    clearance_m: float,
    surroundings: Surroundings,
    max_z_m: float,
) -> float:
    """The lowest TCP height of a "lift" move: at least *floor_m*, high enough that the
    fingertips or what the hand holds clear the tallest known top by *clearance_m*, and
    no higher than the lower end of the move needs (an end above that height travels
    there anyway); capped at *max_z_m*."""
    hang = max(FINGERTIP_BELOW_TCP_M, surroundings.held_hang_m)
    z = max(
        floor_m,
        surroundings.tallest_top_m() + hang + clearance_m,
        min(float(start_m[2]), float(target_m[2])),
    )
    return min(z, max_z_m)


def marker_label(info: MarkerInfo) -> str:
    if is_unmarked(info.marker_id):
        return f'the unmarked obstacle "{info.marker_id}" perception found on the table'
    kind = info.kind.value.replace("_", " ") if info.kind is not None else "object"
    return f'the {kind} with marker "{info.marker_id}"'


def marker_obstacle(info: MarkerInfo) -> Obstacle:
    sx, sy, _ = info.size_m if info.size_m is not None else (0.045, 0.045, info.height_m)
    centre = (float(info.position_m[0]), float(info.position_m[1]))
    return Obstacle(marker_label(info), centre, (0.5 * sx, 0.5 * sy), info.top_z_m, info.yaw_rad)


def surroundings_of(
    markers: MarkerMap, held: str | None = None, held_offset_m: float = 0.0, extra: Iterable[Obstacle] = ()
) -> Surroundings:
    """The surroundings that the markers of *markers* (all but the held one), the *extra*
    obstacles (depth) and the held object (grasped *held_offset_m* above its bottom) make."""
    obstacles = tuple(marker_obstacle(m) for key, m in markers.items() if key != held) + tuple(extra)
    info = markers.get(held) if held is not None else None
    label = marker_label(info) if info is not None else ""
    return Surroundings(obstacles, held_hang_m=held_offset_m if held is not None else 0.0, held_label=label)
