"""The painted top face a marker lies on, measured in the marker's own plane from colour
and edges: what a frame without depth (a photograph) says about an object's size.

The marker is a known square on the face, so the face's extent in marker units is its
size in metres at any camera height and in perspective. Pixels are mapped onto the plane
through the marker's centre parallel to the table (the frame's pose, or the table frame
found from the markers), and that plane's scale is fixed by the marker's own corners.

The face is grown from the marker's plate: the paint's hue is the dominant hue of a ring
just outside the plate (a drawn digit or a neighbour over part of it is outvoted), the
object's *silhouette* is the region of that hue connected to the plate (the white table,
grey shadows and other paints stop it), and the *top face* is the part of it lit like
the ring and not cut off by an edge (side faces are shaded differently and meet the top
at an edge).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.colour import CLIPPED_VALUE, MIN_CHROMA, is_background
from leracs.perception.markers import MarkerDetection

#: The plate (black square and white quiet zone) as a multiple of the marker's side.
PLATE_SCALE = 8.0 / 6.0
#: The ring whose paint gives the face's hue: from RING_INNER to RING_OUTER half plates.
RING_INNER, RING_OUTER = 1.08, 1.6
#: How far (half plates) from the marker the face is looked for: a case up to about
#: 4.5 marker sides across with its marker off centre fits.
REACH_HALF_PLATES = 7.0
#: Hue (deg) within which a pixel has the face's paint, and the share of the paint's
#: chroma it needs (shadows on the white table and the table itself have far less).
#: Set on the two shared photographs (../shared/data/real_photos) and the tuning seeds
#: of bench/perception.py (from 1_000_000).
HUE_TOLERANCE_DEG = 24.0
MIN_CHROMA_SHARE = 0.4
#: A top-face pixel is lit like the ring: within this much lightness (L*) of its median.
#: Tuned on the two shared photographs (side faces there are 15-35 L* darker).
TOP_LIGHTNESS_TOLERANCE = 14.0
#: Canny thresholds (on L*, 8-bit scaled) of the edges that part the top from side faces.
EDGE_LOW, EDGE_HIGH = 30, 70
#: Fewest chromatic ring pixels (share of the ring) for a painted face at all.
MIN_PAINT_SHARE = 0.3
#: The extent is taken between these percentiles of the face's coordinates (drawn lines
#: and stray pixels do not stretch it).
EXTENT_PERCENTILES = (1.0, 99.0)


@dataclass(frozen=True)
class TopFace:
    """A marker's painted face: its extent (m) along the marker's x and y axes and its
    centre from the marker's (m, same axes), its paint (CIELAB median), the masks (H, W)
    of the top face and of the whole same-paint silhouette (side faces included), and the
    top face's pixels (N, 3) just around the plate (its colour)."""

    extent_m: tuple[float, float]
    centre_offset_m: tuple[float, float]
    paint_lab: tuple[float, float, float]
    top: np.ndarray
    silhouette: np.ndarray
    top_pixels_rgb: np.ndarray

    @property
    def short_m(self) -> float:
        return min(self.extent_m)

    @property
    def long_m(self) -> float:
        return max(self.extent_m)

    @property
    def aspect(self) -> float:
        return self.long_m / max(self.short_m, 1e-6)


class MarkerPlane:
    """Pixels <-> metric coordinates (x, y) m on the plane through a marker's centre
    parallel to the table, with the marker's axes and its known side as the scale."""

    def __init__(self, frame: Frame, d: MarkerDetection) -> None:
        self.K = np.asarray(frame.K, float)
        self.K_inv = np.linalg.inv(self.K)
        R_world_camera = np.asarray(frame.T_world_camera, float)[:3, :3]
        normal = R_world_camera.T @ np.array([0.0, 0.0, 1.0])  # table up, camera frame
        self.normal = normal / np.linalg.norm(normal)
        self.centre = np.asarray(d.T_camera_marker[:3, 3], float)
        x_axis = np.asarray(d.T_camera_marker[:3, 0], float)
        x_axis = x_axis - self.normal * float(x_axis @ self.normal)
        self.x_axis = x_axis / np.linalg.norm(x_axis)
        self.y_axis = np.cross(self.normal, self.x_axis)
        if float(self.y_axis @ d.T_camera_marker[:3, 1]) < 0:
            self.y_axis = -self.y_axis
        corners = self._raw(d.corners_px)
        side = float(np.mean(np.linalg.norm(corners - np.roll(corners, -1, axis=0), axis=1)))
        self.scale = d.size_m / max(side, 1e-9)

    def _raw(self, pixels: np.ndarray) -> np.ndarray:
        uv1 = np.column_stack(
            [np.asarray(pixels, float).reshape(-1, 2), np.ones(len(np.asarray(pixels).reshape(-1, 2)))]
        )
        rays = uv1 @ self.K_inv.T
        along = rays @ self.normal
        with np.errstate(divide="ignore", invalid="ignore"):
            t = float(self.centre @ self.normal) / along
        points = rays * t[:, None] - self.centre
        return np.column_stack([points @ self.x_axis, points @ self.y_axis])

    def local(self, pixels: np.ndarray) -> np.ndarray:
        """Metric plane coordinates (N, 2) of pixels (N, 2)."""
        return self._raw(pixels) * self.scale

    def pixels(self, local_m: np.ndarray) -> np.ndarray:
        """Pixel coordinates (N, 2) of plane coordinates (N, 2) m."""
        xy = np.asarray(local_m, float).reshape(-1, 2) / self.scale
        points = self.centre + xy[:, :1] * self.x_axis + xy[:, 1:] * self.y_axis
        uv = points @ self.K.T
        return uv[:, :2] / uv[:, 2:3]


def _lab(rgb: np.ndarray) -> np.ndarray:
    return np.asarray(cv2.cvtColor(np.ascontiguousarray(rgb, np.float32) / 255.0, cv2.COLOR_RGB2LAB), np.float32)


def _hue_deg(lab: np.ndarray) -> np.ndarray:
    return np.degrees(np.arctan2(lab[..., 2], lab[..., 1]))


def _hue_gap(a: np.ndarray, b: float) -> np.ndarray:
    return np.abs((a - b + 180.0) % 360.0 - 180.0)


def _dominant_hue(hue: np.ndarray, weight: np.ndarray) -> float:
    """The circular mean hue (deg) of the strongest 20-degree cluster of *hue*."""
    bins = np.floor((hue % 360.0) / 10.0).astype(int)
    hist = np.bincount(bins, weights=weight, minlength=36)
    pooled = hist + np.roll(hist, 1) + np.roll(hist, -1)
    peak = (int(np.argmax(pooled)) + 0.5) * 10.0
    near = _hue_gap(hue, peak) <= 20.0
    angle = np.radians(hue[near])
    return float(
        np.degrees(math.atan2(float((weight[near] * np.sin(angle)).sum()), float((weight[near] * np.cos(angle)).sum())))
    )


def measure_top_face(
    frame: Frame, balanced: np.ndarray, d: MarkerDetection, background_lab: np.ndarray | None = None
) -> TopFace | None:
    """The painted face marker *d* lies on, from the white-balanced image *balanced*
    (H, W, 3) of *frame*, leaving out the table's colour *background_lab* (CIELAB, see
    :func:`leracs.perception.colour.background_colour`); None when the ring around the plate is not painted (an
    achromatic object) or the plane cannot be formed."""
    plane = MarkerPlane(frame, d)
    if not np.isfinite(plane.scale):
        return None
    half_plate = 0.5 * d.size_m * PLATE_SCALE
    reach = REACH_HALF_PLATES * half_plate
    square = np.array([[-reach, -reach], [reach, -reach], [reach, reach], [-reach, reach]])
    uv = plane.pixels(square)
    if not np.all(np.isfinite(uv)):
        return None
    h, w = balanced.shape[:2]
    x0, y0 = np.clip(np.floor(uv.min(axis=0)).astype(int), 0, [w, h])
    x1, y1 = np.clip(np.ceil(uv.max(axis=0)).astype(int) + 1, 0, [w, h])
    if x1 - x0 < 3 or y1 - y0 < 3:
        return None
    rgb = balanced[y0:y1, x0:x1]
    lab = _lab(rgb)
    cols, rows = np.meshgrid(np.arange(x0, x1), np.arange(y0, y1))
    local = plane.local(np.column_stack([cols.ravel(), rows.ravel()])).reshape((*rows.shape, 2))
    radius = np.max(np.abs(local), axis=-1) / half_plate
    plate = radius <= 1.02
    ring = (radius >= RING_INNER) & (radius <= RING_OUTER)
    chroma = np.hypot(lab[..., 1], lab[..., 2])
    hue = _hue_deg(lab)
    # A saturated paint clips one or two channels and keeps its hue; a blown-out white
    # clips all three.
    usable = rgb.min(axis=-1) < CLIPPED_VALUE
    if background_lab is not None:
        usable &= ~is_background(lab.reshape(-1, 3), np.asarray(background_lab, np.float32)).reshape(usable.shape)
    painted_ring = ring & (chroma >= MIN_CHROMA) & usable
    if int(ring.sum()) == 0 or painted_ring.sum() < MIN_PAINT_SHARE * ring.sum():
        return None
    paint_hue = _dominant_hue(hue[painted_ring], chroma[painted_ring])
    in_paint = painted_ring & (_hue_gap(hue, paint_hue) <= HUE_TOLERANCE_DEG)
    paint_chroma = float(np.median(chroma[in_paint]))
    paint_l = float(np.median(lab[..., 0][in_paint]))
    paint_ab = (float(np.median(lab[..., 1][in_paint])), float(np.median(lab[..., 2][in_paint])))
    same_paint = (
        usable
        & (_hue_gap(hue, paint_hue) <= HUE_TOLERANCE_DEG)
        & (chroma >= max(MIN_CHROMA, MIN_CHROMA_SHARE * paint_chroma))
    )
    silhouette = _grown(same_paint | plate, plate)
    lightness = np.clip(lab[..., 0] * 2.55, 0, 255).astype(np.uint8)
    edges = cv2.Canny(cv2.GaussianBlur(lightness, (0, 0), 1.0), EDGE_LOW, EDGE_HIGH) > 0
    lit_like_ring = np.abs(lab[..., 0] - paint_l) <= TOP_LIGHTNESS_TOLERANCE
    top = _grown((same_paint & lit_like_ring & ~edges) | plate, plate)
    top &= silhouette
    coords = local[top & ~plate]
    if len(coords) < 12:
        return None
    lo, hi = EXTENT_PERCENTILES
    low_x, high_x = (float(v) for v in np.percentile(coords[:, 0], [lo, hi]))
    low_y, high_y = (float(v) for v in np.percentile(coords[:, 1], [lo, hi]))
    extent_x, extent_y = high_x - low_x, high_y - low_y
    full_top = np.zeros((h, w), bool)
    full_top[y0:y1, x0:x1] = top
    full_silhouette = np.zeros((h, w), bool)
    full_silhouette[y0:y1, x0:x1] = silhouette
    near = top & (radius >= RING_INNER) & (radius <= RING_OUTER)
    return TopFace(
        extent_m=(max(extent_x, 2 * half_plate), max(extent_y, 2 * half_plate)),
        centre_offset_m=(0.5 * (low_x + high_x), 0.5 * (low_y + high_y)),
        paint_lab=(paint_l, *paint_ab),
        top=full_top,
        silhouette=full_silhouette,
        top_pixels_rgb=rgb[near],
    )


def _grown(candidate: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """The connected parts of *candidate* (closed over 1-px gaps) that touch *seed*."""
    closed = cv2.morphologyEx(candidate.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    count, labels = cv2.connectedComponents(closed, connectivity=4)
    if count <= 1:
        return np.zeros(candidate.shape, bool)
    ring = cv2.dilate(seed.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    touching = np.unique(labels[ring & (closed > 0)])
    touching = touching[touching > 0]
    return np.isin(labels, touching) & candidate
