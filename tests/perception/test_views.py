"""Remembered objects whose markers no frame can show, and several views described together."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from leracs.perception.camera import Frame
from leracs.perception.describe import SceneDescriber, SceneDescription
from leracs.perception.errors import PerceptionError
from leracs.perception.markers import MarkerDetector
from leracs.perception.sim_camera import SimCamera
from leracs.sim import World
from tests.perception.poses import set_low_camera_state
from tests.perception.synthetic import crop

MakeWorld = Callable[..., World]

#: How far from a case's marker the robot sets a block down (m, along the case's x).
CASE_SLOT_M = 0.036


def _differences(world: World, description: SceneDescription) -> list[str]:
    return world.ground_truth_environment().differences(description.environment, case_on_equals_inside=False)


def _into_case_slot(world: World, block: str, case_marker: int, seen: SceneDescription) -> None:
    """Set *block* down in the case where the robot puts the first block: beside the marker."""
    case = seen.by_marker(case_marker)
    assert case is not None
    spec = world.layout.by_name(block)
    along = np.array([math.cos(case.yaw_rad), math.sin(case.yaw_rad)])
    x, y = case.position_m[:2] - CASE_SLOT_M * along
    half = 0.5 * case.yaw_rad
    world.set_object_pose(
        spec, (x, y, case.footprint.bottom_z_m + 0.006 + spec.size_m[2] / 2 + 0.002),
        (math.cos(half), 0.0, 0.0, math.sin(half)),
    )
    world.step(300)


def _cut_through(frame: Frame, marker_id: int) -> Frame:
    """*frame* cropped on the right so that the image edge runs through the middle of the marker."""
    found = {d.marker_id: d for d in MarkerDetector().detect(frame)}
    return _cut_at(frame, float(found[marker_id].centre_px[0]))


def _cut_at(frame: Frame, x_px: float) -> Frame:
    """The part of *frame* left of column *x_px*."""
    return crop(frame, 0, 0, int(np.floor(x_px + 0.5)), frame.height)


@pytest.mark.parametrize("view", ["top", "wrist"])
def test_a_block_over_an_edge_of_a_case_marker_keeps_the_case(make_world: MakeWorld, view: str) -> None:
    """Regression: a block set down in a case hides an edge of the case's marker (not its
    centre); ArUco no longer reads it, and the case used to be dropped as missing."""
    world = make_world("complex", 1)
    if view == "wrist":
        set_low_camera_state(world)
    describer = SceneDescriber()
    before = describer.describe(SimCamera(world, view).frame())
    _into_case_slot(world, "blue_cube", 1, before)
    if view == "wrist":
        set_low_camera_state(world)
    frame = SimCamera(world, view).frame()
    after = describer.describe(frame, remembered=before.objects)
    assert "1" not in {d.key for d in after.detections}, "the case's marker should be hidden here"
    case = after.by_marker(1)
    assert case is not None and not case.seen
    assert _differences(world, after) == []
    block = after.by_marker(4)
    assert block is not None and str(block.state) == 'inside_something(<blue_case(marker_id:"1")>)'
    # Without the earlier look the case is not known.
    assert describer.describe(frame).by_marker(1) is None


def test_a_marker_cut_by_the_image_edge_stays_remembered(make_world: MakeWorld) -> None:
    """Regression: an object whose marker the image edge cuts was dropped, not kept."""
    world = make_world("complex", 2)
    describer = SceneDescriber()
    frame = SimCamera(world, "top").frame()
    before = describer.describe(frame)
    cut = _cut_through(frame, 3)
    alone = describer.describe(cut)
    assert alone.by_marker(3) is None
    kept = describer.describe(cut, remembered=before.objects).by_marker(3)
    earlier = before.by_marker(3)
    assert kept is not None and earlier is not None and not kept.seen
    assert kept.state == earlier.state


def test_a_remembered_object_is_forgotten_when_its_plate_shows_bare() -> None:
    """The plate is wholly in view, nothing covers it and the marker is gone: forgotten."""
    from tests.perception.synthetic import marker_frame

    markers = [(3, (0.45, 0.10, 0.0455), 0.3), (1, (0.55, -0.12, 0.0065), -0.2)]
    describer = SceneDescriber()
    before = describer.describe(marker_frame(markers))
    assert before.by_marker(3) is not None
    after = describer.describe(marker_frame(markers[1:]), remembered=before.objects)
    assert after.by_marker(3) is None
    case = after.by_marker(1)
    assert case is not None and case.seen


def test_views_are_described_together(make_world: MakeWorld) -> None:
    """A marker cut in one view is read from the other; every object is found once."""
    world = make_world("complex", 0)
    top = SimCamera(world, "top").frame()
    set_low_camera_state(world)
    wrist = SimCamera(world, "wrist").frame()
    cut = _cut_through(top, 4)
    describer = SceneDescriber()
    assert describer.describe(cut).by_marker(4) is None
    fused = describer.describe_views([cut, wrist])
    assert _differences(world, fused) == []
    cube = fused.by_marker(4)
    assert cube is not None and cube.seen and cube.camera == "wrist"
    assert {d.key for d in fused.detections} == {d.key for d in MarkerDetector().detect(cut)}
    assert len(fused.more_detections) == 1
    assert fused.seen_ids == sorted(world.ground_truth_markers(), key=int)
    truth = world.ground_truth_markers()
    for key, o in fused.marker_map().items():
        assert np.linalg.norm(o.position_m - truth[key]) < 0.004


def test_a_view_that_shows_the_place_bare_outvotes_one_that_cannot_see_it(make_world: MakeWorld) -> None:
    world = make_world("complex", 0)
    describer = SceneDescriber()
    top = SimCamera(world, "top").frame()
    before = describer.describe(top)
    cube = world.layout.by_name("red_cube")
    world.set_object_pose(cube, (0.3, 1.5, 0.5))  # far away: its old place is bare table
    world.step(10)
    top = SimCamera(world, "top").frame()
    # Cut where the cube's marker was: this view cannot tell whether it is still there.
    old = next(d for d in before.detections if d.marker_id == 3)
    cut = _cut_at(top, float(old.centre_px[0]))
    assert describer.describe(cut, remembered=before.objects).by_marker(3) is not None
    set_low_camera_state(world)
    wrist = SimCamera(world, "wrist").frame()
    fused = describer.describe_views([cut, wrist], remembered=before.objects)
    assert fused.by_marker(3) is None
    assert set(fused.marker_map()) == set(world.ground_truth_markers()) - {"3"}


def test_describe_views_needs_one_detection_list_per_frame(make_world: MakeWorld) -> None:
    world = make_world("simple", 0)
    frame = SimCamera(world, "top", width=160, height=120).frame()
    describer = SceneDescriber()
    with pytest.raises(PerceptionError, match="one per frame"):
        describer.describe_views([frame, frame], [[]])
    with pytest.raises(PerceptionError, match="at least one frame"):
        describer.describe_views([])
