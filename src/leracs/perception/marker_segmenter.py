"""The default segmenter: no model weights, seeded by the markers, using colour and depth.

Each label is matched to an object of the scene description (by its marker id and by its
colour and kind words), and the object's mask is cut from the depth image as the pixels
whose 3D point lies in the object's box (a case's box without its inside, so what lies in
it is not the case; a fuse holder's box includes its housing and the pulled-out drawer).
Blocks claim their pixels before containers, containers before the rail. Without depth
the box is projected into the image and kept where the colour fits the label.

score = how well the label fits the object (marker id half, colour and kind a quarter
each), averaged with that times the share of the label's colour among the mask's
coloured pixels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from leracs.perception.camera import Frame, project
from leracs.perception.colour import (
    CHROMATIC,
    COLOUR_NAMES,
    background_colour,
    balance,
    colour_classes,
    colour_share,
)
from leracs.perception.describe import (
    ObservedObject,
    SceneDescriber,
    SceneDescription,
)
from leracs.perception.face_reading import top_face_of, white_balance
from leracs.perception.kinds import CASE_WALL_M, HOLDER_FRONT_BLOCK_M, HOLDER_HANDLE_REACH_M, model_of
from leracs.perception.markers import MarkerDetection, MarkerDetector
from leracs.perception.segmenter import Segment, box_of, label_entity
from leracs.scene.entities import Entity
from leracs.scene.layout import ObjectKind

#: Slack (m) around an object's box when testing its points.
BOX_SLACK_M = 0.004
#: Points this close (m) above an object's support belong to the support.
SUPPORT_CLEARANCE_M = 0.002
#: Smallest mask (px) worth reporting.
MIN_MASK_PX = 12
#: Lowest score reported.
MIN_SCORE = 0.25

_PRIORITY = {
    ObjectKind.CUBE: 0,
    ObjectKind.RECTANGLE: 0,
    ObjectKind.DUMMY_FUSE: 0,
    ObjectKind.FUSE_HOLDER: 1,
    ObjectKind.CASE: 1,
    ObjectKind.BUS_BARS: 2,
    ObjectKind.FUSE_RAIL: 3,
}


class MarkerSegmenter:
    """Grounds labels on the objects a :class:`SceneDescriber` finds."""

    name = "marker"

    def __init__(self, describer: SceneDescriber | None = None, detector: MarkerDetector | None = None) -> None:
        self.describer = describer or SceneDescriber(detector)

    def segment(
        self, frame: Frame, labels: Sequence[str], description: SceneDescription | None = None
    ) -> list[Segment]:
        """One segment per label that fits an object of *frame* (in label order)."""
        scene = description if description is not None else self.describer.describe(frame)
        objects = [o for o in scene.objects if o.seen]
        masks = object_masks(frame, objects, scene.detections)
        classes = colour_classes(frame.rgb)
        out: list[Segment] = []
        for label in labels:
            entity = label_entity(label)
            if entity is None:
                continue
            match = _best_match(entity, objects)
            if match is None:
                continue
            index, agreement = match
            mask = masks[index]
            box = box_of(mask)
            if box is None or int(mask.sum()) < MIN_MASK_PX:
                continue
            share = 1.0 if entity.colour is None else _colour_fit(classes[mask], entity.colour)
            score = 0.5 * agreement + 0.5 * (agreement * max(share, _plate_share(objects[index], entity)))
            if score < MIN_SCORE:
                continue
            out.append(Segment(label=label, mask=mask, box_xyxy=box, score=round(float(score), 4)))
        return out


def _colour_fit(classes: np.ndarray, colour: str) -> float:
    """Share of *colour* among the coloured pixels of a mask (the marker's black and white
    do not count against a chromatic label)."""
    if colour in CHROMATIC:
        coloured = classes[np.isin(classes, [COLOUR_NAMES.index(c) for c in CHROMATIC])]
        return colour_share(coloured, colour) if coloured.size else 0.0
    return colour_share(classes, colour)


def _plate_share(o: ObservedObject, entity: Entity) -> float:
    """Colourless objects (fuse parts) fit their label by kind alone."""
    return 1.0 if o.colour is None or (o.kind.value == entity.kind and entity.colour is None) else 0.0


def _best_match(entity: Entity, objects: Sequence[ObservedObject]) -> tuple[int, float] | None:
    best: tuple[int, float] | None = None
    for i, o in enumerate(objects):
        colour_ok = entity.colour == o.entity.colour
        kind_ok = entity.kind == o.entity.kind
        if entity.marker_id is not None:
            agreement = 0.5 * (entity.marker_id == o.entity.marker_id) + 0.25 * colour_ok + 0.25 * kind_ok
        else:
            agreement = 0.5 * colour_ok + 0.5 * kind_ok
        if agreement > 0 and (best is None or agreement > best[1]):
            best = (i, agreement)
    return best


def object_masks(
    frame: Frame, objects: Sequence[ObservedObject], detections: Sequence[MarkerDetection] = ()
) -> list[np.ndarray]:
    """Mask (H, W) bool of each object; overlaps go to blocks, then containers, then the rail.
    Without depth, a painted object's mask is grown from its marker's plate (*detections*)
    over its paint, else cut from its projected box by colour."""
    shape = frame.rgb.shape[:2]
    owner = np.full(shape, -1, np.int32)
    rank = np.full(shape, np.iinfo(np.int32).max, np.int32)
    points = frame.points_world() if frame.depth is not None else None
    classes = colour_classes(frame.rgb) if points is None else None
    background = background_colour(balance(frame.rgb, white_balance(frame, detections))) if points is None else None
    by_id = {d.key: d for d in detections}
    for i, o in enumerate(objects):
        window = _window(frame, o)
        if window is None:
            continue
        grown = _grown_mask(frame, o, by_id, background) if points is None else None
        if grown is not None:
            inside = grown[window]
        elif points is not None:
            local = points[window]
            inside = _inside(o, local)
        else:
            assert classes is not None
            inside = _projected(frame, o, window, classes[window])
        priority = _PRIORITY.get(o.kind, 2)
        sub_rank, sub_owner = rank[window], owner[window]
        take = inside & (priority < sub_rank)
        sub_rank[take], sub_owner[take] = priority, i
    return [owner == i for i in range(len(objects))]


def _grown_mask(
    frame: Frame, o: ObservedObject, detections: dict[str, MarkerDetection], background_lab: np.ndarray | None
) -> np.ndarray | None:
    """The silhouette (H, W) of a painted object grown from its marker's plate, or None."""
    d = detections.get(o.marker_id or "")
    if d is None or o.colour not in CHROMATIC:
        return None
    face = top_face_of(frame, d, background_lab)
    return None if face is None else face.silhouette


def _extent(o: ObservedObject) -> tuple[float, float, float, float]:
    """(x0, x1, half_y, height) of the object's box in its own frame about its footprint centre."""
    sx, sy, sz = o.footprint.size_m
    if o.kind is ObjectKind.FUSE_HOLDER:
        # Marker frame: handle in front (-x), housing behind, the drawer pulled out by opening.
        offset = model_of(o.kind).centre_from_marker_x_m
        opening = o.opening_m or 0.0
        front = HOLDER_FRONT_BLOCK_M / 2 + HOLDER_HANDLE_REACH_M
        return -front, offset + sx / 2 + opening, sy / 2, sz + 0.006
    return -sx / 2, sx / 2, sy / 2, sz


def _window(frame: Frame, o: ObservedObject) -> tuple[slice, slice] | None:
    x0, x1, hy, hz = _extent(o)
    cx, cy = o.footprint.centre_xy_m if o.kind is not ObjectKind.FUSE_HOLDER else (o.position_m[0], o.position_m[1])
    c, s = math.cos(o.yaw_rad), math.sin(o.yaw_rad)
    corners = []
    for lx in (x0 - BOX_SLACK_M, x1 + BOX_SLACK_M):
        for ly in (-hy - BOX_SLACK_M, hy + BOX_SLACK_M):
            for z in (o.footprint.bottom_z_m, o.footprint.bottom_z_m + hz + BOX_SLACK_M):
                corners.append([cx + c * lx - s * ly, cy + s * lx + c * ly, z])
    uv = project(np.asarray(corners), frame.K, frame.T_world_camera)
    uv = uv[np.all(np.isfinite(uv), axis=1)]
    if len(uv) == 0:
        return None
    h, w = frame.rgb.shape[:2]
    u0, u1 = max(0, math.floor(uv[:, 0].min()) - 1), min(w, math.ceil(uv[:, 0].max()) + 2)
    v0, v1 = max(0, math.floor(uv[:, 1].min()) - 1), min(h, math.ceil(uv[:, 1].max()) + 2)
    if u1 <= u0 or v1 <= v0:
        return None
    return slice(v0, v1), slice(u0, u1)


def _local(o: ObservedObject, points: np.ndarray) -> np.ndarray:
    if o.kind is ObjectKind.FUSE_HOLDER:
        cx, cy = float(o.position_m[0]), float(o.position_m[1])
    else:
        cx, cy = o.footprint.centre_xy_m
    c, s = math.cos(o.yaw_rad), math.sin(o.yaw_rad)
    dx, dy = points[..., 0] - cx, points[..., 1] - cy
    return np.stack([c * dx + s * dy, -s * dx + c * dy, points[..., 2] - o.footprint.bottom_z_m], axis=-1)


def _inside(o: ObservedObject, points: np.ndarray) -> np.ndarray:
    x0, x1, hy, hz = _extent(o)
    with np.errstate(invalid="ignore"):
        local = _local(o, points)
        lx, ly, lz = local[..., 0], local[..., 1], local[..., 2]
        inside = (
            (lx >= x0 - BOX_SLACK_M)
            & (lx <= x1 + BOX_SLACK_M)
            & (np.abs(ly) <= hy + BOX_SLACK_M)
            & (lz >= SUPPORT_CLEARANCE_M)
            & (lz <= hz + BOX_SLACK_M)
        )
        if o.kind is ObjectKind.CASE:
            inner_x, inner_y = o.footprint.size_m[0] / 2 - CASE_WALL_M, o.footprint.size_m[1] / 2 - CASE_WALL_M
            cavity = (
                (np.abs(lx) < inner_x - BOX_SLACK_M)
                & (np.abs(ly) < inner_y - BOX_SLACK_M)
                & (lz > CASE_WALL_M + BOX_SLACK_M)
            )
            inside &= ~cavity
        if o.kind is ObjectKind.FUSE_RAIL:
            inside &= lz <= hz + 0.0008
        if o.kind is ObjectKind.BUS_BARS:
            inside &= lz >= 0.0008
    return np.asarray(inside, bool)


def _projected(frame: Frame, o: ObservedObject, window: tuple[slice, slice], classes: np.ndarray) -> np.ndarray:
    """Without depth: the projected box, kept where the colour is the object's or the marker's."""
    x0, x1, hy, hz = _extent(o)
    cx, cy = o.footprint.centre_xy_m if o.kind is not ObjectKind.FUSE_HOLDER else (o.position_m[0], o.position_m[1])
    c, s = math.cos(o.yaw_rad), math.sin(o.yaw_rad)
    corners = np.asarray(
        [
            [cx + c * lx - s * ly, cy + s * lx + c * ly, o.footprint.bottom_z_m + z]
            for lx in (x0, x1)
            for ly in (-hy, hy)
            for z in (0.0, hz)
        ]
    )
    uv = project(corners, frame.K, frame.T_world_camera)
    rows, cols = window
    hull = cv2.convexHull(np.round(uv - [cols.start, rows.start]).astype(np.int32))
    mask = np.zeros(classes.shape, np.uint8)
    cv2.fillConvexPoly(mask, hull, 1)
    wanted = [COLOUR_NAMES.index("black"), COLOUR_NAMES.index("white"), COLOUR_NAMES.index("grey")]
    if o.colour is not None:
        wanted.append(COLOUR_NAMES.index(o.colour))
    return mask.astype(bool) & np.isin(classes, wanted)
