"""The footprint of an upright box on the table: what perception reports of an object and
what the planner keeps clear of. One class for both."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

#: Slack (m) on footprints when asking whether a point lies over an object.
FOOTPRINT_MARGIN_M = 0.006


@dataclass(frozen=True)
class Footprint:
    """An upright box: centre (x, y) m, yaw rad (its x axis about world z), size (x, y, z) m
    and the height of its bottom, m. For the planner the z size is the height of whatever
    stands there, with what stands on or in it."""

    centre_xy_m: tuple[float, float]
    yaw_rad: float
    size_m: tuple[float, float, float]
    bottom_z_m: float = 0.0

    @classmethod
    def box(
        cls, centre_m: Sequence[float] | np.ndarray, half_m: Sequence[float], yaw_rad: float, height_m: float = 0.045
    ) -> Footprint:
        """A footprint on the table from its centre (2,) m, half extents (m) and height (m)."""
        size = (2.0 * float(half_m[0]), 2.0 * float(half_m[1]), float(height_m))
        return cls((float(centre_m[0]), float(centre_m[1])), float(yaw_rad), size)

    @cached_property
    def centre_m(self) -> np.ndarray:
        return np.array(self.centre_xy_m, float)

    @property
    def half_m(self) -> tuple[float, float]:
        return 0.5 * self.size_m[0], 0.5 * self.size_m[1]

    @property
    def height_m(self) -> float:
        return self.size_m[2]

    @property
    def top_z_m(self) -> float:
        return self.bottom_z_m + self.size_m[2]

    def local(self, xy: np.ndarray) -> np.ndarray:
        """Coordinates (.., 2) of world points xy (.., 2) in the footprint's frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        d = np.asarray(xy, float)[..., :2] - self.centre_m
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)

    def contains_xy(self, xy: np.ndarray, margin_m: float = FOOTPRINT_MARGIN_M) -> bool:
        lx, ly = self.local(np.asarray(xy, float)[:2])
        return abs(lx) <= self.size_m[0] / 2 + margin_m and abs(ly) <= self.size_m[1] / 2 + margin_m

    def grown(self, half_m: tuple[float, float]) -> Footprint:
        """This rectangle grown by an axis-aligned rectangle of *half_m*: a point of the
        grown one stands for that rectangle touching this one (slightly conservative)."""
        c, s = abs(math.cos(self.yaw_rad)), abs(math.sin(self.yaw_rad))
        hx = self.half_m[0] + half_m[0] * c + half_m[1] * s
        hy = self.half_m[1] + half_m[0] * s + half_m[1] * c
        return Footprint(self.centre_xy_m, self.yaw_rad, (2 * hx, 2 * hy, self.size_m[2]), self.bottom_z_m)

    def separation_m(self, other: Footprint) -> float:
        """The widest gap between the two rectangles along one of their axes (m): positive
        when apart (never more than their true distance), negative by the least overlap when
        they overlap."""
        # Plain floats: the push lattice asks this for every sample of every edge.
        ca, sa = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        cb, sb = math.cos(other.yaw_rad), math.sin(other.yaw_rad)
        (ax, ay), (bx, by) = self.half_m, other.half_m
        dx = other.centre_xy_m[0] - self.centre_xy_m[0]
        dy = other.centre_xy_m[1] - self.centre_xy_m[1]
        gap = -math.inf
        for ux, uy in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
            reach = ax * abs(ca * ux + sa * uy) + ay * abs(-sa * ux + ca * uy)
            reach += bx * abs(cb * ux + sb * uy) + by * abs(-sb * ux + cb * uy)
            gap = max(gap, abs(dx * ux + dy * uy) - reach)
        return gap

    def overlaps(self, other: Footprint, margin_m: float = 0.0) -> bool:
        """True when the two rectangles come closer than *margin_m* (separating axes: exact
        for overlap, and the gap measured along the rectangles' own axes)."""
        delta = other.centre_m - self.centre_m
        a, b = self._axes(), other._axes()
        for axis in (*a, *b):
            reach = sum(h * abs(float(u @ axis)) for h, u in zip(self.half_m, a, strict=True))
            reach += sum(h * abs(float(u @ axis)) for h, u in zip(other.half_m, b, strict=True))
            if abs(float(delta @ axis)) >= reach + margin_m:
                return False
        return True

    def _axes(self) -> tuple[np.ndarray, np.ndarray]:
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return np.array([c, s]), np.array([-s, c])

    def distance_m(self, point_m: np.ndarray) -> float:
        """Distance from *point_m* (2,) to the rectangle (0 inside)."""
        # Plain floats: the planner asks this in its search loops.
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        dx, dy = float(point_m[0]) - self.centre_xy_m[0], float(point_m[1]) - self.centre_xy_m[1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ox, oy = max(abs(lx) - self.half_m[0], 0.0), max(abs(ly) - self.half_m[1], 0.0)
        return math.hypot(ox, oy)
