"""The fuse rack's unmarked fixtures (rail, bus bars), found by colour at their heights."""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from leracs.perception.colour import COLOUR_NAMES
from leracs.perception.kinds import BUS_BARS_SIZE_M, RAIL_SIZE_M
from leracs.perception.markers import MarkerDetection
from leracs.perception.observed import BUS_BARS, FUSE_RAIL, TABLE, Footprint, ObservedObject, View
from leracs.scene.entities import State
from leracs.scene.layout import ObjectKind

#: Fewest pixels for a fixture (rail, bus bars) to count as seen.
MIN_FIXTURE_PIXELS = 60
MIN_RAIL_LENGTH_M = 0.15
MAX_BARS_WIDTH_M = 0.05
#: Pieces of a fixture's mask smaller than this share of its largest piece are left out.
MAIN_REGION_SHARE = 0.25


def fixtures_of(views: Sequence[View]) -> list[ObservedObject]:
    """The rail and the bus bars, each from the first frame that shows it."""
    out: dict[str, ObservedObject] = {}
    for view in views:
        for fixture in _fixtures(view, ()):
            out.setdefault(str(fixture.entity), fixture)
    return list(out.values())


def _fixtures(view: View, detections: Sequence[MarkerDetection]) -> list[ObservedObject]:
    """The fuse rail and bus bars, found by colour at their heights (needs depth)."""
    if view.points is None:
        return []
    z = view.points[..., 2]
    rail_top = RAIL_SIZE_M[2]
    bars_top = rail_top + BUS_BARS_SIZE_M[2]
    copper = (view.classes == COLOUR_NAMES.index("orange")) & (z > bars_top - 0.01) & (z < bars_top + 0.005)
    grey = np.isin(view.classes, [COLOUR_NAMES.index("grey"), COLOUR_NAMES.index("white")])
    rail = _largest_region(grey & (np.abs(z - rail_top) < 0.004))
    copper = _largest_region(copper)
    bars_rect = _rect(view.points[copper]) if copper.sum() >= MIN_FIXTURE_PIXELS else None
    rail_rect = _rect(view.points[rail]) if rail.sum() >= MIN_FIXTURE_PIXELS else None
    if rail_rect is not None and max(rail_rect[1]) < MIN_RAIL_LENGTH_M:
        rail_rect = None
    # Bus bars are long and narrow; a copper-looking patch of another shape (a case's
    # walls in warm light) is not them.
    if bars_rect is not None and (max(bars_rect[1]) < MIN_RAIL_LENGTH_M or min(bars_rect[1]) > MAX_BARS_WIDTH_M):
        bars_rect = None
    out: list[ObservedObject] = []
    if rail_rect is None and bars_rect is not None:
        (cx, cy), _, yaw = bars_rect
        rail_rect = ((cx, cy), (RAIL_SIZE_M[0], RAIL_SIZE_M[1]), yaw)
    if rail_rect is not None:
        (cx, cy), (sx, sy), yaw = rail_rect
        foot = Footprint((cx, cy), yaw, (max(sx, RAIL_SIZE_M[0]), max(sy, RAIL_SIZE_M[1]), rail_top), 0.0)
        out.append(ObservedObject(FUSE_RAIL, ObjectKind.FUSE_RAIL, "grey", np.array([cx, cy, rail_top]),
                                  yaw, foot, State.on(TABLE)))
    if bars_rect is not None:
        (cx, cy), (sx, sy), yaw = bars_rect
        foot = Footprint((cx, cy), yaw, (sx, sy, BUS_BARS_SIZE_M[2]), rail_top)
        out.append(ObservedObject(BUS_BARS, ObjectKind.BUS_BARS, "orange", np.array([cx, cy, bars_top]),
                                  yaw, foot, State.on(FUSE_RAIL)))
    return out


def _largest_region(mask: np.ndarray) -> np.ndarray:
    """The 8-connected regions of *mask* (H, W) bool of at least MAIN_REGION_SHARE of the
    largest one's pixels: a fixture is one or two large pieces (bus bars split the rail's
    top), and small patches of its colour at its height elsewhere (a grey box's top) are
    not part of it."""
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 2:
        return mask
    areas = stats[1:, cv2.CC_STAT_AREA]
    big = 1 + np.nonzero(areas >= MAIN_REGION_SHARE * areas.max())[0]
    return np.asarray(np.isin(labels, big))


def _rect(points: np.ndarray) -> tuple[tuple[float, float], tuple[float, float], float] | None:
    """Oriented rectangle ((cx, cy), (size along yaw, across), yaw) of world points (N, 3)."""
    xy = points[np.all(np.isfinite(points), axis=1), :2].astype(np.float32)
    if len(xy) < 3:
        return None
    (cx, cy), (w, h), angle = cv2.minAreaRect(xy)
    yaw = math.radians(angle)
    # Long side along y of the rectangle's frame, as the rail's size is (width, length).
    if w > h:
        w, h, yaw = h, w, yaw + math.pi / 2
    return (float(cx), float(cy)), (float(w), float(h)), yaw
