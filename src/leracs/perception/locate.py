"""Finding a box whose marker is covered, by its colour and its depth.

A case with a block standing on its marker shows no marker, but its floor and walls
still show its colour all around the block. Given roughly where it is (under the block
the user says is in it) and what it is (colour, size), :func:`locate_box` gathers the
pixels of that colour near there in each frame, casts them onto the table with the
depth image, and fits the smallest rectangle around them: its centre and turn are the
box's, where its size agrees with the box's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.colour import COLOUR_NAMES, colour_classes

#: How far beyond the box's half diagonal a pixel may lie from the rough position (m):
#: a block in a case stands at most half the case's inner width less its own from the
#: centre, 5 cm for the thesis's case and cube.
SEARCH_MARGIN_M = 0.06
#: Heights (m) a pixel of the box may have: its floor and walls, and a little above.
Z_RANGE_M = (-0.005, 0.01)
#: Fewest pixels, over all frames, for a fit.
MIN_PIXELS = 200
#: The fitted rectangle's sides must be within this share of the box's sides.
SIZE_TOLERANCE = 0.2


@dataclass(frozen=True)
class Located:
    """A box found by its colour: centre (x, y) on the table (m) and its turn about z (rad)."""

    centre_xy_m: np.ndarray
    yaw_rad: float
    size_xy_m: tuple[float, float]
    pixels: int


def box_pixels_xy(frame: Frame, colour: str, near_xy_m: np.ndarray, reach_m: float, top_m: float) -> np.ndarray:
    """Table points (N, 2) m of the pixels of *colour* in *frame* within *reach_m* of
    *near_xy_m* and no higher than *top_m* above the table."""
    if frame.depth is None or not frame.has_pose or colour not in COLOUR_NAMES:
        return np.zeros((0, 2))
    classes = colour_classes(frame.rgb)
    points = frame.points_world()
    mask = classes == COLOUR_NAMES.index(colour)
    mask &= np.all(np.isfinite(points), axis=-1)
    z = points[..., 2]
    mask &= (z >= Z_RANGE_M[0]) & (z <= top_m + Z_RANGE_M[1])
    mask &= np.linalg.norm(points[..., :2] - np.asarray(near_xy_m[:2], float), axis=-1) <= reach_m
    return points[mask][:, :2]


def locate_box(
    frames: Sequence[Frame], colour: str, near_xy_m: np.ndarray, size_m: tuple[float, float, float]
) -> Located | None:
    """The box of *colour* and *size_m* (x, y, z) near *near_xy_m*, or None where the
    frames do not show one of that size there."""
    reach = 0.5 * math.hypot(size_m[0], size_m[1]) + SEARCH_MARGIN_M
    found = [box_pixels_xy(f, colour, near_xy_m, reach, size_m[2]) for f in frames]
    xy = np.concatenate(found) if found else np.zeros((0, 2))
    if len(xy) < MIN_PIXELS:
        return None
    (cx, cy), (w, h), angle_deg = cv2.minAreaRect(xy.astype(np.float32))
    sides, wanted = sorted((float(w), float(h))), sorted((float(size_m[0]), float(size_m[1])))
    if any(abs(s - t) > SIZE_TOLERANCE * t for s, t in zip(sides, wanted, strict=True)):
        return None
    yaw = math.radians(float(angle_deg))
    if float(w) < float(h):  # the box's x side taken as its longer one
        yaw += math.pi / 2
    yaw = (yaw + math.pi / 2) % math.pi - math.pi / 2
    return Located(np.array([cx, cy], float), yaw, (float(w), float(h)), len(xy))
