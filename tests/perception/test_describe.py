from __future__ import annotations

import numpy as np
import pytest

from leracs.perception.describe import SceneDescriber, describe
from leracs.perception.kinds import KIND_MODELS
from leracs.perception.sim_camera import SimCamera
from leracs.scene.entities import State
from leracs.scene.layout import ObjectKind
from tests.perception.poses import set_low_camera_state


def _check(world, camera: str = "top", remembered=()):
    frame = SimCamera(world, camera).frame()
    description = SceneDescriber().describe(frame, remembered=remembered)
    truth = world.ground_truth_environment()
    diff = truth.differences(description.environment, case_on_equals_inside=False)
    return description, diff


@pytest.mark.parametrize("setting", ["simple", "complex", "fuse_rack"])
def test_described_environment_equals_ground_truth(make_world, setting: str) -> None:
    for seed in (0, 2, 5):
        world = make_world(setting, seed)
        for view in ("top", "wrist"):
            if view == "wrist":
                set_low_camera_state(world)
            frame = SimCamera(world, view).frame()
            environment = describe(frame)
            truth = world.ground_truth_environment()
            assert environment.canonical() == truth.canonical(), (
                f"{setting} {seed} {view}: {truth.differences(environment, case_on_equals_inside=False)}"
            )


def test_marker_map_gives_position_yaw_kind_and_size(make_world) -> None:
    world = make_world("complex", 3)
    description, _ = _check(world)
    markers = description.marker_map()
    truth = world.ground_truth_markers()
    assert set(markers) == set(truth)
    for key, obj in markers.items():
        spec = world.layout.by_marker(int(key))
        assert obj.kind is spec.kind
        # Sizes are measured from the face the marker lies on (within a few mm).
        assert obj.size_m == pytest.approx(spec.size_m, abs=0.006)
        assert np.linalg.norm(obj.position_m - truth[key]) < 0.003
        if spec.kind is not ObjectKind.CASE:  # a case is square: its yaw is known modulo 90°
            assert abs(np.angle(np.exp(1j * (obj.yaw_rad - spec.yaw_rad)))) < 0.05


def _drop(world, name: str, xy: tuple[float, float], bottom_z_m: float) -> None:
    spec = world.layout.by_name(name)
    world.set_object_pose(spec, (xy[0], xy[1], bottom_z_m + spec.size_m[2] / 2 + 0.002))
    world.step(300)


def test_block_in_a_case_is_inside_it(make_world) -> None:
    world = make_world("simple", 0)
    case = world.layout.by_name("blue_case")
    # Beyond the marker as the top camera sees it, so the marker stays in view.
    _drop(world, "red_cube", (case.position_m[0] - 0.045, case.position_m[1] - 0.042), 0.006)
    description, diff = _check(world)
    assert diff == []
    red = next(o for o in description.objects if o.entity.name == "red_cube")
    assert red.state == State.inside(case.entity)


def test_stacked_and_covering_blocks_need_the_earlier_look(make_world) -> None:
    world = make_world("complex", 0)
    before, _ = _check(world)
    blue = world.layout.by_name("blue_cube")
    _drop(world, "red_cube", blue.position_m[:2], blue.size_m[2])
    alone, diff = _check(world)
    assert '<blue_cube(marker_id:"4")> is missing' in diff  # its marker is hidden
    assert alone.by_marker(4) is None
    _, diff = _check(world, remembered=before.objects)
    assert diff == []
    # A block dropped onto a case's marker hides the case; memory keeps it.
    case = world.layout.by_name("red_case")
    _drop(world, "red_cube", case.position_m[:2], 0.006)
    described, diff = _check(world, remembered=before.objects)
    assert diff == []
    kept = described.by_marker(2)
    assert kept is not None and not kept.seen


def test_moved_away_objects_are_forgotten(make_world) -> None:
    world = make_world("simple", 0)
    before, _ = _check(world)
    cube = world.layout.by_name("red_cube")
    world.set_object_pose(cube, (0.3, 1.5, 0.5))  # far out of view; its old place is bare table
    world.step(10)
    description, _ = _check(world, remembered=before.objects)
    assert description.by_marker(3) is None
    assert description.by_marker(4) is not None and description.by_marker(4).seen


def test_fuse_holders_open_and_closed_and_the_fuse_in_a_drawer(make_world) -> None:
    world = make_world("fuse_rack", 0)
    holder = world.layout.by_marker(0)
    world.set_drawer_opening(holder, 0.06)
    world.set_drawer_opening(world.layout.by_marker(4), 0.02)
    description, diff = _check(world)
    assert diff == []
    assert description.by_marker(0).state == State.parse("open()")
    assert description.by_marker(4).state == State.parse("closed()")
    assert description.by_marker(0).opening_m == pytest.approx(0.06, abs=0.004)
    slot = world.drawer_slot_position_m(holder)
    fuse = world.layout.by_name("dummy_fuse")
    world.set_object_pose(fuse, (slot[0], slot[1], slot[2] + fuse.size_m[2] / 2 + 0.001))
    world.step(200)
    description, diff = _check(world)
    assert diff == []
    assert str(description.by_marker(2).state) == 'inside_something(<fuse_holder(marker_id:"0")>)'


def test_fuse_on_the_rail(make_world) -> None:
    world = make_world("fuse_rack", 1)
    rail = world.layout.by_name("fuse_rail")
    _drop(world, "dummy_fuse", (rail.position_m[0], rail.position_m[1] + 0.12), 0.035)
    description, diff = _check(world)
    assert diff == []
    assert str(description.by_marker(2).state) == "on_something(<fuse_rail>)"


# Known regression (issue 15, open): without depth the colour step reads the cubes as yellow and masks shrink.
def test_rgb_only_frames_still_tell_cases_from_cubes(make_world) -> None:
    world = make_world("simple", 0)
    frame = SimCamera(world, "top", depth=False).frame()
    environment = describe(frame)
    assert environment.canonical() == world.ground_truth_environment().canonical()


def test_no_markers_gives_an_empty_environment() -> None:
    from tests.perception.synthetic import marker_frame

    description = SceneDescriber().describe(marker_frame([], width=160, height=120))
    assert description.objects == ()
    assert description.environment.objects == []
    assert [str(a) for a in description.environment.assets] == ["<table>", "<floor>"]


def test_kind_models_match_the_simulated_objects(make_world) -> None:
    """Marker heights that perception assumes are those the simulator builds."""
    for setting in ("complex", "fuse_rack"):
        world = make_world(setting, 0)
        poses = world.ground_truth_marker_poses()
        for spec in world.layout.objects:
            if spec.marker_id is None:
                continue
            model = KIND_MODELS[spec.kind]
            height = poses[str(spec.marker_id)][2, 3] - spec.position_m[2]
            assert height == pytest.approx(model.marker_height_m, abs=0.0015), spec.name
            assert model.size_m == spec.size_m


def test_a_block_resting_on_nothing_is_in_the_hand(make_world) -> None:
    world = make_world("simple", 0)
    world.model.opt.gravity[:] = 0.0
    cube = world.layout.by_name("blue_cube")
    world.set_object_pose(cube, (cube.position_m[0], cube.position_m[1], 0.15))
    description, _ = _check(world)
    held = description.by_marker(4)
    assert held is not None and held.state == State.held()
    assert held.kind is ObjectKind.CUBE


def test_fuse_holder_model_matches_the_simulated_drawer(make_world) -> None:
    """The compartment and handle perception assumes are where the simulator has them."""
    from leracs.perception.describe import _interior_footprint
    from leracs.perception.marker_segmenter import _extent

    world = make_world("fuse_rack", 2)
    world.set_drawer_opening(world.layout.by_marker(4), 0.05)
    description, _ = _check(world, "wrist")
    for marker in (0, 4):
        holder = world.layout.by_marker(marker)
        observed = description.by_marker(marker)
        slot = world.drawer_slot_position_m(holder)
        assert _interior_footprint(observed).contains_xy(slot, margin_m=0.0)
        handle = world.drawer_handle_position_m(holder)
        along = observed.footprint.local(np.asarray(handle)[:2])[0] + model_offset(observed)
        x0, x1, _, _ = _extent(observed)
        assert x0 <= along <= x1


def model_offset(observed) -> float:
    return KIND_MODELS[observed.kind].centre_from_marker_x_m
