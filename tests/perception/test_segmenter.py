from __future__ import annotations

import numpy as np
import pytest

from leracs.perception.describe import SceneDescriber
from leracs.perception.errors import SegmenterError
from leracs.perception.marker_segmenter import MarkerSegmenter
from leracs.perception.metrics import aggregate, ground_truth_masks, score_image
from leracs.perception.pipeline import perceive, world_entities
from leracs.perception.segmenter import label_entity, label_text, make_segmenter, overlay
from leracs.perception.sim_camera import SimCamera
from tests.perception.poses import set_low_camera_state


def test_labels_in_thesis_notation_or_words() -> None:
    assert label_text('<red_cube(marker_id:"3")>') == "red cube"
    assert str(label_entity("red cube")) == "<red_cube>"
    assert label_entity("") is None


@pytest.mark.parametrize("setting", ["simple", "complex", "fuse_rack"])
def test_grounded_labels_match_the_simulator(make_world, setting: str) -> None:
    scores = []
    for seed in (1, 4):
        world = make_world(setting, seed)
        for view in ("top", "wrist"):
            if view == "wrist":
                set_low_camera_state(world)
            camera = SimCamera(world, view)
            result = perceive(camera.frame())
            truth = ground_truth_masks(camera.segmentation(), world_entities(world))
            scores.append(score_image(result.segments, truth))
            for seg in result.segments:
                assert seg.mask.shape == (480, 640) and seg.mask.dtype == bool
                x0, y0, x1, y1 = seg.box_xyxy
                assert seg.mask[y0 : y1 + 1, x0 : x1 + 1].sum() == seg.mask.sum()
                assert 0.0 < seg.score <= 1.0
    assert aggregate(scores).f1 >= 0.95


def test_wrong_labels_are_grounded_with_low_scores_and_count_as_errors(make_world) -> None:
    world = make_world("simple", 0)
    camera = SimCamera(world, "top")
    frame = camera.frame()
    description = SceneDescriber().describe(frame)
    labels = [
        '<red_cube(marker_id:"3")>',
        '<red_case(marker_id:"3")>',  # the cube/case confusion the thesis saw
        "blue cube",
        "<purple_thing>",
    ]
    segments = MarkerSegmenter().segment(frame, labels, description)
    by_label = {s.label: s for s in segments}
    assert "<purple_thing>" not in by_label
    assert by_label['<red_cube(marker_id:"3")>'].score > 0.95
    assert by_label['<red_case(marker_id:"3")>'].score < by_label['<red_cube(marker_id:"3")>'].score
    truth = ground_truth_masks(camera.segmentation(), world_entities(world))
    scores = score_image(segments, truth)
    assert scores.true_positives == 2  # the red cube and the blue cube ("blue cube" has no id)
    assert scores.false_positives == 1


# Known regression (issue 15, open): without depth the colour step reads the cubes as yellow and masks shrink.
def test_rgb_only_segmentation_still_overlaps(make_world) -> None:
    world = make_world("complex", 0)
    camera = SimCamera(world, "top", depth=False)
    result = perceive(camera.frame())
    truth = ground_truth_masks(camera.segmentation(), world_entities(world))
    scores = score_image(result.segments, truth)
    # Heights from the marker pose alone are too coarse to tell a rectangle from a cube,
    # but every object is found and its mask overlaps the true one.
    assert len(scores.matches) == len(truth)
    assert min(m.iou for m in scores.matches) >= 0.5


def test_overlay_tints_masks_and_keeps_the_rest(make_world) -> None:
    world = make_world("simple", 0)
    result = perceive(SimCamera(world, "top", width=320, height=240).frame())
    image = overlay(result.frame.rgb, result.segments)
    union = np.logical_or.reduce([s.mask for s in result.segments])
    changed = (image != result.frame.rgb).any(axis=2)
    assert changed[union].mean() > 0.9
    # Only boxes and text outside the masks: four labelled objects' boxes and labels are
    # ~3,400 of the 68,700 pixels outside the masks in a 320x240 image (5.0%).
    assert changed[~union].mean() < 0.07


def test_unknown_segmenter_names_the_choices() -> None:
    with pytest.raises(SegmenterError, match="marker, transformers"):
        make_segmenter("grounded_sam")
    assert make_segmenter("marker").name == "marker"
