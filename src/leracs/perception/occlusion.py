"""Remembered objects: whether a frame shows a remembered marker gone or only hidden."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import cv2
import numpy as np

from leracs.perception.camera import Frame, project
from leracs.perception.markers import MarkerDetection
from leracs.perception.observed import MARKER_PLATE_M, Footprint, ObservedObject, View, box_corners

#: A remembered marker's plate counts as hidden in a frame when this many of its pixels
#: (and at least this share of them) show something nearer than the plate by
#: OCCLUDER_M or more, or when it comes closer than PLATE_EDGE_PX to the image edge.
MIN_HIDDEN_PX = 4
MIN_HIDDEN_SHARE = 0.02
OCCLUDER_M = 0.004
PLATE_EDGE_PX = 1.0


def still_there(
    views: Sequence[View], remembered: Sequence[ObservedObject], detected: Sequence[MarkerDetection]
) -> list[ObservedObject]:
    """Remembered marked objects whose marker is not seen now and that no frame shows
    gone: a detected marker above hides theirs, or in every frame their plate is hidden
    (see :func:`_plate_hidden`). They stay, marked ``seen=False``."""
    seen = {d.key for d in detected}
    out: list[ObservedObject] = []
    for r in remembered:
        if r.entity.marker_id is None or r.entity.marker_id in seen:
            continue
        if _out_of_sight([view.frame for view in views], r, detected):
            out.append(replace(r, seen=False))
    return out


def unread_in_sight(
    frames: Sequence[Frame], expected: Sequence[ObservedObject], detected: Sequence[MarkerDetection]
) -> bool:
    """Whether a marker of the *expected* objects that *detected* lacks could show in
    *frames*: no detected marker stands on it and some frame shows its plate's place
    (the opposite of what :func:`still_there` keeps)."""
    seen = {d.key for d in detected}
    return any(
        r.entity.marker_id is not None and r.entity.marker_id not in seen and not _out_of_sight(frames, r, detected)
        for r in expected
    )


def _out_of_sight(frames: Sequence[Frame], r: ObservedObject, detected: Sequence[MarkerDetection]) -> bool:
    """Whether remembered marker *r* cannot show: a detected marker stands on it, or every
    frame hides its plate (see :func:`_plate_hidden`)."""
    stacked = any(
        Footprint((float(d.position_m[0]), float(d.position_m[1])), d.yaw_rad, (0.045, 0.045, 0.0), 0.0)
        .contains_xy(r.position_m, margin_m=0.01)
        and float(d.position_m[2]) > float(r.position_m[2]) + 0.01
        for d in detected
    )
    return stacked or all(_plate_hidden(frame, r) for frame in frames)


def _plate_hidden(frame: Frame, r: ObservedObject) -> bool:
    """Whether *frame* cannot show remembered marker *r*'s plate (lying flat at its
    height): part of it falls outside the image or behind the camera, or (with depth)
    something nearer covers some of it. Without depth an in-view plate counts as shown."""
    half = 0.5 * MARKER_PLATE_M
    z = float(r.position_m[2])
    corners = box_corners(r.position_m, r.yaw_rad, half, half, z, z)[::2][[0, 1, 3, 2]]
    quad = project(corners, frame.K, frame.T_world_camera)
    h, w = frame.rgb.shape[:2]
    if not np.all(np.isfinite(quad)):
        return True
    lo, hi_x, hi_y = PLATE_EDGE_PX - 0.5, w - 0.5 - PLATE_EDGE_PX, h - 0.5 - PLATE_EDGE_PX
    if quad[:, 0].min() < lo or quad[:, 1].min() < lo or quad[:, 0].max() > hi_x or quad[:, 1].max() > hi_y:
        return True
    if frame.depth is None:
        return False
    mask = np.zeros((h, w), np.uint8)
    cv2.fillConvexPoly(mask, np.round(quad).astype(np.int32), 1)
    vs, us = np.nonzero(mask)
    if len(vs) < MIN_HIDDEN_PX:
        return True  # too small to read in this frame
    # Depth the plate's plane would have along each pixel's ray.
    K = np.asarray(frame.K, float)
    T_cw = np.linalg.inv(np.asarray(frame.T_world_camera, float))
    normal = T_cw[:3, :3] @ np.array([0.0, 0.0, 1.0])
    point = T_cw[:3, :3] @ np.asarray(r.position_m, float) + T_cw[:3, 3]
    rays = np.column_stack([(us - K[0, 2]) / K[0, 0], (vs - K[1, 2]) / K[1, 1], np.ones(len(us))])
    along = rays @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        expected = float(normal @ point) / along
    observed = frame.depth[vs, us]
    nearer = np.isfinite(observed) & (observed > 0) & np.isfinite(expected) & (observed < expected - OCCLUDER_M)
    count = int(nearer.sum())
    return count >= MIN_HIDDEN_PX and count >= MIN_HIDDEN_SHARE * len(vs)
