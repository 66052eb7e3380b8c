"""Markers under marks drawn in colour over an image (outlines, id digits, labels)."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.describe import SceneDescriber
from leracs.perception.drawn_marks import CHROMA_THRESHOLDS, achromatic_fills
from leracs.perception.markers import MarkerDetector, detector_parameters, get_dictionary
from leracs.scene.layout import MARKER_DICTIONARY
from tests.perception.synthetic import marker_frame

DARK_GREEN = (0, 110, 0)
BLUE = (0, 0, 255)


def _drawn_over(frame: Frame, marker_id: int | None = None) -> Frame:
    """*frame* with a thick green stroke across the plate's quiet zone and black border
    (as a drawn id digit) and a blue label over its bits, on marker *marker_id* (default:
    the first read)."""
    found = MarkerDetector(refine_with_depth=False).detect(frame)
    d = next(d for d in found if marker_id in (None, d.marker_id))
    rgb = frame.rgb.copy()
    tl, tr, br, _ = d.corners_px
    side = d.side_px
    outside = tr + (tr - br) * 0.35 + (tr - tl) * 0.2
    inside = tr + (br - tr) * 0.3 - (tr - tl) * 0.15
    cv2.line(rgb, tuple(int(v) for v in outside), tuple(int(v) for v in inside), DARK_GREEN, max(3, int(side / 7)))
    cx, cy = (int(v) for v in d.centre_px)
    cv2.putText(rgb, "id=7", (cx - int(side / 4), cy), cv2.FONT_HERSHEY_SIMPLEX, side / 160, BLUE, 1, cv2.LINE_AA)
    return Frame(rgb=rgb, K=frame.K, T_world_camera=frame.T_world_camera, depth=None, camera=frame.camera)


def _plain_ids(rgb: np.ndarray) -> list[int]:
    detector = cv2.aruco.ArucoDetector(get_dictionary(MARKER_DICTIONARY), detector_parameters())
    _, ids, _ = detector.detectMarkers(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))
    return [] if ids is None else ids.ravel().tolist()


def test_a_marker_under_a_drawn_digit_and_label_is_read() -> None:
    clean = marker_frame([(7, (0.5, 0.0, 0.05), 0.3)], with_depth=False, background=(200, 40, 40))
    drawn = _drawn_over(clean)
    assert _plain_ids(drawn.rgb) == []  # the drawing hides it from the grey image
    (d,) = MarkerDetector(refine_with_depth=False).detect(drawn)
    (c,) = MarkerDetector(refine_with_depth=False).detect(clean)
    assert d.marker_id == 7
    # The corner under the stroke is found from the filled image: within a tenth of a side.
    assert np.abs(d.corners_px - c.corners_px).max() < 0.1 * c.side_px


def test_filling_whitens_a_stroke_on_the_quiet_zone_and_keeps_grey_pixels() -> None:
    rgb = np.full((60, 60, 3), 235, np.uint8)
    rgb[:, 40:] = 20  # a black border
    rgb[25:35, 10:50] = DARK_GREEN  # a stroke across quiet zone and border
    fills = achromatic_fills(rgb)
    assert len(fills) == len(CHROMA_THRESHOLDS)
    for filled in fills:
        assert filled[30, 15] > 200  # the stroke on the quiet zone is quiet zone again
        assert filled[30, 55] < 60  # ... and on the border, border
        assert filled[5, 5] == 235 and filled[5, 55] == 20  # untouched grey pixels


def _one_of_two_drawn_over() -> Frame:
    """Markers 3 and 7 on a red table, 7 under a drawn digit and label."""
    clean = marker_frame(
        [(3, (0.45, -0.07, 0.05), 0.0), (7, (0.55, 0.07, 0.05), 0.3)], with_depth=False, background=(200, 40, 40)
    )
    assert sorted(d.marker_id for d in MarkerDetector(refine_with_depth=False).detect(clean)) == [3, 7]
    return _drawn_over(clean, 7)


def test_the_drawn_marks_passes_are_skipped_when_every_expected_marker_is_read() -> None:
    drawn = _one_of_two_drawn_over()
    assert _plain_ids(drawn.rgb) == [3]
    detector = MarkerDetector(refine_with_depth=False)
    # Only 3 expected, and the plain passes read it: marker 7 (only a fill reads it) stays unread.
    assert [d.marker_id for d in detector.detect(drawn, expected={3})] == [3]


def test_the_drawn_marks_passes_run_when_an_expected_marker_is_missing_or_none_is_expected() -> None:
    drawn = _one_of_two_drawn_over()
    detector = MarkerDetector(refine_with_depth=False)
    assert [d.marker_id for d in detector.detect(drawn, expected={3, 7})] == [3, 7]
    assert [d.marker_id for d in detector.detect(drawn, expected={3, 5})] == [3, 7]
    assert [d.marker_id for d in detector.detect(drawn)] == [3, 7]  # a first look


def test_a_describer_reads_drawn_marks_where_a_marker_read_before_is_in_sight_but_unread() -> None:
    drawn = _one_of_two_drawn_over()
    describer = SceneDescriber(MarkerDetector(refine_with_depth=False))
    first = describer.describe(drawn)  # a first look runs every pass
    assert [d.marker_id for d in first.detections] == [3, 7]
    # Marker 7 read last time and its plate's place in view: its drawing is looked under.
    again = describer.describe(drawn, remembered=first.objects)
    assert [d.marker_id for d in again.detections] == [3, 7]
    # Only 3 read last time, and read again: no pass for drawn marks.
    only_three = [o for o in first.objects if o.marker_id == "3"]
    assert [d.marker_id for d in describer.describe(drawn, remembered=only_three).detections] == [3]
    # 7 read last time but now out of every frame's view: nothing to look under.
    moved = [replace(o, position_m=np.array([2.0, 2.0, 0.05])) if o.marker_id == "7" else o for o in first.objects]
    assert [d.marker_id for d in describer.describe(drawn, remembered=moved).detections] == [3]
