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

import logging
import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from leracs.perception.camera import Frame, undistorted
from leracs.perception.catalogue import Catalogue, packaged_catalogue
from leracs.perception.colour import (
    CHROMATIC,
    ColourShares,
    background_colour,
    balance,
    colour_classes,
    white_balance_gains,
)
from leracs.perception.errors import PerceptionError
from leracs.perception.face_reading import read_top_face, white_balance, white_ring
from leracs.perception.fixtures import fixtures_of
from leracs.perception.kind_fit import COLOUR_MISMATCH_M, Support, fit_kind, share_for
from leracs.perception.kinds import (
    DRAWER_COVER_FROM_MARKER_M,
    DRAWER_OPEN_M,
    DRAWER_OPEN_SLACK_M,
    KIND_MODELS,
    PLATE_PROUD_M,
    model_of,
)
from leracs.perception.markers import MarkerDetection, MarkerDetector
from leracs.perception.observed import (
    BUS_BARS,
    FLOOR,
    FUSE_RAIL,
    MARKER_PLATE_M,
    TABLE,
    Footprint,
    ObservedObject,
    SceneDescription,
    View,
    box_corners,
    plate_mask,
)
from leracs.perception.obstacles import unknown_obstacles
from leracs.perception.occlusion import still_there, unread_in_sight
from leracs.perception.shape import colour_patch_ratio, face_evidence, visible_extent
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment
from leracs.scene.layout import ObjectKind

__all__ = [
    "BUS_BARS",
    "FLOOR",
    "FUSE_RAIL",
    "TABLE",
    "Footprint",
    "ObservedObject",
    "SceneDescriber",
    "SceneDescription",
    "describe",
]

_LOG = logging.getLogger(__name__)

#: Largest gap (m) between the height a support explains and the observed marker height
#: (or this share of the height, for tall objects whose height comes from their width).
MAX_HEIGHT_RESIDUAL_M = 0.012
MAX_HEIGHT_RESIDUAL_SHARE = 0.18
#: Half width (m) of the square around a marker whose pixels give its colour, and the
#: band of heights (m, below and above the marker) they are taken from.
COLOUR_HALF_M = 0.025
COLOUR_BELOW_M = 0.012
COLOUR_ABOVE_M = 0.003
#: Below this colour confidence the window around a marker holds two colours, and the
#: pixels within NEAR_RIM_M (m) of the plate's edge decide (blocks have a rim of at least
#: 2 mm; a block touching it starts 1 mm further out).
MIXED_CONFIDENCE = 0.75
NEAR_RIM_M = 0.003
#: Seen side faces longer than this (m) belong to a rectangle, not a cube.
RECTANGLE_EXTENT_M = 0.0675
#: A fuse holder's cover stands at most this high above its drawer's marker (m); and the
#: stretch (m) just before the first cover point seen that must show for the reading to hold.
COVER_TOP_M = 0.02
HIDDEN_STRETCH_M = 0.01
#: Without depth: a marker whose same-coloured surroundings cover this many times the
#: plate's area is on a case's floor.
CASE_PATCH_RATIO = 4.0


class SceneDescriber:
    """Builds a :class:`SceneDescription` from a frame (depth makes it exact; without
    depth, heights come from the marker pose alone and are coarser)."""

    def __init__(self, detector: MarkerDetector | None = None, catalogue: Catalogue | None = None) -> None:
        """*catalogue*: the objects to expect (default: the thesis's, see
        :mod:`leracs.perception.catalogue`)."""
        self.detector = detector or MarkerDetector()
        self.catalogue = catalogue or packaged_catalogue()

    def describe(
        self,
        frame: Frame,
        detections: Sequence[MarkerDetection] | None = None,
        *,
        remembered: Sequence[ObservedObject] = (),
        expected: Sequence[ObservedObject] | None = None,
    ) -> SceneDescription:
        """The objects of one frame (*detections* of it, if already found)."""
        return self.describe_views(
            [frame], None if detections is None else [detections], remembered=remembered, expected=expected
        )

    def describe_views(
        self,
        frames: Sequence[Frame],
        detections: Sequence[Sequence[MarkerDetection]] | None = None,
        *,
        remembered: Sequence[ObservedObject] = (),
        expected: Sequence[ObservedObject] | None = None,
    ) -> SceneDescription:
        """The objects of several frames of the same moment (each with its own camera
        pose); *detections*, if given, has one sequence per frame.

        *expected*: the objects the last look at this scene read (None: those of
        *remembered*); see :meth:`_detect`."""
        if not frames:
            raise PerceptionError("describe_views needs at least one frame")
        if detections is not None and len(detections) != len(frames):
            raise PerceptionError(
                f"got {len(detections)} detection lists for {len(frames)} frames; give one per frame or none"
            )
        pinhole = [undistorted(f) for f in frames]
        if detections is None:
            detections = self._detect(pinhole, remembered if expected is None else expected)
        views: list[View] = []
        found: list[list[MarkerDetection]] = []
        best: dict[str, tuple[MarkerDetection, View]] = {}
        for frame, in_frame in zip(pinhole, detections, strict=True):
            found.append(list(in_frame))
            balanced = balance(frame.rgb, white_balance(frame, found[-1]))
            points = frame.points_world() if frame.depth is not None else None
            view = View(frame, colour_classes(balanced), points, balanced, background_colour(balanced))
            views.append(view)
            for d in found[-1]:
                if d.key not in best or _quality(d) > _quality(best[d.key][0]):
                    best[d.key] = (d, view)

        resolved: list[ObservedObject] = []
        if self.catalogue.fixtures:
            resolved.extend(fixtures_of(views))
        detected = sorted(best.values(), key=lambda dv: float(dv[0].position_m[2]))
        kept = still_there(views, remembered, [d for d, _ in detected])
        resolved.extend(kept)
        fixed = list(resolved)
        last = {o.marker_id: o for o in remembered if o.marker_id is not None}
        first = [_resolve(view, d, fixed, self.catalogue, last.get(d.key)) for d, view in detected]
        # Second pass: each object against all the others, so that two markers at the
        # same height (a fuse in a drawer) still find each other.
        for i, (d, view) in enumerate(detected):
            others = fixed + [o for j, o in enumerate(first) if j != i]
            resolved.append(_resolve(view, d, others, self.catalogue, last.get(d.key)))
        order = {id(o): i for i, o in enumerate(resolved)}
        objects = sorted(
            resolved,
            key=lambda o: (o.entity.marker_id is not None, int(o.entity.marker_id or -1), order[id(o)]),
        )
        return SceneDescription(
            objects=tuple(objects),
            detections=tuple(found[0]),
            more_detections=tuple(tuple(more) for more in found[1:]),
            obstacles=unknown_obstacles(views, objects),
        )

    def _detect(self, frames: Sequence[Frame], expected: Sequence[ObservedObject]) -> list[list[MarkerDetection]]:
        """The markers of each of *frames*. The passes for marks drawn over an image run on
        a first look (nothing *expected*) and where a marker the last look read is unread
        but in sight: no marker read now stands on it and some frame shows its plate's
        place (a marker out of view, covered or inside something cannot be read by any
        pass)."""
        read = [o for o in expected if o.seen and o.entity.marker_id is not None]
        plain = [self.detector.detect_plain(frame) for frame in frames]
        if read and not unread_in_sight(frames, read, [d for found in plain for d in found]):
            return plain
        return [self.detector.with_drawn_marks(frame, found) for frame, found in zip(frames, plain, strict=True)]


def describe(frame: Frame, detections: Sequence[MarkerDetection] | None = None) -> Environment:
    """The Environment of *frame* with the default detector (see :class:`SceneDescriber`)."""
    return SceneDescriber().describe(frame, detections).environment


def _quality(d: MarkerDetection) -> tuple[bool, bool, float]:
    """Which of two detections of one marker to read it from: whole, depth-refined, larger."""
    return (not d.at_image_edge, d.depth_refined, d.side_px)


def _marker_colour(view: View, d: MarkerDetection, catalogue: Catalogue) -> tuple[str | None, float, ColourShares]:
    """Palette colour (and its confidence) of the object just around marker *d*, and every
    palette colour's share of the pixels that decided it."""
    z = float(d.position_m[2])
    yaw = d.yaw_rad
    corners = box_corners(d.position_m, yaw, COLOUR_HALF_M, COLOUR_HALF_M, z - COLOUR_BELOW_M, z + COLOUR_ABOVE_M)
    window = view.roi(corners)
    if window is None:
        return None, 0.0, ColourShares({}, {})
    # Balanced to this marker's own white where it shows unclipped (lights of several
    # colours and directions tint each part of the table differently), else to the
    # frame's markers together.
    local = white_balance_gains(view.frame.rgb[white_ring(view.frame.rgb.shape[:2], [d])])
    if local is not None:
        pixels = balance(view.frame.rgb[window], local)
    else:
        pixels = (view.frame.rgb if view.balanced is None else view.balanced)[window]
    plate = plate_mask(d, view.classes.shape)[window]
    if view.points is not None:
        pts = view.points[window]
        lx_ly = Footprint((float(d.position_m[0]), float(d.position_m[1])), yaw, (0, 0, 0), 0).local(pts[..., :2])
        keep = (
            (np.abs(lx_ly[..., 0]) <= COLOUR_HALF_M)
            & (np.abs(lx_ly[..., 1]) <= COLOUR_HALF_M)
            & (pts[..., 2] >= z - COLOUR_BELOW_M)
            & (pts[..., 2] <= z + COLOUR_ABOVE_M)
        )
        # Within NEAR_RIM_M of the plate's edge: the object's own rim, not a neighbour touching it.
        near = np.maximum(np.abs(lx_ly[..., 0]), np.abs(lx_ly[..., 1])) <= MARKER_PLATE_M / 2 + NEAR_RIM_M
    else:
        keep = plate_mask(d, view.classes.shape, scale=8.0 / 6.0 * 1.15, grow_px=0)[window]
        near = keep
    keep &= ~plate
    palette = catalogue.object_palette
    shares = palette.shares(pixels[keep], background_lab=view.background_lab)
    colour, confidence = palette.best(shares)
    if confidence < MIXED_CONFIDENCE:
        # Two colours around the marker (a block touching another): the nearer pixels tell.
        rim_shares = palette.shares(pixels[keep & near], background_lab=view.background_lab)
        rim_colour, rim_confidence = palette.best(rim_shares)
        if rim_colour is not None and rim_confidence > confidence:
            return rim_colour, rim_confidence, rim_shares
    return colour, confidence, shares


def _supports(at_xy: np.ndarray, resolved: Sequence[ObservedObject]) -> list[Support]:
    table = Footprint((0.0, 0.0), 0.0, (1e3, 1e3, 0.0), 0.0)
    out = [Support(TABLE, 0.0, False, table)]
    for o in resolved:
        if o.state.kind is StateKind.INSIDE_HAND:
            continue
        model = KIND_MODELS.get(o.kind)
        if model is not None and model.interior is not None:
            region = _interior_footprint(o)
            if region.contains_xy(at_xy, margin_m=0.0):
                out.append(Support(o.entity, region.bottom_z_m, True, region))
                continue
        if o.footprint.contains_xy(at_xy):
            target = FUSE_RAIL if o.entity == BUS_BARS else o.entity
            out.append(Support(target, o.footprint.top_z_m, False, o.footprint))
    return out


def _interior_footprint(o: ObservedObject) -> Footprint:
    model = model_of(o.kind)
    assert model.interior is not None
    inner = model.interior
    if o.kind is ObjectKind.CASE:
        # A case of another size than the nominal keeps its wall thickness.
        wall_x, wall_y = model.size_m[0] / 2 - inner.half_x_m, model.size_m[1] / 2 - inner.half_y_m
        inner = replace(inner, half_x_m=o.footprint.size_m[0] / 2 - wall_x, half_y_m=o.footprint.size_m[1] / 2 - wall_y)
    c, s = math.cos(o.yaw_rad), math.sin(o.yaw_rad)
    if o.kind is ObjectKind.FUSE_HOLDER:
        cx = float(o.position_m[0]) + c * inner.centre_x_m
        cy = float(o.position_m[1]) + s * inner.centre_x_m
    else:
        cx, cy = o.footprint.centre_xy_m
    floor = o.footprint.bottom_z_m + inner.floor_z_m
    return Footprint((cx, cy), o.yaw_rad, (2 * inner.half_x_m, 2 * inner.half_y_m, 0.0), floor)


def _resolve(
    view: View,
    d: MarkerDetection,
    resolved: Sequence[ObservedObject],
    catalogue: Catalogue,
    last: ObservedObject | None = None,
) -> ObservedObject:
    """The object on marker *d*; *last*: how an earlier description saw it (a fuse
    holder whose drawer this view cannot tell keeps its state from there)."""
    z = float(d.position_m[2])
    supports = _supports(d.position_m, resolved)
    face_read = read_top_face(view, d, supports, catalogue) if view.points is None else None
    if face_read is not None:
        support = face_read.support
        state = State.inside(support.entity) if support.inside else State.on(support.entity)
        return _observed(
            view,
            d,
            face_read.kind,
            face_read.colour,
            face_read.confidence,
            face_read.footprint,
            state,
            face_read.residual_m,
        )
    colour, confidence, shares = _marker_colour(view, d, catalogue)
    entries = catalogue.candidates(colour, d.marker_id)
    if view.points is None and colour in CHROMATIC:
        # Without depth the marker's height is too coarse to tell a case's floor from a
        # block's top; the footprint tells: a case's floor is a wide patch of its colour.
        wide = colour_patch_ratio(view, d, colour) >= CASE_PATCH_RATIO
        entries = [e for e in entries if (e.kind is ObjectKind.CASE) == wide] or entries
    face = face_evidence(view, d)
    # With the face measured, kinds of other colours compete too, paying for the colour.
    others = [e for e in catalogue.candidates(None, d.marker_id) if e not in entries] if face is not None else []
    own_colour = {id(e): max(e.colours, key=lambda c: shares.get(c, 0.0)) for e in others}
    cost = {id(e): COLOUR_MISMATCH_M * max(0.0, confidence - share_for(e, shares, catalogue)) for e in others}
    fits = [
        fit_kind(entry, support, z, face, colour_cost_m=cost.get(id(entry), 0.0))
        for entry in [*entries, *others]
        for support in supports
        if not (support.inside and not entry.kind.graspable)
    ]
    best = min(fits, key=lambda f: f.score)
    if best.entry in others:
        colour = own_colour[id(best.entry)]
        confidence = shares.get(colour, 0.0)
    kind, support, residual = best.entry.kind, best.support, best.residual_m
    model = KIND_MODELS[kind]
    yaw = d.yaw_rad
    marker_height, scale = best.marker_height_m, best.scale
    allowed = max(MAX_HEIGHT_RESIDUAL_M, MAX_HEIGHT_RESIDUAL_SHARE * marker_height)
    held = residual > allowed and view.points is not None
    if held and kind in (ObjectKind.CUBE, ObjectKind.RECTANGLE, ObjectKind.CASE):
        # Nothing below explains the height: tell a cube from a rectangle by how far its
        # side faces reach down.
        extent = visible_extent(view, d)
        wanted = ObjectKind.RECTANGLE if extent > RECTANGLE_EXTENT_M else ObjectKind.CUBE
        if catalogue.entry(wanted) is not None:
            kind, model = wanted, KIND_MODELS[wanted]
        scale = 1.0 if face is None else min(max(face.block_width_m / min(model.size_m[:2]), 0.6), 1.4)
        marker_height = model.size_m[2] * scale + PLATE_PROUD_M
    bottom = z - marker_height
    if kind is ObjectKind.FUSE_HOLDER:
        size = model.size_m
    elif kind is ObjectKind.CASE:
        size = (model.size_m[0] * scale, model.size_m[1] * scale, model.size_m[2] * scale)
    else:
        size = (model.size_m[0] * scale, model.size_m[1] * scale, marker_height - PLATE_PROUD_M)
    centre = (
        float(d.position_m[0]) + math.cos(yaw) * model.centre_from_marker_x_m,
        float(d.position_m[1]) + math.sin(yaw) * model.centre_from_marker_x_m,
    )
    footprint = Footprint(centre, yaw, size, bottom)
    opening: float | None = None
    if kind is ObjectKind.FUSE_HOLDER:
        opening = _drawer_opening(view, d)
        if opening is None and view.points is not None and last is not None and last.kind is ObjectKind.FUSE_HOLDER:
            _LOG.info(
                'the fuse holder with marker "%s" is covered in this view; it stays %s as last seen', d.key, last.state
            )
            opening = last.opening_m
        is_open = opening is not None and opening >= DRAWER_OPEN_M - DRAWER_OPEN_SLACK_M
        state = State(kind=StateKind.OPEN if is_open else StateKind.CLOSED)
    elif held:
        state = State.held()
    elif support.inside:
        state = State.inside(support.entity)
    else:
        state = State.on(support.entity)
    return _observed(view, d, kind, colour, confidence, footprint, state, residual, opening)


def _observed(
    view: View,
    d: MarkerDetection,
    kind: ObjectKind,
    colour: str | None,
    confidence: float,
    footprint: Footprint,
    state: State,
    residual_m: float,
    opening_m: float | None = None,
) -> ObservedObject:
    """The object on marker *d*, named by its colour (chromatic kinds) and kind."""
    chromatic = colour is not None and KIND_MODELS[kind].colours == "chromatic"
    return ObservedObject(
        entity=Entity(name=f"{colour}_{kind.value}" if chromatic else kind.value, marker_id=d.key),
        kind=kind,
        colour=colour,
        position_m=np.asarray(d.position_m, float).copy(),
        yaw_rad=d.yaw_rad,
        footprint=footprint,
        state=state,
        opening_m=opening_m,
        height_residual_m=residual_m,
        camera=view.frame.camera,
        colour_confidence=confidence,
    )


def _drawer_opening(view: View, d: MarkerDetection) -> float | None:
    """How far a fuse holder's drawer is out (m), from where the cover starts behind the
    marker; None when the view cannot tell. Points higher than COVER_TOP_M above the
    marker are something over the holder (the hand, what it holds), not its cover; where
    they hide the stretch just before the first cover point seen, the cover may start
    earlier, out of sight, and the view cannot tell."""
    if view.points is None:
        return None
    z = float(d.position_m[2])
    reach = DRAWER_COVER_FROM_MARKER_M + 0.1
    corners = box_corners(d.position_m, d.yaw_rad, reach, 0.02, z - 0.06, z + 0.01)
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
    over = height > z + COVER_TOP_M
    covered = along[(height >= z + 0.002) & ~over]
    low = along[height <= z - 0.02]
    if covered.size == 0:
        return float(along.max()) - DRAWER_COVER_FROM_MARKER_M if low.size and not over.any() else None
    edge = float(np.percentile(covered, 2.0))
    before = (along < edge) & (along >= edge - HIDDEN_STRETCH_M)
    if (over & (along < edge)).any() and not (before & ~over).any():
        return None
    return max(0.0, edge - DRAWER_COVER_FROM_MARKER_M)
