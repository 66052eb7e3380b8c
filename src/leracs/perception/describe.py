"""Scene description: markers, colour, footprint and depth profile -> Environment.

This is the offline environment interpreter (the thesis asks an LLM to read the image;
here geometry does it). For each detected marker:

* **colour**: the dominant colour of the object's pixels next to the marker (the
  coloured margin around the plate and the upper side faces), picked out with depth as
  the points near the marker's height inside a small footprint around it;
* **kind**: which object explains the marker's height best, given what it can stand
  on: a case's marker lies on its floor (~6 mm up), a cube's on top (4.5 cm), a standing
  rectangle's at 9 cm; black objects are fuse holders, white/grey blocks dummy fuses;
* **state**: inside_something(<case>) / inside a fuse holder's compartment when over
  its interior at its floor height, on_something(<x>) when resting on x's top (x another
  object, or the fuse rail), on_something(<table>) at table height, inside_hand() when it
  rests on nothing; fuse holders are open() when the compartment behind the marker is
  uncovered by DRAWER_OPEN_M or more (read from the depth profile), else closed().

The fuse rail and bus bars carry no marker; they are found by colour (grey, copper) at
their heights.

Objects remembered from an earlier description stay listed (``seen=False``) while no
frame can show their marker: it is hidden under a block, or any part of its plate is
outside the image or behind something nearer (a block in a case covers an edge of the
case's marker, which is enough to stop ArUco reading it). An object is forgotten only
when a frame shows its whole plate unobstructed and the marker is not there.

Several frames of one moment (the wrist and the top camera) are described together by
:meth:`SceneDescriber.describe_views`: each marker is read from the frame that shows it
best (whole, depth-refined, largest) and a remembered object stays while no frame shows
it gone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from leracs.perception.camera import Frame, project
from leracs.perception.colour import ACHROMATIC, CHROMATIC, COLOUR_NAMES, colour_classes, dominant_colour
from leracs.perception.errors import PerceptionError
from leracs.perception.kinds import (
    BUS_BARS_SIZE_M,
    DRAWER_COVER_FROM_MARKER_M,
    DRAWER_OPEN_M,
    DRAWER_OPEN_SLACK_M,
    KIND_MODELS,
    MARKED_KINDS,
    RAIL_SIZE_M,
    model_of,
)
from leracs.perception.markers import MarkerDetection, MarkerDetector
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment
from leracs.scene.layout import MARKER_SIZE_M, ObjectKind

TABLE = Entity(name="table")
FLOOR = Entity(name="floor")
FUSE_RAIL = Entity(name="fuse_rail")
BUS_BARS = Entity(name="bus_bars")

#: Largest gap (m) between the height a support explains and the observed marker height.
MAX_HEIGHT_RESIDUAL_M = 0.012
#: How much worse (m) "inside a container" and "on another object" may explain the
#: height than "on the table" and still win.
INSIDE_PREFERENCE_M = 0.008
ON_OBJECT_PREFERENCE_M = 0.002
#: Slack (m) on footprints when asking whether a point lies over an object.
FOOTPRINT_MARGIN_M = 0.006
#: Half width (m) of the square around a marker whose pixels give its colour, and the
#: band of heights (m, below and above the marker) they are taken from.
COLOUR_HALF_M = 0.025
COLOUR_BELOW_M = 0.012
COLOUR_ABOVE_M = 0.003
#: Fewest pixels for a fixture (rail, bus bars) to count as seen.
MIN_FIXTURE_PIXELS = 60
MIN_RAIL_LENGTH_M = 0.15
#: Seen side faces longer than this (m) belong to a rectangle, not a cube.
RECTANGLE_EXTENT_M = 0.0675
#: Without depth: a marker whose same-coloured surroundings cover this many times the
#: plate's area is on a case's floor.
CASE_PATCH_RATIO = 4.0
#: Edge of a marker plate (black square and white quiet zone), m.
MARKER_PLATE_M = MARKER_SIZE_M * 8.0 / 6.0
#: A remembered marker's plate counts as hidden in a frame when this many of its pixels
#: (and at least this share of them) show something nearer than the plate by
#: OCCLUDER_M or more, or when it comes closer than PLATE_EDGE_PX to the image edge.
MIN_HIDDEN_PX = 4
MIN_HIDDEN_SHARE = 0.02
OCCLUDER_M = 0.004
PLATE_EDGE_PX = 1.0


@dataclass(frozen=True)
class Footprint:
    """An upright box on the table: centre (x, y) m, yaw rad, size (x, y, z) m, bottom z m."""

    centre_xy_m: tuple[float, float]
    yaw_rad: float
    size_m: tuple[float, float, float]
    bottom_z_m: float

    @property
    def top_z_m(self) -> float:
        return self.bottom_z_m + self.size_m[2]

    def local(self, xy: np.ndarray) -> np.ndarray:
        """Coordinates (.., 2) of world points xy (.., 2) in the footprint's frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        d = np.asarray(xy, float)[..., :2] - np.asarray(self.centre_xy_m)
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)

    def contains_xy(self, xy: np.ndarray, margin_m: float = FOOTPRINT_MARGIN_M) -> bool:
        lx, ly = self.local(np.asarray(xy, float)[:2])
        return abs(lx) <= self.size_m[0] / 2 + margin_m and abs(ly) <= self.size_m[1] / 2 + margin_m


@dataclass(frozen=True)
class ObservedObject:
    """One object as perception sees it.

    position_m: (3,) the marker centre (world, m), or for an unmarked fixture the centre
    of its top; yaw_rad: the object's x axis about world z; footprint: its box;
    seen: False when kept from an earlier description because no frame shows it now;
    camera: the camera of the frame it was read from.
    """

    entity: Entity
    kind: ObjectKind
    colour: str | None
    position_m: np.ndarray
    yaw_rad: float
    footprint: Footprint
    state: State
    seen: bool = True
    opening_m: float | None = None
    height_residual_m: float = 0.0
    camera: str = ""

    @property
    def marker_id(self) -> str | None:
        return self.entity.marker_id

    @property
    def size_m(self) -> tuple[float, float, float]:
        return self.footprint.size_m

    @property
    def top_z_m(self) -> float:
        return self.footprint.top_z_m


@dataclass(frozen=True)
class SceneDescription:
    """What the frames show: the objects, the markers of the first frame (pixel corners
    in that frame) and those of each further frame, in frame order."""

    objects: tuple[ObservedObject, ...]
    detections: tuple[MarkerDetection, ...] = field(default=())
    more_detections: tuple[tuple[MarkerDetection, ...], ...] = field(default=())

    @property
    def seen_ids(self) -> list[str]:
        """Ids of the markers detected in any frame, by number."""
        found = {d.key for d in self.detections} | {d.key for more in self.more_detections for d in more}
        return sorted(found, key=int)

    @property
    def environment(self) -> Environment:
        """The thesis-format Environment: table on the floor, each object with its state."""
        return Environment(
            assets=[TABLE, FLOOR],
            asset_states={str(TABLE): State.on(FLOOR)},
            objects=[o.entity for o in self.objects],
            object_states={str(o.entity): o.state for o in self.objects},
        )

    def marker_map(self) -> dict[str, ObservedObject]:
        """Marked objects by marker id. Each has ``marker_id``, ``position_m`` (3,),
        ``yaw_rad``, ``kind`` and ``size_m``: what a robot-side marker source needs."""
        return {o.entity.marker_id: o for o in self.objects if o.entity.marker_id is not None}

    def by_marker(self, marker_id: str | int) -> ObservedObject | None:
        return self.marker_map().get(str(marker_id))


@dataclass
class _Support:
    entity: Entity
    top_z_m: float
    inside: bool
    region: Footprint


class SceneDescriber:
    """Builds a :class:`SceneDescription` from a frame (depth makes it exact; without
    depth, heights come from the marker pose alone and are coarser)."""

    def __init__(self, detector: MarkerDetector | None = None) -> None:
        self.detector = detector or MarkerDetector()

    def describe(
        self,
        frame: Frame,
        detections: Sequence[MarkerDetection] | None = None,
        *,
        remembered: Sequence[ObservedObject] = (),
    ) -> SceneDescription:
        """The objects of one frame (*detections* of it, if already found)."""
        return self.describe_views([frame], None if detections is None else [detections], remembered=remembered)

    def describe_views(
        self,
        frames: Sequence[Frame],
        detections: Sequence[Sequence[MarkerDetection]] | None = None,
        *,
        remembered: Sequence[ObservedObject] = (),
    ) -> SceneDescription:
        """The objects of several frames of the same moment (each with its own camera
        pose); *detections*, if given, has one sequence per frame."""
        if not frames:
            raise PerceptionError("describe_views needs at least one frame")
        if detections is not None and len(detections) != len(frames):
            raise PerceptionError(
                f"got {len(detections)} detection lists for {len(frames)} frames; give one per frame or none"
            )
        views: list[_View] = []
        found: list[list[MarkerDetection]] = []
        best: dict[str, tuple[MarkerDetection, _View]] = {}
        for i, frame in enumerate(frames):
            view = _View(frame, colour_classes(frame.rgb), frame.points_world() if frame.depth is not None else None)
            views.append(view)
            found.append(list(self.detector.detect(frame) if detections is None else detections[i]))
            for d in found[-1]:
                if d.key not in best or _quality(d) > _quality(best[d.key][0]):
                    best[d.key] = (d, view)

        resolved: list[ObservedObject] = []
        resolved.extend(_fixtures_of(views))
        detected = sorted(best.values(), key=lambda dv: float(dv[0].position_m[2]))
        kept = _still_there(views, remembered, [d for d, _ in detected])
        resolved.extend(kept)
        fixed = list(resolved)
        first = [_resolve(view, d, fixed) for d, view in detected]
        # Second pass: each object against all the others, so that two markers at the
        # same height (a fuse in a drawer) still find each other.
        for i, (d, view) in enumerate(detected):
            others = fixed + [o for j, o in enumerate(first) if j != i]
            resolved.append(_resolve(view, d, others))
        order = {id(o): i for i, o in enumerate(resolved)}
        objects = sorted(
            resolved,
            key=lambda o: (o.entity.marker_id is not None, int(o.entity.marker_id or -1), order[id(o)]),
        )
        return SceneDescription(
            objects=tuple(objects),
            detections=tuple(found[0]),
            more_detections=tuple(tuple(more) for more in found[1:]),
        )


def describe(frame: Frame, detections: Sequence[MarkerDetection] | None = None) -> Environment:
    """The Environment of *frame* with the default detector (see :class:`SceneDescriber`)."""
    return SceneDescriber().describe(frame, detections).environment


# ---- internals ------------------------------------------------------------------------
@dataclass
class _View:
    frame: Frame
    classes: np.ndarray
    points: np.ndarray | None

    def roi(self, corners_world: np.ndarray, pad_px: int = 2) -> tuple[slice, slice] | None:
        uv = project(corners_world, self.frame.K, self.frame.T_world_camera)
        uv = uv[np.all(np.isfinite(uv), axis=1)]
        if len(uv) == 0:
            return None
        h, w = self.classes.shape
        x0 = int(max(0, math.floor(uv[:, 0].min()) - pad_px))
        x1 = int(min(w, math.ceil(uv[:, 0].max()) + pad_px + 1))
        y0 = int(max(0, math.floor(uv[:, 1].min()) - pad_px))
        y1 = int(min(h, math.ceil(uv[:, 1].max()) + pad_px + 1))
        if x1 <= x0 or y1 <= y0:
            return None
        return slice(y0, y1), slice(x0, x1)


def _quality(d: MarkerDetection) -> tuple[bool, bool, float]:
    """Which of two detections of one marker to read it from: whole, depth-refined, larger."""
    return (not d.at_image_edge, d.depth_refined, d.side_px)


def _fixtures_of(views: Sequence[_View]) -> list[ObservedObject]:
    """The rail and the bus bars, each from the first frame that shows it."""
    out: dict[str, ObservedObject] = {}
    for view in views:
        for fixture in _fixtures(view, ()):
            out.setdefault(str(fixture.entity), fixture)
    return list(out.values())


def _box_corners(centre_xy: np.ndarray, yaw: float, half_x: float, half_y: float, z0: float, z1: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    out = []
    for dx in (-half_x, half_x):
        for dy in (-half_y, half_y):
            for z in (z0, z1):
                out.append([centre_xy[0] + c * dx - s * dy, centre_xy[1] + s * dx + c * dy, z])
    return np.asarray(out)


def _plate_mask(d: MarkerDetection, shape: tuple[int, int], scale: float = 8.0 / 6.0, grow_px: int = 1) -> np.ndarray:
    quad = d.centre_px + scale * (d.corners_px - d.centre_px)
    mask: np.ndarray = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(quad).astype(np.int32), 1)
    if grow_px > 0:
        mask = np.asarray(cv2.dilate(mask, np.ones((2 * grow_px + 1, 2 * grow_px + 1), np.uint8)))
    return mask.astype(bool)


def _marker_colour(view: _View, d: MarkerDetection) -> str | None:
    """Dominant colour of the object just around marker *d*."""
    z = float(d.position_m[2])
    yaw = d.yaw_rad
    corners = _box_corners(d.position_m, yaw, COLOUR_HALF_M, COLOUR_HALF_M, z - COLOUR_BELOW_M, z + COLOUR_ABOVE_M)
    window = view.roi(corners)
    if window is None:
        return None
    classes = view.classes[window]
    plate = _plate_mask(d, view.classes.shape)[window]
    if view.points is not None:
        pts = view.points[window]
        lx_ly = Footprint((float(d.position_m[0]), float(d.position_m[1])), yaw, (0, 0, 0), 0).local(pts[..., :2])
        keep = (
            (np.abs(lx_ly[..., 0]) <= COLOUR_HALF_M)
            & (np.abs(lx_ly[..., 1]) <= COLOUR_HALF_M)
            & (pts[..., 2] >= z - COLOUR_BELOW_M)
            & (pts[..., 2] <= z + COLOUR_ABOVE_M)
        )
    else:
        ring = _plate_mask(d, view.classes.shape, scale=8.0 / 6.0 * 1.15, grow_px=0)[window]
        keep = ring
    keep &= ~plate
    return dominant_colour(classes[keep])


def _kinds_for(colour: str | None) -> list[ObjectKind]:
    if colour == "black":
        return [ObjectKind.FUSE_HOLDER]
    if colour in ACHROMATIC:
        return [ObjectKind.DUMMY_FUSE]
    kinds = [k for k in MARKED_KINDS if KIND_MODELS[k].colours == "chromatic"]
    return kinds if colour in CHROMATIC else list(MARKED_KINDS)


def _supports(at_xy: np.ndarray, resolved: Sequence[ObservedObject]) -> list[_Support]:
    table = Footprint((0.0, 0.0), 0.0, (1e3, 1e3, 0.0), 0.0)
    out = [_Support(TABLE, 0.0, False, table)]
    for o in resolved:
        if o.state.kind is StateKind.INSIDE_HAND:
            continue
        model = KIND_MODELS.get(o.kind)
        if model is not None and model.interior is not None:
            region = _interior_footprint(o)
            if region.contains_xy(at_xy, margin_m=0.0):
                out.append(_Support(o.entity, region.bottom_z_m, True, region))
                continue
        if o.footprint.contains_xy(at_xy):
            target = FUSE_RAIL if o.entity == BUS_BARS else o.entity
            out.append(_Support(target, o.footprint.top_z_m, False, o.footprint))
    return out


def _interior_footprint(o: ObservedObject) -> Footprint:
    model = model_of(o.kind)
    assert model.interior is not None
    inner = model.interior
    c, s = math.cos(o.yaw_rad), math.sin(o.yaw_rad)
    if o.kind is ObjectKind.FUSE_HOLDER:
        cx = float(o.position_m[0]) + c * inner.centre_x_m
        cy = float(o.position_m[1]) + s * inner.centre_x_m
    else:
        cx, cy = o.footprint.centre_xy_m
    floor = o.footprint.bottom_z_m + inner.floor_z_m
    return Footprint((cx, cy), o.yaw_rad, (2 * inner.half_x_m, 2 * inner.half_y_m, 0.0), floor)


def _resolve(view: _View, d: MarkerDetection, resolved: Sequence[ObservedObject]) -> ObservedObject:
    colour = _marker_colour(view, d)
    z = float(d.position_m[2])
    supports = _supports(d.position_m, resolved)
    kinds = _kinds_for(colour)
    if view.points is None and colour in CHROMATIC:
        # Without depth the marker's height is too coarse to tell a case's floor from a
        # block's top; the footprint tells: a case's floor is a wide patch of its colour.
        wide = _colour_patch_ratio(view, d, colour) >= CASE_PATCH_RATIO
        kinds = [k for k in kinds if (k is ObjectKind.CASE) == wide] or kinds
    choice: tuple[float, ObjectKind, _Support, float] | None = None
    for kind in kinds:
        model = KIND_MODELS[kind]
        for support in supports:
            if support.inside and not kind.graspable:
                continue
            residual = abs(z - (support.top_z_m + model.marker_height_m))
            score = residual
            if support.inside:
                score -= INSIDE_PREFERENCE_M
            elif support.entity != TABLE:
                score -= ON_OBJECT_PREFERENCE_M
            if choice is None or score < choice[0]:
                choice = (score, kind, support, residual)
    assert choice is not None
    _, kind, support, residual = choice
    model = KIND_MODELS[kind]
    yaw = d.yaw_rad
    bottom = z - model.marker_height_m
    held = residual > MAX_HEIGHT_RESIDUAL_M and view.points is not None
    if held and kind in (ObjectKind.CUBE, ObjectKind.RECTANGLE, ObjectKind.CASE):
        # Nothing below explains the height: tell a cube from a rectangle by how far its
        # side faces reach down.
        extent = _visible_extent(view, d)
        kind = ObjectKind.RECTANGLE if extent > RECTANGLE_EXTENT_M else ObjectKind.CUBE
        model = KIND_MODELS[kind]
        bottom = z - model.marker_height_m
    centre = (
        float(d.position_m[0]) + math.cos(yaw) * model.centre_from_marker_x_m,
        float(d.position_m[1]) + math.sin(yaw) * model.centre_from_marker_x_m,
    )
    footprint = Footprint(centre, yaw, model.size_m, bottom)
    name = kind.value if (colour is None or model.colours != "chromatic") else f"{colour}_{kind.value}"
    entity = Entity(name=name, marker_id=d.key)
    opening: float | None = None
    if kind is ObjectKind.FUSE_HOLDER:
        opening = _drawer_opening(view, d)
        is_open = opening is not None and opening >= DRAWER_OPEN_M - DRAWER_OPEN_SLACK_M
        state = State(kind=StateKind.OPEN if is_open else StateKind.CLOSED)
    elif held:
        state = State.held()
    elif support.inside:
        state = State.inside(support.entity)
    else:
        state = State.on(support.entity)
    return ObservedObject(
        entity=entity,
        kind=kind,
        colour=colour,
        position_m=np.asarray(d.position_m, float).copy(),
        yaw_rad=yaw,
        footprint=footprint,
        state=state,
        opening_m=opening,
        height_residual_m=residual,
        camera=view.frame.camera,
    )


def _drawer_opening(view: _View, d: MarkerDetection) -> float | None:
    """How far a fuse holder's drawer is out (m), from where the cover starts behind the marker."""
    if view.points is None:
        return None
    z = float(d.position_m[2])
    reach = DRAWER_COVER_FROM_MARKER_M + 0.1
    corners = _box_corners(d.position_m, d.yaw_rad, reach, 0.02, z - 0.06, z + 0.01)
    corners[:, :2] += 0.5 * reach * np.array([math.cos(d.yaw_rad), math.sin(d.yaw_rad)])
    window = view.roi(corners)
    if window is None:
        return None
    pts = view.points[window].reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    local = Footprint((float(d.position_m[0]), float(d.position_m[1])), d.yaw_rad, (0, 0, 0), 0).local(pts[:, :2])
    band = (np.abs(local[:, 1]) <= 0.02) & (local[:, 0] >= 0.02) & (local[:, 0] <= reach)
    if not band.any():
        return None
    along, height = local[band, 0], pts[band, 2]
    covered = along[height >= z + 0.002]
    low = along[height <= z - 0.02]
    if covered.size == 0:
        return float(along.max()) - DRAWER_COVER_FROM_MARKER_M if low.size else None
    edge = float(np.percentile(covered, 2.0))
    return max(0.0, edge - DRAWER_COVER_FROM_MARKER_M)


def _fixtures(view: _View, detections: Sequence[MarkerDetection]) -> list[ObservedObject]:
    """The fuse rail and bus bars, found by colour at their heights (needs depth)."""
    if view.points is None:
        return []
    z = view.points[..., 2]
    rail_top = RAIL_SIZE_M[2]
    bars_top = rail_top + BUS_BARS_SIZE_M[2]
    copper = (view.classes == COLOUR_NAMES.index("orange")) & (z > bars_top - 0.01) & (z < bars_top + 0.005)
    grey = np.isin(view.classes, [COLOUR_NAMES.index("grey"), COLOUR_NAMES.index("white")])
    rail = grey & (np.abs(z - rail_top) < 0.004)
    bars_rect = _rect(view.points[copper]) if copper.sum() >= MIN_FIXTURE_PIXELS else None
    rail_rect = _rect(view.points[rail]) if rail.sum() >= MIN_FIXTURE_PIXELS else None
    if rail_rect is not None and max(rail_rect[1]) < MIN_RAIL_LENGTH_M:
        rail_rect = None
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


def _still_there(
    views: Sequence[_View], remembered: Sequence[ObservedObject], detected: Sequence[MarkerDetection]
) -> list[ObservedObject]:
    """Remembered marked objects whose marker is not seen now and that no frame shows
    gone: a detected marker above hides theirs, or in every frame their plate is hidden
    (see :func:`_plate_hidden`). They stay, marked ``seen=False``."""
    seen = {d.key for d in detected}
    out: list[ObservedObject] = []
    for r in remembered:
        if r.entity.marker_id is None or r.entity.marker_id in seen:
            continue
        stacked = any(
            Footprint((float(d.position_m[0]), float(d.position_m[1])), d.yaw_rad, (0.045, 0.045, 0.0), 0.0)
            .contains_xy(r.position_m, margin_m=0.01)
            and float(d.position_m[2]) > float(r.position_m[2]) + 0.01
            for d in detected
        )
        if stacked or all(_plate_hidden(view, r) for view in views):
            out.append(replace(r, seen=False))
    return out


def _plate_hidden(view: _View, r: ObservedObject) -> bool:
    """Whether *view* cannot show remembered marker *r*'s plate (lying flat at its
    height): part of it falls outside the image or behind the camera, or (with depth)
    something nearer covers some of it. Without depth an in-view plate counts as shown."""
    half = 0.5 * MARKER_PLATE_M
    z = float(r.position_m[2])
    corners = _box_corners(r.position_m, r.yaw_rad, half, half, z, z)[::2][[0, 1, 3, 2]]
    quad = project(corners, view.frame.K, view.frame.T_world_camera)
    h, w = view.classes.shape
    if not np.all(np.isfinite(quad)):
        return True
    lo, hi_x, hi_y = PLATE_EDGE_PX - 0.5, w - 0.5 - PLATE_EDGE_PX, h - 0.5 - PLATE_EDGE_PX
    if quad[:, 0].min() < lo or quad[:, 1].min() < lo or quad[:, 0].max() > hi_x or quad[:, 1].max() > hi_y:
        return True
    if view.frame.depth is None:
        return False
    mask = np.zeros((h, w), np.uint8)
    cv2.fillConvexPoly(mask, np.round(quad).astype(np.int32), 1)
    vs, us = np.nonzero(mask)
    if len(vs) < MIN_HIDDEN_PX:
        return True  # too small to read in this frame
    # Depth the plate's plane would have along each pixel's ray.
    K = np.asarray(view.frame.K, float)
    T_cw = np.linalg.inv(np.asarray(view.frame.T_world_camera, float))
    normal = T_cw[:3, :3] @ np.array([0.0, 0.0, 1.0])
    point = T_cw[:3, :3] @ np.asarray(r.position_m, float) + T_cw[:3, 3]
    rays = np.column_stack([(us - K[0, 2]) / K[0, 0], (vs - K[1, 2]) / K[1, 1], np.ones(len(us))])
    along = rays @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        expected = float(normal @ point) / along
    observed = view.frame.depth[vs, us]
    nearer = np.isfinite(observed) & (observed > 0) & np.isfinite(expected) & (observed < expected - OCCLUDER_M)
    count = int(nearer.sum())
    return count >= MIN_HIDDEN_PX and count >= MIN_HIDDEN_SHARE * len(vs)


def _colour_patch_ratio(view: _View, d: MarkerDetection, colour: str) -> float:
    """Area of the *colour* region touching marker *d*'s plate, in plate areas."""
    scale = 8.0 / 6.0
    reach = 3.0 * scale
    quad = d.centre_px + reach * (d.corners_px - d.centre_px)
    h, w = view.classes.shape
    x0, y0 = np.clip(np.floor(quad.min(axis=0)).astype(int), 0, [w - 1, h - 1])
    x1, y1 = np.clip(np.ceil(quad.max(axis=0)).astype(int), 0, [w - 1, h - 1])
    window = (slice(y0, y1 + 1), slice(x0, x1 + 1))
    same = (view.classes[window] == COLOUR_NAMES.index(colour)).astype(np.uint8)
    plate = _plate_mask(d, view.classes.shape, grow_px=2)[window]
    outer = _plate_mask(d, view.classes.shape, grow_px=4)[window]
    ring = outer & ~_plate_mask(d, view.classes.shape, grow_px=0)[window]
    count, labels = cv2.connectedComponents(same)
    touching = set(int(v) for v in np.unique(labels[ring & (same > 0)])) - {0}
    if not touching or count <= 1:
        return 0.0
    area = float(np.isin(labels, list(touching)).sum())
    return area / max(float(plate.sum()), 1.0)


def _visible_extent(view: _View, d: MarkerDetection, gap_m: float = 0.008) -> float:
    """How far below marker *d* the object's points reach without a gap (m)."""
    if view.points is None:
        return 0.0
    z = float(d.position_m[2])
    half = KIND_MODELS[ObjectKind.CUBE].size_m[0] / 2 + 0.003
    corners = _box_corners(d.position_m, d.yaw_rad, half, half, 0.0, z + 0.003)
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
