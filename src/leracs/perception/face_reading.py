"""Reading an object from its marker's surroundings in a frame without depth: white
balance from the marker's own white border, then the painted top face measured in the
marker's plane (:mod:`leracs.perception.top_face`) gives the colour and the kind."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.catalogue import Catalogue
from leracs.perception.colour import balance, white_balance_gains
from leracs.perception.kind_fit import Support, fit_top_face
from leracs.perception.kinds import KIND_MODELS, PLATE_PROUD_M
from leracs.perception.markers import MarkerDetection
from leracs.perception.observed import Footprint, View, plate_mask
from leracs.perception.top_face import TopFace, measure_top_face
from leracs.scene.layout import ObjectKind

#: The white quiet zone around a marker's black square, as scales of the square about
#: its centre (the plate's edge is at 8/6): its pixels give the white balance.
WHITE_RING_SCALES = (1.10, 1.22)


def white_ring(shape: tuple[int, int], detections: Sequence[MarkerDetection]) -> np.ndarray:
    """Mask (H, W) of the white quiet zones of *detections*."""
    ring = np.zeros(shape, bool)
    for d in detections:
        inner, outer = (plate_mask(d, shape, scale=s, grow_px=0) for s in WHITE_RING_SCALES)
        ring |= outer & ~inner
    return ring


def white_balance(frame: Frame, detections: Sequence[MarkerDetection]) -> np.ndarray | None:
    """Linear gains that make the markers' white quiet zones grey (None without markers)."""
    if not detections:
        return None
    return white_balance_gains(frame.rgb[white_ring(frame.rgb.shape[:2], detections)])


def top_face_of(
    frame: Frame, d: MarkerDetection, background_lab: np.ndarray | None, balanced: np.ndarray | None = None
) -> TopFace | None:
    """The painted face of marker *d* in *frame*, white-balanced to the marker's own white
    border (else to *balanced*, the frame balanced to all its markers)."""
    local = white_balance_gains(frame.rgb[white_ring(frame.rgb.shape[:2], [d])])
    image = balance(frame.rgb, local) if local is not None else balanced
    return measure_top_face(frame, frame.rgb if image is None else image, d, background_lab)


@dataclass(frozen=True)
class FaceReading:
    """What a marker's top face says: kind, colour (and its share of the face's pixels
    around the plate), the footprint, what it stands on and the height residual (m)."""

    kind: ObjectKind
    colour: str
    confidence: float
    footprint: Footprint
    support: Support
    residual_m: float


def read_top_face(
    view: View, d: MarkerDetection, supports: Sequence[Support], catalogue: Catalogue
) -> FaceReading | None:
    """The object of marker *d* from its painted top face: the colour of the face just
    around the plate, the kind whose face (and, less, height) fits best, the footprint the
    face's, centred where the face is. None when the face is not painted in a chromatic
    palette colour (achromatic objects are read the usual way)."""
    top = top_face_of(view.frame, d, view.background_lab, view.balanced)
    if top is None:
        return None
    palette = catalogue.object_palette
    colour, confidence = palette.best(palette.shares(top.top_pixels_rgb, background_lab=view.background_lab))
    if colour is None or colour not in palette.chromatic:
        return None
    z = float(d.position_m[2])
    entries = [e for e in catalogue.candidates(colour, d.marker_id) if colour in e.colours]
    if not entries:
        return None
    fits = [
        fit_top_face(entry, support, z, top.short_m, top.long_m)
        for entry in entries
        for support in supports
        if not (support.inside and not entry.kind.graspable)
    ]
    best = min(fits, key=lambda f: f.score)
    kind = best.entry.kind
    c, s = math.cos(d.yaw_rad), math.sin(d.yaw_rad)
    ox, oy = top.centre_offset_m
    centre = (float(d.position_m[0]) + c * ox - s * oy, float(d.position_m[1]) + s * ox + c * oy)
    height = KIND_MODELS[kind].size_m[2] if kind is ObjectKind.CASE else best.marker_height_m - PLATE_PROUD_M
    footprint = Footprint(centre, d.yaw_rad, (top.extent_m[0], top.extent_m[1], height), z - best.marker_height_m)
    return FaceReading(kind, colour, confidence, footprint, best.support, best.residual_m)
