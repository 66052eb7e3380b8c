from __future__ import annotations

import numpy as np
import pytest

from leracs.perception.errors import PerceptionError
from leracs.perception.markers import (
    MarkerDetector,
    annotate,
    detections_by_id,
    get_dictionary,
    no_markers_message,
    quad_centre,
)
from leracs.perception.sim_camera import SimCamera
from tests.perception.poses import set_low_camera_state
from tests.perception.synthetic import look_down_camera, marker_frame

MARKERS = [(3, (0.45, 0.10, 0.0455), 0.3), (1, (0.55, -0.12, 0.0065), -0.2), (5, (0.50, 0.0, 0.0905), 1.0)]


@pytest.mark.parametrize("tilt", [0.0, 0.35])
def test_depth_refined_positions_are_within_a_millimetre(tilt: float) -> None:
    T = look_down_camera((0.35, 0.0, 0.6), tilt_rad=tilt)
    frame = marker_frame(MARKERS, T_world_camera=T)
    found = {d.marker_id: d for d in MarkerDetector().detect(frame)}
    assert sorted(found) == [1, 3, 5]
    for marker_id, centre, yaw in MARKERS:
        d = found[marker_id]
        assert d.depth_refined
        assert np.linalg.norm(d.position_m - centre) < 2e-3  # 1 px is about 1 mm here
        assert abs(np.angle(np.exp(1j * (d.yaw_rad - yaw)))) < 0.05
        assert d.normal_world[2] > 0.99


def test_pose_without_depth_is_coarser_but_close() -> None:
    frame = marker_frame(MARKERS, with_depth=False)
    found = MarkerDetector().detect(frame)
    assert [d.marker_id for d in found] == [1, 3, 5]
    for d in found:
        centre = next(m[1] for m in MARKERS if m[0] == d.marker_id)
        assert not d.depth_refined
        assert np.linalg.norm(d.position_m - centre) < 0.05
        assert d.reprojection_error_px < 1.0


def test_refinement_can_be_switched_off() -> None:
    frame = marker_frame(MARKERS)
    assert not any(d.depth_refined for d in MarkerDetector(refine_with_depth=False).detect(frame))


def test_dictionary_and_marker_size_are_configurable() -> None:
    frame = marker_frame(MARKERS)
    # The thesis's DICT_5X5 markers are not in a 4x4 image.
    assert MarkerDetector("DICT_5X5_100").detect(frame) == []
    # A detector told the marker is twice as big scales the PnP distance, depth does not.
    big = MarkerDetector(marker_size_m=0.06, refine_with_depth=False).detect(frame)
    small = MarkerDetector(refine_with_depth=False).detect(frame)
    assert big[0].T_camera_marker[2, 3] == pytest.approx(2 * small[0].T_camera_marker[2, 3], rel=1e-6)
    with pytest.raises(PerceptionError, match="DICT_4X4_50"):
        get_dictionary("DICT_9X9_1")
    with pytest.raises(PerceptionError, match="positive"):
        MarkerDetector(marker_size_m=0.0)


def test_no_markers_is_an_empty_list_with_a_clear_message() -> None:
    frame = marker_frame([], width=160, height=120)
    assert MarkerDetector().detect(frame) == []
    message = no_markers_message(frame)
    assert "no DICT_4X4_50 markers" in message and "160x120" in message


def test_annotated_image_draws_on_a_copy() -> None:
    frame = marker_frame(MARKERS)
    found = MarkerDetector().detect(frame)
    image = annotate(frame.rgb, found)
    assert image.shape == frame.rgb.shape and image.dtype == np.uint8
    assert (image != frame.rgb).any(axis=2).sum() > 500
    assert (annotate(frame.rgb, []) == frame.rgb).all()
    assert set(detections_by_id(found)) == {"1", "3", "5"}


def test_quad_centre_is_the_crossing_of_the_diagonals() -> None:
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    np.testing.assert_allclose(quad_centre(square), [1.0, 1.0])
    trapezoid = np.array([[0.0, 0.0], [4.0, 0.0], [3.0, 2.0], [1.0, 2.0]])
    np.testing.assert_allclose(quad_centre(trapezoid), [2.0, 4.0 / 3.0])


@pytest.mark.parametrize("setting,seeds", [("simple", (0, 7)), ("complex", (0, 11)), ("fuse_rack", (3,))])
def test_every_simulated_marker_is_found_within_millimetres(make_world, setting: str, seeds: tuple[int, ...]) -> None:
    detector = MarkerDetector()
    errors = []
    for seed in seeds:
        world = make_world(setting, seed)
        truth = world.ground_truth_markers()
        for view in ("top", "wrist"):
            if view == "wrist":
                set_low_camera_state(world)
            found = {d.key: d for d in detector.detect(SimCamera(world, view).frame())}
            assert set(found) == set(truth), f"{setting} seed {seed} {view}"
            errors += [np.linalg.norm(found[k].position_m - truth[k]) for k in truth]
    assert float(np.median(errors)) < 0.002
    assert max(errors) < 0.005


@pytest.mark.parametrize("seed", [302819, 978629])
def test_small_markers_found_by_several_thresholds_are_kept_once(make_world, seed: int) -> None:
    """Regression: marker 0 on the green rectangle vanished from these top-camera frames
    (its finds at several threshold windows counted as "too close" to one another)."""
    world = make_world("complex", seed)
    found = MarkerDetector().detect(SimCamera(world, "top").frame())
    keys = [d.key for d in found]
    assert sorted(keys) == sorted(world.ground_truth_markers())
    assert len(keys) == len(set(keys))
    truth = world.ground_truth_markers()
    assert max(np.linalg.norm(d.position_m - truth[d.key]) for d in found) < 0.003


def test_a_marker_touching_the_image_edge_is_read_and_flagged() -> None:
    from tests.perception.synthetic import crop

    frame = marker_frame(MARKERS)
    whole = {d.marker_id: d for d in MarkerDetector().detect(frame)}
    assert not any(d.at_image_edge for d in whole.values())
    # Cut the image at the left corners of marker 5's black square, and a bit into it.
    for cut_px in (0, 2):
        x0 = int(np.floor(whole[5].corners_px[:, 0].min())) + cut_px
        found = {d.marker_id: d for d in MarkerDetector().detect(crop(frame, x0, 0, frame.width, frame.height))}
        assert 5 in found, f"cut by {cut_px} px"
        assert found[5].at_image_edge
        assert np.linalg.norm(found[5].position_m - whole[5].position_m) < 0.004
        assert not found[1].at_image_edge


def test_wrist_marker_at_the_edge_of_the_low_camera_state_is_read(make_world) -> None:
    """Regression: marker 0 of complex seed 4356 lies along the edge of the wrist image
    taken from the session's low camera state."""
    from leracs.session.rig import RigConfig
    from leracs.session.sim_rig import SimRig

    world = make_world("complex", 4356)
    frame = SimRig(world, RigConfig("complex", 4356, "wrist")).frame()
    found = {d.key: d for d in MarkerDetector().detect(frame)}
    assert set(found) == set(world.ground_truth_markers())
    assert np.linalg.norm(found["0"].position_m - world.ground_truth_markers()["0"]) < 0.005
