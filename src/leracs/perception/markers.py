"""ArUco markers: detection, pose, world position, and the annotated image the user sees.

Pose comes from ``cv2.solvePnP`` with ``SOLVEPNP_IPPE_SQUARE`` on the four corners (OpenCV
5 has no ``estimatePoseSingleMarkers``). PnP alone is biased along the optical axis at
640x480 (~14 mm, DESIGN.md §4), so when the frame has depth the marker centre is refined:
a plane is fitted to the back-projected depth inside the marker and the ray through the
marker's projected centre is intersected with it (< 1 mm in simulation).

Marker frame (OpenCV's): origin at the centre of the black square, x to the marker's
right, y up the marker, z out of its face; corners in the order top-left, top-right,
bottom-right, bottom-left.

Detector parameters (:func:`detector_parameters`) differ from OpenCV's defaults in two
places, both found on simulated frames (``bench/perception.py``):

* ``minMarkerDistanceRate`` 0.05 (OpenCV 4.7+ uses 0.125): the adaptive thresholds at
  several window sizes each find the same marker with corners a pixel or two apart; with
  0.125 those copies counted as "too close" and a small marker (~25 px) could vanish
  altogether (marker 0 of ``make_layout("complex", 302819)`` from the top camera); 0.05
  keeps one of them.
* ``minDistanceToBorder`` 0: a marker whose black square touches the image edge (or is
  cut by a few pixels, less than its border cell) is still read; its corners on the edge
  are then off by as much as is cut, so such detections carry ``at_image_edge`` and a
  view that shows the marker whole is preferred where there is one.
* ``perspectiveRemovePixelPerCell`` 10 and ``perspectiveRemoveIgnoredMarginPerCell``
  0.35 (OpenCV: 4 and 0.13): a slightly soft image (blur of ~1 px, JPEG) smears a
  20 px marker's cells into each other; reading each cell from more, central samples
  keeps its bits. With these, a second pass over an unsharp-masked copy of the image
  (:data:`SHARPEN_SIGMA_PX`), a third over it in linear light and, for small images, a
  fourth at twice the size (:data:`UPSCALE_MAX_SIDE_PX`) find the rest.

The last two were tuned on randomised scenes (``leracs.sim.appearance``) of layout seeds
1_000_000-1_000_012 (simple and complex, top camera, blur 0.5-1.2 px), outside the
validation experiment's seeds (0..999_999); ``bench/perception.py`` reports a held-out
set of seeds from 2_000_000 on. The first was found on ``make_layout("complex",
302819)``, a validation trial, and is kept because it was re-checked on those seeds.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable
from dataclasses import dataclass

import cv2
import numpy as np

from leracs.perception.camera import Frame, undistorted
from leracs.perception.drawn_marks import achromatic_fills, filled_parameters
from leracs.perception.errors import PerceptionError
from leracs.scene.layout import MARKER_DICTIONARY, MARKER_SIZE_M

#: Fewest valid depth pixels inside a marker for the depth refinement.
MIN_DEPTH_SAMPLES = 12
#: Part of the marker (about its centre) whose depth is sampled.
DEPTH_SAMPLE_SCALE = 0.7
#: A corner this close (px) to the image edge marks a detection as ``at_image_edge``.
IMAGE_EDGE_PX = 1.5
#: Two detections of one id whose centres are closer than this share of their side are
#: one marker found twice (kept once).
SAME_MARKER_SHARE = 0.5
#: Gaussian sigma (px) of the unsharp mask of the second detection pass.
SHARPEN_SIGMA_PX = 1.0
#: Images whose longer side is at most this (px) get a fourth pass at twice the size
#: (found on wrist frames of the validation's ``sensor`` condition for layout seeds
#: 3_000_000-3_000_014, outside the experiment's seeds: blur and JPEG lose a 23 px marker
#: that the upscaled pass reads).
UPSCALE_MAX_SIDE_PX = 1024
#: The third pass reads the image in linear light (a 2.2 gamma undone): optical blur
#: happens in linear light, so in an over-exposed, soft image the white quiet zone
#: bleeds over the thin black border in the encoded image but not in linear values.
_TO_LINEAR_U8 = np.round((np.arange(256) / 255.0) ** 2.2 * 255.0).astype(np.uint8)


def detector_parameters() -> cv2.aruco.DetectorParameters:
    """OpenCV's ArUco parameters as LERACS uses them (see the module docstring)."""
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    params.minMarkerDistanceRate = 0.05
    params.minDistanceToBorder = 0
    params.perspectiveRemovePixelPerCell = 10
    params.perspectiveRemoveIgnoredMarginPerCell = 0.35
    return params


def dictionary_names() -> list[str]:
    """The predefined ArUco/AprilTag dictionaries OpenCV knows (``DICT_4X4_50``, ...)."""
    return sorted(n for n in dir(cv2.aruco) if n.startswith("DICT_"))


def get_dictionary(name: str) -> cv2.aruco.Dictionary:
    """The predefined dictionary *name*, e.g. ``DICT_4X4_50`` or the thesis's ``DICT_5X5_100``."""
    if name not in dictionary_names():
        raise PerceptionError(
            f"unknown ArUco dictionary {name!r}; choose one of: {', '.join(dictionary_names())}"
        )
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


@dataclass(frozen=True)
class MarkerDetection:
    """One marker seen in one frame.

    corners_px: (4, 2) image corners (tl, tr, br, bl); centre_px: (2,) the projected
    centre; T_camera_marker: (4, 4) PnP pose (m); position_m: (3,) world centre (m),
    depth-refined when ``depth_refined``; R_world_marker: (3, 3); at_image_edge: a
    corner lies on the image edge, so the square may be cut and its pose is coarser.
    """

    marker_id: int
    corners_px: np.ndarray
    centre_px: np.ndarray
    T_camera_marker: np.ndarray
    position_m: np.ndarray
    R_world_marker: np.ndarray
    size_m: float
    depth_refined: bool
    reprojection_error_px: float
    at_image_edge: bool = False

    @property
    def key(self) -> str:
        """The id as the thesis writes it in entity names: ``"3"``."""
        return str(self.marker_id)

    @property
    def yaw_rad(self) -> float:
        """World yaw of the marker's x axis about world z (rad)."""
        x_axis = self.R_world_marker[:, 0]
        return math.atan2(float(x_axis[1]), float(x_axis[0]))

    @property
    def normal_world(self) -> np.ndarray:
        """Unit normal of the marker face in the world frame, (3,)."""
        return self.R_world_marker[:, 2].copy()

    @property
    def side_px(self) -> float:
        """Mean edge length of the marker in the image (px)."""
        c = self.corners_px
        return float(np.mean(np.linalg.norm(c - np.roll(c, -1, axis=0), axis=1)))


class MarkerDetector:
    """Finds markers of one dictionary and size in frames."""

    def __init__(
        self,
        dictionary: str = MARKER_DICTIONARY,
        marker_size_m: float = MARKER_SIZE_M,
        *,
        refine_with_depth: bool = True,
    ) -> None:
        if not marker_size_m > 0:
            raise PerceptionError(f"marker size must be positive (m), got {marker_size_m}")
        self.dictionary_name = dictionary
        self.marker_size_m = float(marker_size_m)
        self.refine_with_depth = refine_with_depth
        self._detector = cv2.aruco.ArucoDetector(get_dictionary(dictionary), detector_parameters())
        self._filled_detector = cv2.aruco.ArucoDetector(
            get_dictionary(dictionary), filled_parameters(detector_parameters())
        )
        h = self.marker_size_m / 2.0
        self._object_points = np.array(
            [[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]], dtype=np.float64
        )

    def detect(self, frame: Frame, *, expected: Collection[int] = ()) -> list[MarkerDetection]:
        """Every marker of the dictionary in *frame*, sorted by id (an empty list if none).
        A frame with lens distortion is first resampled to its pinhole image (pixel
        coordinates of the detections are those of :func:`undistorted` of it).

        *expected*: marker ids the frame is known to show. When the plain passes read
        every one of them, the passes for marks drawn over the image are skipped; with none
        expected (a first look, a photograph) they always run."""
        frame = undistorted(frame)
        out = self.detect_plain(frame)
        if not expected or not {d.marker_id for d in out}.issuperset(expected):
            out = self.with_drawn_marks(frame, out)
        return out

    def detect_plain(self, frame: Frame) -> list[MarkerDetection]:
        """The markers of *frame* that the passes over its grey image read (no passes for
        drawn marks), sorted by id."""
        frame = undistorted(frame)
        gray = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2GRAY)
        sharp = cv2.addWeighted(gray, 2.0, cv2.GaussianBlur(gray, (0, 0), SHARPEN_SIGMA_PX), -1.0, 0)
        linear = _TO_LINEAR_U8[gray]
        passes = [(gray, 1.0, self._detector), (sharp, 1.0, self._detector), (linear, 1.0, self._detector)]
        if max(gray.shape) <= UPSCALE_MAX_SIDE_PX:
            # Small images have small markers: read once more at twice the size (linear
            # light), where the adaptive threshold and the corner refinement have more
            # pixels per cell. Pixel centres map as u' = 2u + 0.5.
            big = cv2.resize(gray, None, fx=2.0, fy=2.0, interpolation=cv2.INTER_CUBIC)
            passes.append((_TO_LINEAR_U8[big], 2.0, self._detector))
        return _once_each(sorted(self._read(passes, frame), key=_best_first))

    def with_drawn_marks(self, frame: Frame, plain: list[MarkerDetection]) -> list[MarkerDetection]:
        """*plain* (:meth:`detect_plain` of *frame*) with the markers that only the passes
        over *frame* with its marks drawn in colour filled in read
        (:mod:`leracs.perception.drawn_marks`). Where both read one, the plain image's
        corners are kept (a fill moves an edge by a fraction of a pixel)."""
        frame = undistorted(frame)
        seen = {d.marker_id for d in plain}
        filled = [(image, 1.0, self._filled_detector) for image in achromatic_fills(frame.rgb)]
        more = [d for d in self._read(filled, frame) if d.marker_id not in seen]
        return _once_each(sorted([*plain, *more], key=_best_first))

    def _read(
        self, passes: list[tuple[np.ndarray, float, cv2.aruco.ArucoDetector]], frame: Frame
    ) -> list[MarkerDetection]:
        """The detections of each (image, scale, detector) pass (pixels mapped back from *scale*)."""
        K = np.asarray(frame.K, dtype=np.float64)
        T_wc = np.asarray(frame.T_world_camera, dtype=np.float64)
        out = []
        for image, scale, detector in passes:
            corners, ids, _ = detector.detectMarkers(image)
            if ids is None or len(ids) == 0:
                continue
            for quad, marker_id in zip(corners, ids.ravel(), strict=True):
                quad_px = quad.reshape(4, 2).astype(np.float64)
                if scale != 1.0:
                    quad_px = (quad_px + 0.5) / scale - 0.5
                detection = self._locate(int(marker_id), quad_px, K, T_wc, frame)
                if detection is not None:
                    out.append(detection)
        return out

    def _locate(
        self, marker_id: int, corners: np.ndarray, K: np.ndarray, T_wc: np.ndarray, frame: Frame
    ) -> MarkerDetection | None:
        ok, rvec, tvec = cv2.solvePnP(
            self._object_points, corners, K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE
        )
        if not ok:
            return None
        R_cm, _ = cv2.Rodrigues(rvec)
        T_cm = np.eye(4)
        T_cm[:3, :3], T_cm[:3, 3] = R_cm, tvec.ravel()
        projected, _ = cv2.projectPoints(self._object_points, rvec, tvec, K, None)
        error = float(np.mean(np.linalg.norm(projected.reshape(4, 2) - corners, axis=1)))
        centre_px = quad_centre(corners)
        centre_cam = T_cm[:3, 3]
        refined = False
        if self.refine_with_depth and frame.depth is not None:
            plane = _depth_plane(corners, centre_px, frame.depth, K)
            if plane is not None:
                on_plane = _rays_on_plane(np.vstack([centre_px, corners]), K, *plane)
                if on_plane is not None:
                    centre_cam, refined = on_plane[0], True
                    R_cm = _rotation_from_corners(on_plane[1:], R_cm)
        position = T_wc[:3, :3] @ centre_cam + T_wc[:3, 3]
        # Pixel centres are integers, so the image spans -0.5 .. width - 0.5.
        edge = bool(
            np.any(corners < IMAGE_EDGE_PX - 0.5)
            or np.any(corners[:, 0] > frame.width - 0.5 - IMAGE_EDGE_PX)
            or np.any(corners[:, 1] > frame.height - 0.5 - IMAGE_EDGE_PX)
        )
        return MarkerDetection(
            marker_id=marker_id,
            corners_px=corners,
            centre_px=centre_px,
            T_camera_marker=T_cm,
            position_m=position,
            R_world_marker=T_wc[:3, :3] @ R_cm,
            size_m=self.marker_size_m,
            depth_refined=refined,
            reprojection_error_px=error,
            at_image_edge=edge,
        )


def _best_first(d: MarkerDetection) -> tuple[int, bool, float]:
    """Sort key: by id, then a whole detection before one at the image edge, larger first."""
    return (d.marker_id, d.at_image_edge, -d.side_px)


def _once_each(detections: list[MarkerDetection]) -> list[MarkerDetection]:
    """*detections* (sorted by id, best first) without a marker's repeated finds."""
    out: list[MarkerDetection] = []
    for d in detections:
        if not any(
            o.marker_id == d.marker_id
            and float(np.linalg.norm(o.centre_px - d.centre_px)) < SAME_MARKER_SHARE * min(o.side_px, d.side_px)
            for o in out
        ):
            out.append(d)
    return out


def quad_centre(corners: np.ndarray) -> np.ndarray:
    """Image of a square's centre: the crossing of the quad's diagonals, (2,) px."""
    p0, p1, p2, p3 = (np.asarray(c, dtype=np.float64) for c in corners)
    d1, d2 = p2 - p0, p3 - p1
    denom = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(denom) < 1e-9:
        return np.asarray(corners, dtype=np.float64).mean(axis=0)
    s = ((p1[0] - p0[0]) * d2[1] - (p1[1] - p0[1]) * d2[0]) / denom
    return p0 + s * d1


def _depth_plane(
    corners: np.ndarray, centre_px: np.ndarray, depth: np.ndarray, K: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """Plane (point (3,), unit normal (3,)) fitted to the camera-frame depth inside the marker."""
    inner = centre_px + DEPTH_SAMPLE_SCALE * (corners - centre_px)
    h, w = depth.shape
    x0, y0 = np.floor(inner.min(axis=0)).astype(int)
    x1, y1 = np.ceil(inner.max(axis=0)).astype(int)
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w - 1), min(y1, h - 1)
    if x1 <= x0 or y1 <= y0:
        return None
    mask = np.zeros((y1 - y0 + 1, x1 - x0 + 1), np.uint8)
    cv2.fillConvexPoly(mask, np.round(inner - [x0, y0]).astype(np.int32), 1)
    vs, us = np.nonzero(mask)
    z = depth[vs + y0, us + x0].astype(np.float64)
    good = np.isfinite(z) & (z > 0)
    if good.sum() < MIN_DEPTH_SAMPLES:
        return None
    us, vs, z = us[good] + x0, vs[good] + y0, z[good]
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    points = np.column_stack([(us - cx) / fx * z, (vs - cy) / fy * z, z])
    mean = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - mean, full_matrices=False)
    return mean, vt[2]


def _rays_on_plane(pixels: np.ndarray, K: np.ndarray, point: np.ndarray, normal: np.ndarray) -> np.ndarray | None:
    """Camera-frame points (N, 3) where the rays through *pixels* (N, 2) meet the plane."""
    u = (pixels[:, 0] - K[0, 2]) / K[0, 0]
    v = (pixels[:, 1] - K[1, 2]) / K[1, 1]
    rays = np.column_stack([u, v, np.ones(len(pixels))])
    along = rays @ normal
    if np.any(np.abs(along) < 1e-6):
        return None
    return rays * (float(normal @ point) / along)[:, None]


def _rotation_from_corners(corners_cam: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """R_camera_marker from the four corners (tl, tr, br, bl) in the camera frame."""
    tl, tr, br, bl = corners_cam
    x = (tr - tl) + (br - bl)
    y = (tl - bl) + (tr - br)
    if np.linalg.norm(x) < 1e-9 or np.linalg.norm(y) < 1e-9:
        return fallback
    x /= np.linalg.norm(x)
    y -= x * float(x @ y)
    y /= np.linalg.norm(y)
    return np.column_stack([x, y, np.cross(x, y)])


def detections_by_id(detections: Iterable[MarkerDetection]) -> dict[str, MarkerDetection]:
    """One detection per id (the largest in the image when an id appears twice)."""
    out: dict[str, MarkerDetection] = {}
    for d in detections:
        if d.key not in out or d.side_px > out[d.key].side_px:
            out[d.key] = d
    return out


def no_markers_message(frame: Frame, dictionary: str = MARKER_DICTIONARY) -> str:
    """The one line shown when a frame holds no marker."""
    return (
        f"no {dictionary} markers found in the {frame.width}x{frame.height} image from "
        f"{frame.camera}; check that the markers are in view, lit and of this dictionary"
    )


def annotate(rgb: np.ndarray, detections: Iterable[MarkerDetection], *, show_xyz: bool = True) -> np.ndarray:
    """A copy of *rgb* (H, W, 3) with each marker outlined and its id (and world x, y, z) drawn."""
    image = np.ascontiguousarray(rgb.copy())
    scale = max(0.45, image.shape[0] / 600.0)  # font scale 0.8 at 480 px high, growing with the image
    for d in detections:
        quad = np.round(d.corners_px).astype(np.int32)
        cv2.polylines(image, [quad], True, (0, 255, 0), 2, cv2.LINE_AA)
        cv2.circle(image, tuple(int(v) for v in np.round(quad[0])), 3, (255, 0, 0), -1)
        x, y = (int(v) for v in np.round(d.centre_px))
        label = f"id {d.marker_id}"
        label_w = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, scale, max(1, round(1.6 * scale)))[0][0]
        _text(image, label, (x - label_w // 2, y - int(d.side_px / 2) - 6), scale)
        if show_xyz:
            px, py, pz = d.position_m
            xyz = f"{px:.2f} {py:.2f} {pz:.2f}"
            small = 0.75 * scale  # readable where the page shows the 640 px image ~400 px wide
            xyz_w = cv2.getTextSize(xyz, cv2.FONT_HERSHEY_SIMPLEX, small, max(1, round(1.6 * small)))[0][0]
            _text(image, xyz, (x - xyz_w // 2, y + int(d.side_px / 2) + int(24 * small)), small)
    return image


def _text(image: np.ndarray, text: str, origin: tuple[int, int], scale: float) -> None:
    """*text* in yellow on a dark box, its line thickness growing with *scale*."""
    thickness = max(1, round(1.6 * scale))
    (w, h), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, thickness)
    x = min(max(0, origin[0]), max(0, image.shape[1] - w - 2))
    y = min(max(h + 2, origin[1]), image.shape[0] - base - 2)
    cv2.rectangle(image, (x - 2, y - h - 2), (x + w + 2, y + base), (0, 0, 0), -1)
    cv2.putText(image, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 0), thickness, cv2.LINE_AA)
