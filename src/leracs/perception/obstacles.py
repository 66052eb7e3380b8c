"""Unknown obstacles: what stands on the table and carries no marker, found from depth.

Every frame with depth adds its world points to a grid of CELL_M cells over the table.
A point counts when it stands MIN_HEIGHT_M or more above the table plane (fitted to the
frame's own low points, so a camera pose a little off does not lift the far side of the
table), below MAX_HEIGHT_M (higher points are the arm), inside the table area, and
outside every object perception already explains (its footprint grown by
KNOWN_MARGIN_M; a fuse holder by its drawer's travel as well). The cells that enough
points fill, after an opening that removes single-cell noise, form connected regions;
each region of MIN_AREA_M2 or more, MIN_WIDTH_M wide or more, is one obstacle: its rotated bounding rectangle, as
tall as its highest cells (the 90th percentile of their heights).

Frames: the world (robot base) frame of the views' points; metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from leracs.perception.observed import Footprint, ObservedObject, View
from leracs.scene.layout import VISIBLE_AREA_M, ObjectKind

CELL_M = 0.005
#: Points this far above the fitted table plane or more belong to something on the table (m).
MIN_HEIGHT_M = 0.012
#: Points higher than this (m) are the arm or what it holds, not something on the table.
MAX_HEIGHT_M = 0.16
#: How far around a known object's footprint its own points may fall (depth edges, a
#: footprint read from the marker a few millimetres off), m.
KNOWN_MARGIN_M = 0.015
#: How far a fuse holder's drawer, handle and body reach past its footprint (m).
DRAWER_TRAVEL_M = 0.07
#: Fewest points for a cell to count, and the smallest region that is an obstacle (m^2).
MIN_POINTS_PER_CELL = 2
MIN_AREA_M2 = 6e-4
#: Regions narrower than this (m) are slivers along a known object's edge, not a thing.
MIN_WIDTH_M = 0.02
#: Points within this of the plane (m) fit it; a refit keeps those within PLANE_INLIER_M.
PLANE_BAND_M = 0.02
PLANE_INLIER_M = 0.004
#: The area searched (x0, x1, y0, y1 m): the visible table, a little wider.
AREA_M = (VISIBLE_AREA_M[0] - 0.04, VISIBLE_AREA_M[1] + 0.04, VISIBLE_AREA_M[2] - 0.04, VISIBLE_AREA_M[3] + 0.04)


def unknown_obstacles(views: Sequence[View], known: Sequence[ObservedObject]) -> tuple[Footprint, ...]:
    """The footprints (bottom on the table, z size their height) of the unmarked things
    that stand on the table in *views*, apart from the *known* objects."""
    x0, x1, y0, y1 = AREA_M
    shape = (math.ceil((x1 - x0) / CELL_M), math.ceil((y1 - y0) / CELL_M))
    counts = np.zeros(shape, np.int32)
    tops = np.zeros(shape, np.float64)
    regions = [_known_region(o) for o in known]
    for view in views:
        if view.points is None:
            continue
        # One contiguous array per coordinate: the masks over the frame's ~3 x 10^5 points
        # run at memory speed.
        x, y, z = np.ascontiguousarray(view.points.reshape(-1, 3).T)
        # NaN coordinates fail every comparison, so this also drops points without depth.
        area = (x >= x0) & (x < x1) & (y >= y0) & (y < y1) & np.isfinite(z)
        x, y, z = x[area], y[area], z[area]
        if len(x) == 0:
            continue
        height = z - _table_plane(x, y, z)
        keep = (height >= MIN_HEIGHT_M) & (z <= MAX_HEIGHT_M)
        # Most points are the table: the footprint tests run on the few that stand above it.
        pts, height = np.stack([x[keep], y[keep]], axis=1), height[keep]
        for region in regions:
            if len(pts) == 0:
                break
            outside = ~_inside(region, pts)
            pts, height = pts[outside], height[outside]
        if len(pts) == 0:
            continue
        i = ((pts[:, 0] - x0) / CELL_M).astype(int)
        j = ((pts[:, 1] - y0) / CELL_M).astype(int)
        flat = i * shape[1] + j
        counts += np.bincount(flat, minlength=counts.size).reshape(shape).astype(np.int32)
        np.maximum.at(tops.reshape(-1), flat, height)
    occupied = (counts >= MIN_POINTS_PER_CELL).astype(np.uint8)
    occupied = np.asarray(cv2.morphologyEx(occupied, cv2.MORPH_OPEN, np.ones((2, 2), np.uint8)))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(occupied, connectivity=8)
    out: list[Footprint] = []
    for label in range(1, n):
        if stats[label, cv2.CC_STAT_AREA] * CELL_M * CELL_M < MIN_AREA_M2:
            continue
        ii, jj = np.nonzero(labels == label)
        xy = np.stack([x0 + (ii + 0.5) * CELL_M, y0 + (jj + 0.5) * CELL_M], axis=1).astype(np.float32)
        (cx, cy), (w, h), angle = cv2.minAreaRect(xy)
        if min(w, h) + CELL_M < MIN_WIDTH_M:
            continue
        top = float(np.percentile(tops[ii, jj], 90.0))
        out.append(Footprint((float(cx), float(cy)), math.radians(angle), (w + CELL_M, h + CELL_M, top), 0.0))
    return tuple(sorted(out, key=lambda f: (round(f.centre_xy_m[0], 3), round(f.centre_xy_m[1], 3))))


def _table_plane(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The table's height under each point (*x*, *y*, *z*: (N,) each): a plane fitted to
    the points near z = 0, refitted to its inliers (0 where too few points show the table)."""
    band = np.abs(z) < PLANE_BAND_M
    lx, ly, lz = x[band], y[band], z[band]
    if len(lz) < 100:
        return np.zeros(len(z))
    coef = np.zeros(3)
    for _ in range(2):
        coef = _plane_fit(lx, ly, lz)
        near = np.abs(lx * coef[0] + ly * coef[1] + coef[2] - lz) < PLANE_INLIER_M
        if near.sum() < 100:
            break
        lx, ly, lz = lx[near], ly[near], lz[near]
    return np.asarray(x * coef[0] + y * coef[1] + coef[2])


def _plane_fit(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(a, b, c) of the least-squares plane z = a x + b y + c, from its 3 x 3 normal
    equations (the same solution as a least-squares solve of the N x 3 system, at a
    fraction of the cost for the ~10^5 table points of a frame)."""
    a = np.stack([x, y, np.ones_like(x)])
    return np.asarray(np.linalg.lstsq(a @ a.T, a @ z, rcond=None)[0])


def _known_region(o: ObservedObject) -> Footprint:
    """*o*'s footprint grown by KNOWN_MARGIN_M; a fuse holder's also by its drawer's
    travel both ways along its x axis (the drawer and its handle stand out in front of
    the body when open, the body behind the drawer's footprint)."""
    f = o.footprint
    extra = DRAWER_TRAVEL_M if o.kind is ObjectKind.FUSE_HOLDER else 0.0
    grow = 2 * KNOWN_MARGIN_M
    return Footprint(f.centre_xy_m, f.yaw_rad, (f.size_m[0] + grow + 2 * extra, f.size_m[1] + grow, f.size_m[2]))


def _inside(f: Footprint, xy: np.ndarray) -> np.ndarray:
    local = f.local(xy)
    return np.asarray((np.abs(local[:, 0]) <= f.size_m[0] / 2) & (np.abs(local[:, 1]) <= f.size_m[1] / 2))
