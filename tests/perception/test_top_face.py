"""The top face in the marker's own plane: metric extents from colour and edges at any
camera height, and the kind they tell without depth."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from leracs.perception.camera import Frame, project
from leracs.perception.catalogue import packaged_catalogue
from leracs.perception.kind_fit import Support, fit_top_face
from leracs.perception.markers import MarkerDetector
from leracs.perception.observed import TABLE, Footprint
from leracs.perception.top_face import measure_top_face
from leracs.scene.layout import ObjectKind
from tests.perception.synthetic import look_down_camera, marker_frame

TABLE_WHITE = (236, 236, 232)
PAINT = (200, 30, 25)


def _box_photo(camera_height_m: float, size_m: tuple[float, float, float], marker_offset_m: float = 0.0) -> Frame:
    """A red box (x, y, z size) on a white table seen from straight above, a side face
    showing (the box is off the optical axis), its marker *marker_offset_m* along x from
    the top face's centre; no depth."""
    centre = np.array([0.62, 0.12])
    sx, sy, sz = size_m
    marker = (float(centre[0] + marker_offset_m), float(centre[1]), sz)
    frame = marker_frame(
        [(3, marker, 0.0)],
        T_world_camera=look_down_camera((0.5, 0.0, camera_height_m)),
        width=960,
        height=720,
        with_depth=False,
        background=TABLE_WHITE,
    )
    plate = np.any(frame.rgb != TABLE_WHITE, axis=-1)
    corners = [(centre[0] + dx * sx / 2, centre[1] + dy * sy / 2) for dx, dy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    top = project(np.array([[x, y, sz] for x, y in corners]), frame.K, frame.T_world_camera)
    bottom = project(np.array([[x, y, 0.0] for x, y in corners]), frame.K, frame.T_world_camera)
    layer = frame.rgb.copy()
    hull = cv2.convexHull(np.round(np.vstack([top, bottom])).astype(np.int32))
    cv2.fillConvexPoly(layer, hull, tuple(int(0.55 * c) for c in PAINT))  # shaded side faces
    cv2.fillConvexPoly(layer, np.round(top).astype(np.int32), PAINT)
    rgb = np.where(plate[..., None], frame.rgb, layer)
    return Frame(rgb=np.ascontiguousarray(rgb), K=frame.K, T_world_camera=frame.T_world_camera, camera="photo")


@pytest.mark.parametrize("camera_height_m", [0.55, 0.9])
def test_top_face_extent_is_metric_at_any_height_without_the_side_face(camera_height_m: float) -> None:
    frame = _box_photo(camera_height_m, (0.06, 0.12, 0.06), marker_offset_m=0.02)
    (d,) = MarkerDetector().detect(frame)
    face = measure_top_face(frame, frame.rgb, d)
    assert face is not None
    # The top face is 6 x 12 cm; the shaded side face and the table are left out.
    assert face.extent_m[0] == pytest.approx(0.06, abs=0.005)
    assert face.extent_m[1] == pytest.approx(0.12, abs=0.005)
    assert face.centre_offset_m[0] == pytest.approx(-0.02, abs=0.004)
    assert face.silhouette.sum() > face.top.sum()


def test_an_achromatic_face_is_not_measured() -> None:
    frame = marker_frame(
        [(3, (0.5, 0.05, 0.045), 0.0)], width=640, height=480, with_depth=False, background=TABLE_WHITE
    )
    (d,) = MarkerDetector().detect(frame)
    assert measure_top_face(frame, frame.rgb, d) is None


def _kind(short_m: float, long_m: float, z_m: float) -> ObjectKind:
    table = Support(TABLE, 0.0, False, Footprint((0.0, 0.0), 0.0, (1e3, 1e3, 0.0), 0.0))
    entries = [e for e in packaged_catalogue().kinds if "red" in e.colours]
    return min((fit_top_face(e, table, z_m, short_m, long_m) for e in entries), key=lambda f: f.score).entry.kind


def test_kind_from_the_top_face_in_marker_units() -> None:
    # The thesis's real objects are about 1.5 times the catalogue's: the aspect tells a
    # rectangle lying on its side, the size a case, the height a cube from a standing
    # rectangle (whose top is as square as a cube's).
    assert _kind(0.07, 0.16, 0.09) is ObjectKind.RECTANGLE
    assert _kind(0.07, 0.16, 0.14) is ObjectKind.RECTANGLE
    assert _kind(0.07, 0.081, 0.068) is ObjectKind.CUBE
    assert _kind(0.15, 0.18, 0.01) is ObjectKind.CASE
    assert _kind(0.15, 0.18, -0.01) is ObjectKind.CASE
    assert _kind(0.048, 0.048, 0.097) is ObjectKind.RECTANGLE
    assert _kind(0.047, 0.047, 0.048) is ObjectKind.CUBE
