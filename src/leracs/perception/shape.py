"""Shape evidence around a marker: the flat face it lies on (its size in metres), a rim
around it (a container), how far an object reaches down, coloured patches."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from leracs.perception.colour import COLOUR_NAMES
from leracs.perception.kinds import KIND_MODELS
from leracs.perception.markers import MarkerDetection
from leracs.perception.observed import Footprint, View, box_corners, plate_mask
from leracs.scene.layout import ObjectKind


def colour_patch_ratio(view: View, d: MarkerDetection, colour: str) -> float:
    """Area of the *colour* region touching marker *d*'s plate, in plate areas."""
    scale = 8.0 / 6.0
    reach = 3.0 * scale
    quad = d.centre_px + reach * (d.corners_px - d.centre_px)
    h, w = view.classes.shape
    x0, y0 = np.clip(np.floor(quad.min(axis=0)).astype(int), 0, [w - 1, h - 1])
    x1, y1 = np.clip(np.ceil(quad.max(axis=0)).astype(int), 0, [w - 1, h - 1])
    window = (slice(y0, y1 + 1), slice(x0, x1 + 1))
    same = (view.classes[window] == COLOUR_NAMES.index(colour)).astype(np.uint8)
    plate = plate_mask(d, view.classes.shape, grow_px=2)[window]
    outer = plate_mask(d, view.classes.shape, grow_px=4)[window]
    ring = outer & ~plate_mask(d, view.classes.shape, grow_px=0)[window]
    count, labels = cv2.connectedComponents(same)
    touching = set(int(v) for v in np.unique(labels[ring & (same > 0)])) - {0}
    if not touching or count <= 1:
        return 0.0
    area = float(np.isin(labels, list(touching)).sum())
    return area / max(float(plate.sum()), 1.0)


def visible_extent(view: View, d: MarkerDetection, gap_m: float = 0.008) -> float:
    """How far below marker *d* the object's points reach without a gap (m)."""
    if view.points is None:
        return 0.0
    z = float(d.position_m[2])
    half = KIND_MODELS[ObjectKind.CUBE].size_m[0] / 2 + 0.003
    corners = box_corners(d.position_m, d.yaw_rad, half, half, 0.0, z + 0.003)
    window = view.roi(corners)
    if window is None:
        return 0.0
    pts = view.points[window].reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    local = Footprint((float(d.position_m[0]), float(d.position_m[1])), d.yaw_rad, (0, 0, 0), 0).local(pts[:, :2])
    near = (np.abs(local[:, 0]) <= half) & (np.abs(local[:, 1]) <= half) & (pts[:, 2] <= z + 0.003)
    heights = np.sort(pts[near, 2])[::-1]
    if heights.size == 0:
        return 0.0
    steps = np.flatnonzero(np.diff(heights) < -gap_m)
    lowest = heights[steps[0]] if steps.size else heights[-1]
    return z - float(lowest)


#: Points within this height (m) of a marker lie on the face it is printed on.
FLAT_BAND_M = 0.004
#: How far (m) around the marker the face is looked for (a 1.4x case's floor reaches ~0.1 m).
FACE_REACH_M = 0.13
#: Width (m) of the ring around the face checked for a rim, and how much higher (m) a
#: rim point is than the face.
RIM_RING_M = 0.012
RIM_RISE_M = 0.008
#: Share of the ring that must be rim for a container.
RIM_SHARE = 0.45
#: Half width (m) of the band through the marker along which its face's reach is measured.
AXIS_BAND_M = 0.008
#: A gap (m) in the face points that ends a reach.
RUN_GAP_M = 0.005
#: Fewest face pixels for a measurement.
MIN_FACE_PX = 12


@dataclass(frozen=True)
class FaceEvidence:
    """The flat face a marker lies on: twice its shortest and its longest reach from the
    marker along the marker's axes (m), and the share of a ring around it that rises
    above it."""

    block_width_m: float
    case_width_m: float
    rim_share: float

    @property
    def rim(self) -> bool:
        return self.rim_share >= RIM_SHARE


def face_evidence(view: View, d: MarkerDetection) -> FaceEvidence | None:
    """Shape evidence of marker *d*'s face from the frame's world points (None without
    depth or when too little of the face shows)."""
    if view.points is None:
        return None
    z = float(d.position_m[2])
    corners = box_corners(d.position_m, d.yaw_rad, FACE_REACH_M, FACE_REACH_M, z - 0.02, z + 0.08)
    window = view.roi(corners)
    if window is None:
        return None
    pts = view.points[window]
    height = pts[..., 2]
    finite = np.isfinite(height)
    flat = (finite & (np.abs(height - z) <= FLAT_BAND_M)).astype(np.uint8)
    flat = np.asarray(cv2.morphologyEx(flat, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)))
    plate = plate_mask(d, view.classes.shape, grow_px=0)[window]
    flat[plate] = 1  # the plate itself, whatever its depth pixels say
    count, labels = cv2.connectedComponents(flat)
    inside = labels[plate]
    inside = inside[inside > 0]
    if count <= 1 or inside.size == 0:
        return None
    face = labels == int(np.bincount(inside).argmax())
    if int(face.sum()) < MIN_FACE_PX:
        return None
    local = Footprint((float(d.position_m[0]), float(d.position_m[1])), d.yaw_rad, (0, 0, 0), 0).local(
        pts[face & finite][:, :2]
    )
    if len(local) < MIN_FACE_PX:
        return None
    # Markers sit centred on their face, so each of the four reaches from the marker
    # along its axes (within a band through the marker, up to the first gap) measures
    # half the face: the
    # shortest is a block's (a neighbour at the same height, say a case's wall top, can
    # only lengthen one), the longest a case's (its near walls hide part of its floor
    # from an oblique camera).
    rows, cols = np.nonzero(face & finite)
    rows, cols = rows + window[0].start, cols + window[1].start
    h, w = view.classes.shape
    at_edge = (rows <= 1) | (cols <= 1) | (rows >= h - 2) | (cols >= w - 2)
    reaches, open_ended = [], []
    for axis in (0, 1):
        band = np.abs(local[:, 1 - axis]) <= AXIS_BAND_M
        along, edge = local[band, axis], at_edge[band]
        for sign in (-1.0, 1.0):
            reach_m, last = _run(sign * along)
            reaches.append(reach_m)
            open_ended.append(last is not None and bool(edge[last]))
    # A reach that runs to the image's edge is only a lower bound: the block's width
    # comes from the others.
    closed = [r for r, o in zip(reaches, open_ended, strict=True) if not o]
    if not closed:
        return None
    reach = np.asarray(reaches)
    # The ring: a band around the face about RIM_RING_M wide in pixels at this distance.
    distance_m = float(np.nanmedian(view.frame.depth[window][face])) if view.frame.depth is not None else 1.0
    ring_px = max(2, round(RIM_RING_M * float(view.frame.K[0, 0]) / max(distance_m, 0.05)))
    grown = cv2.dilate(face.astype(np.uint8), np.ones((2 * ring_px + 1, 2 * ring_px + 1), np.uint8)).astype(bool)
    ring = grown & ~face & finite
    rim_share = float((height[ring] > z + RIM_RISE_M).mean()) if ring.any() else 0.0
    return FaceEvidence(2.0 * min(closed), 2.0 * float(reach.max()), rim_share)


def _run(coords_m: np.ndarray) -> tuple[float, int | None]:
    """How far (m) the points at *coords_m* (along one direction from the marker) reach
    out from 0 without a gap wider than RUN_GAP_M, and the index of the farthest point
    of the run (None when there is none)."""
    ahead = np.flatnonzero(coords_m >= 0.0)
    if ahead.size == 0:
        return 0.0, None
    order = ahead[np.argsort(coords_m[ahead])]
    values = coords_m[order]
    gaps = np.flatnonzero(np.diff(np.concatenate([[0.0], values])) > RUN_GAP_M)
    end = int(gaps[0]) - 1 if gaps.size else len(values) - 1
    if end < 0:
        return 0.0, None
    return float(values[end]), int(order[end])
