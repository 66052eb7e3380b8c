"""How well each catalogue kind, standing on (or in) each support, explains a marker:
its height, its face (width, rim) and the colour read around it."""

from __future__ import annotations

import math
from dataclasses import dataclass

from leracs.perception.catalogue import Catalogue, CatalogueKind
from leracs.perception.colour import ColourShares
from leracs.perception.kinds import KIND_MODELS, PLATE_PROUD_M
from leracs.perception.observed import TABLE, Footprint
from leracs.perception.shape import FaceEvidence
from leracs.scene.entities import Entity
from leracs.scene.layout import ObjectKind

#: How much worse (m) "inside a container" and "on another object" may explain the
#: height than "on the table" and still win.
INSIDE_PREFERENCE_M = 0.008
ON_OBJECT_PREFERENCE_M = 0.002


@dataclass
class Support:
    """What a marker's object may stand on (or, *inside*, in): its top height (m) and region."""

    entity: Entity
    top_z_m: float
    inside: bool
    region: Footprint


@dataclass(frozen=True)
class Fit:
    """How well one catalogue kind on one support explains a marker."""

    score: float
    entry: CatalogueKind
    support: Support
    residual_m: float
    marker_height_m: float
    scale: float


#: Penalty (m) for a kind the rim evidence speaks against (a block with a rim around its
#: face, a case without), and for a face width outside a kind's tolerance.
RIM_PENALTY_M = 0.03
WIDTH_PENALTY_M = 0.01
#: A fuse holder's marker lies on its front block, a face that spans (nearly) the holder's
#: width: a face narrower than this share of it is a block's, and the holder pays
#: RIM_PENALTY_M. Holders measured 0.88-0.89 of their width, a dummy fuse 0.54, on the
#: tuning seeds of bench/perception.py (from 1_000_000).
HOLDER_FACE_SHARE = 0.75
#: A kind that does not come in the colour read around the marker may still explain it
#: when its shape fits much better (a pale block in shadow read as black, a dark blue one
#: as black): it pays this much (m) per unit of share the read colour has over the best of
#: the kind's own colours. Less than RIM_PENALTY_M, so a contradicted shape outweighs a
#: confident colour; set on the tuning seeds of bench/perception.py (from 1_000_000).
COLOUR_MISMATCH_M = 0.02


def fit_kind(
    entry: CatalogueKind, support: Support, z: float, face: FaceEvidence | None, colour_cost_m: float = 0.0
) -> Fit:
    """Marker height *z* against *entry* standing on (or in) *support*. A block's height
    follows from its face's width and the kind's aspect when the face was measured, else
    from the nominal height within the tolerance; a case's marker lies on its floor."""
    model = KIND_MODELS[entry.kind]
    nominal_side = min(entry.size_m[0], entry.size_m[1])
    observed = z - support.top_z_m
    penalty = 0.0
    scale = 1.0
    if entry.kind is ObjectKind.CASE:
        expected = model.marker_height_m
        residual = abs(observed - expected)
        if face is not None and model.interior is not None:
            penalty += 0.0 if face.rim else RIM_PENALTY_M
            wall_m = model.size_m[0] / 2 - model.interior.half_x_m
            scale = (face.case_width_m + 2 * wall_m) / nominal_side
    elif face is not None and entry.kind is not ObjectKind.FUSE_HOLDER:
        expected = entry.aspect * face.block_width_m + PLATE_PROUD_M
        residual = abs(observed - expected)
        penalty += RIM_PENALTY_M if face.rim else 0.0
        penalty += 0.0 if entry.fits_width(face.block_width_m) else WIDTH_PENALTY_M
        scale = face.block_width_m / nominal_side
    else:
        if face is not None and entry.kind is ObjectKind.FUSE_HOLDER:
            narrow = face.case_width_m < HOLDER_FACE_SHARE * min(entry.size_m[0], entry.size_m[1])
            penalty += RIM_PENALTY_M if narrow else 0.0
        nominal = model.marker_height_m
        low, high = nominal * (1.0 - entry.tolerance), nominal * (1.0 + entry.tolerance)
        expected = min(max(observed, low), high)
        residual = abs(observed - expected) + 0.1 * abs(observed - nominal)
        scale = expected / nominal
    score = residual + penalty + colour_cost_m
    if support.inside:
        score -= INSIDE_PREFERENCE_M
    elif support.entity != TABLE:
        score -= ON_OBJECT_PREFERENCE_M
    lo, hi = 1.0 - entry.tolerance, 1.0 + entry.tolerance
    return Fit(score, entry, support, residual, expected, min(max(scale, lo), hi))


def share_for(entry: CatalogueKind, shares: ColourShares, catalogue: Catalogue) -> float:
    """How much of the colour vote around a marker *entry*'s colours have. For a kind that
    only comes in achromatic colours every achromatic vote counts: shadow and exposure
    move lightness (white, grey, black) far more than hue."""
    palette = catalogue.object_palette
    if all(c in palette.achromatic for c in entry.colours):
        return sum(shares.own.get(c, 0.0) for c in palette.achromatic)
    return max(shares.get(c, 0.0) for c in entry.colours)


#: Without depth, the kind comes from the top face measured in the marker's plane
#: (:mod:`leracs.perception.top_face`): each way a kind can lie (a rectangle standing or
#: on its side) is a face (short, long) and a height. The cost adds the log gaps of the
#: face's aspect (weighted: it does not depend on the objects' real size, which is not the
#: catalogue's), of its short side, and of the marker's height above its support (weighted
#: less: a photo's marker heights come from PnP alone and are off by 1-2 cm); heights
#: below TOP_FACE_MIN_HEIGHT_M count as that. Set on the two shared photographs
#: (../shared/data/real_photos), whose objects are about 1.5 times the catalogue's size.
TOP_FACE_ASPECT_WEIGHT = 2.0
TOP_FACE_HEIGHT_WEIGHT = 0.5
TOP_FACE_MIN_HEIGHT_M = 0.01


def fit_top_face(entry: CatalogueKind, support: Support, z: float, short_m: float, long_m: float) -> Fit:
    """How well *entry* on *support* explains a marker at height *z* on a painted top face
    of sides *short_m* <= *long_m* (m); the best way for the kind to lie."""
    model = KIND_MODELS[entry.kind]
    observed = max(z - support.top_z_m, TOP_FACE_MIN_HEIGHT_M)
    a, b, c = entry.size_m
    if entry.kind is ObjectKind.CASE:
        poses = [(min(a, b), max(a, b), model.marker_height_m)]
    else:
        poses = [(min(p, q), max(p, q), r + PLATE_PROUD_M) for p, q, r in ((a, b, c), (a, c, b), (b, c, a))]
    best: Fit | None = None
    aspect = long_m / max(short_m, 1e-6)
    for face_short, face_long, height in poses:
        scale = short_m / face_short
        expected = height if entry.kind is ObjectKind.CASE else height * scale
        cost = (
            TOP_FACE_ASPECT_WEIGHT * abs(math.log(aspect / (face_long / face_short)))
            + abs(math.log(scale))
            + TOP_FACE_HEIGHT_WEIGHT * abs(math.log(observed / max(expected, TOP_FACE_MIN_HEIGHT_M)))
        )
        if support.inside:
            cost -= INSIDE_PREFERENCE_M
        elif support.entity != TABLE:
            cost -= ON_OBJECT_PREFERENCE_M
        fit = Fit(cost, entry, support, abs(z - support.top_z_m - expected), expected, scale)
        if best is None or fit.score < best.score:
            best = fit
    assert best is not None
    return best
