from __future__ import annotations

import numpy as np
import pytest

from leracs.perception.metrics import (
    aggregate,
    ground_truth_masks,
    label_matches,
    mask_iou,
    mean_rates,
    score_image,
)
from leracs.perception.segmenter import Segment, box_of
from leracs.scene.entities import Entity

RED = Entity.parse('<red_cube(marker_id:"3")>')
BLUE = Entity.parse('<blue_case(marker_id:"1")>')


def _square(x0: int, y0: int, size: int, shape: tuple[int, int] = (40, 60)) -> np.ndarray:
    mask = np.zeros(shape, bool)
    mask[y0 : y0 + size, x0 : x0 + size] = True
    return mask


def _segment(label: str, mask: np.ndarray, score: float = 0.9) -> Segment:
    box = box_of(mask)
    assert box is not None
    return Segment(label=label, mask=mask, box_xyxy=box, score=score)


TRUTH = {RED: _square(5, 5, 10), BLUE: _square(30, 10, 20)}


def test_iou() -> None:
    assert mask_iou(_square(0, 0, 10), _square(0, 0, 10)) == 1.0
    assert mask_iou(_square(0, 0, 10), _square(5, 0, 10)) == pytest.approx(50 / 150)
    assert mask_iou(np.zeros((4, 4), bool), np.zeros((4, 4), bool)) == 0.0


def test_label_must_name_the_object_and_its_marker() -> None:
    assert label_matches('<red_cube(marker_id:"3")>', RED)
    assert label_matches("red cube", RED)  # no id given: the name decides
    assert not label_matches('<red_cube(marker_id:"4")>', RED)
    assert not label_matches("<red_case>", RED)
    assert not label_matches("???", RED)


def test_all_right_is_perfect() -> None:
    segments = [_segment(str(RED), TRUTH[RED]), _segment(str(BLUE), TRUTH[BLUE])]
    scores = score_image(segments, TRUTH)
    assert (scores.true_positives, scores.false_positives, scores.false_negatives) == (2, 0, 0)
    assert scores.f1 == 1.0


def test_wrong_label_low_overlap_and_duplicates_count_against() -> None:
    segments = [
        _segment("<blue_cube(marker_id:\"3\")>", TRUTH[RED]),  # right mask, wrong name
        _segment(str(BLUE), _square(40, 20, 20)),  # right name, IoU < 0.5
        _segment(str(BLUE), TRUTH[BLUE], score=0.95),  # right
        _segment(str(BLUE), TRUTH[BLUE], score=0.5),  # duplicate of a matched object
    ]
    scores = score_image(segments, TRUTH)
    assert (scores.true_positives, scores.false_positives, scores.false_negatives) == (1, 3, 1)
    assert scores.precision == pytest.approx(0.25)
    assert scores.recall == pytest.approx(0.5)
    assert scores.f1 == pytest.approx(2 * 0.25 * 0.5 / 0.75)
    assert [m.correct for m in scores.matches] == [True, False, False, False]


def test_nothing_found_and_nothing_there() -> None:
    assert score_image([], TRUTH).recall == 0.0
    assert score_image([], TRUTH).f1 == 0.0
    empty = score_image([], {})
    assert (empty.precision, empty.recall) == (1.0, 1.0)


def test_pooled_and_mean_rates() -> None:
    good = score_image([_segment(str(RED), TRUTH[RED]), _segment(str(BLUE), TRUTH[BLUE])], TRUTH)
    bad = score_image([_segment("<blue_cube>", TRUTH[RED])], TRUTH)
    pooled = aggregate([good, bad])
    assert (pooled.true_positives, pooled.false_positives, pooled.false_negatives) == (2, 1, 2)
    assert mean_rates([good, bad])["precision"] == pytest.approx(0.5)
    assert pooled.summary()["f1"] == pytest.approx(pooled.f1)


def test_ground_truth_masks_drop_barely_visible_objects() -> None:
    segmentation = np.full((40, 60), -1, np.int32)
    segmentation[TRUTH[RED]] = 0
    segmentation[0, 0:5] = 1
    masks = ground_truth_masks(segmentation, {0: RED, 1: BLUE})
    assert list(masks) == [RED]
