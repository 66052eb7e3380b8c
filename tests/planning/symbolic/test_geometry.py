"""Geometry: marker maps from layouts, predicted positions, push paths, "middle"."""

from __future__ import annotations

import numpy as np
import pytest

from leracs.planning import forward
from leracs.planning.forward import footprint_of, markers_from_layout, predict
from leracs.planning.symbolic import geometry
from leracs.planning.symbolic.geometry import PushSpace, middle_of, plan_push
from leracs.planning.symbolic.synthetic import synthetic_layout
from leracs.robot.calls import Call
from leracs.robot.markers import MarkerInfo
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind
from leracs.scene.settings import make_layout

CUBE = DEFAULT_SIZE_M[ObjectKind.CUBE]
CASE = DEFAULT_SIZE_M[ObjectKind.CASE]


def cube(marker: str, x: float, y: float) -> MarkerInfo:
    return MarkerInfo(marker, np.array([x, y, CUBE[2]]), 0.0, ObjectKind.CUBE, CUBE)


def case(marker: str, x: float, y: float) -> MarkerInfo:
    return MarkerInfo(marker, np.array([x, y, 0.006]), 0.0, ObjectKind.CASE, CASE)


def test_markers_from_layout_put_object_markers_on_top_and_case_markers_on_the_floor() -> None:
    layout = make_layout("simple", 3)
    markers = markers_from_layout(layout)
    assert sorted(markers) == ["1", "2", "3", "4"]
    for spec in layout.objects:
        info = markers[str(spec.marker_id)]
        assert np.allclose(info.position_m[:2], spec.position_m[:2])
        assert info.kind is spec.kind and info.yaw_rad == spec.yaw_rad
        assert info.position_m[2] == pytest.approx(0.006 if spec.kind is ObjectKind.CASE else spec.size_m[2])


def test_a_free_push_goes_straight_and_lands_within_half_a_step() -> None:
    red = cube("3", 0.45, 0.20)
    path = plan_push(red, red.position_m, np.array([0.462, 0.01]), [])
    assert path is not None
    assert path.directions == ("right",) * 4
    assert path.residual_m <= 0.025 + 1e-9


def test_a_push_goes_around_an_obstacle_and_keeps_clear_of_it() -> None:
    red, blue = cube("3", 0.45, 0.20), cube("4", 0.45, 0.05)
    obstacles = [footprint_of(blue)]
    path = plan_push(red, red.position_m, np.array([0.45, -0.10]), obstacles)
    assert path is not None
    assert set(path.directions) > {"right"}
    xy = red.position_m[:2].copy()
    for direction in path.directions:
        xy = xy + geometry.PUSH_STEP_M * geometry.DIRECTION_VECTORS[direction]
        assert obstacles[0].distance_m(xy) > forward.footprint_radius_m(red)
    assert np.allclose(xy, [0.45, -0.10], atol=0.025)


def test_no_push_path_into_a_walled_spot_or_off_the_table() -> None:
    red = cube("3", 0.45, 0.0)
    walls = [
        footprint_of(case(str(k), 0.45 + dx, dy))
        for k, (dx, dy) in enumerate([(0.17, 0), (-0.17, 0), (0, 0.17), (0, -0.17)])
    ]
    assert plan_push(red, red.position_m, np.array([0.45, 0.40]), walls) is None
    assert plan_push(red, red.position_m, np.array([0.90, 0.0]), []) is None
    assert PushSpace(red, red.position_m, []).walk(["left", "left"])
    assert not PushSpace(red, red.position_m, walls).walk(["left", "left"])


def test_predict_follows_place_push_and_hand_over() -> None:
    markers = {"2": case("2", 0.60, 0.17), "3": cube("3", 0.40, 0.20), "4": cube("4", 0.40, -0.20)}
    calls = [
        Call("pick", ("3",)),
        Call("place", ("2",)),
        Call("pick", ("4",)),
        Call("place", ("2",)),
    ]
    world = predict(calls, markers)
    a, b = world.markers["3"].position_m, world.markers["4"].position_m
    # The primitive's two slots: the first object 3.6 cm back along the case's x, the second in front.
    assert np.allclose(a[:2], [0.564, 0.17]) and a[2] == pytest.approx(0.006 + CUBE[2])
    assert np.allclose(b[:2], [0.636, 0.17])
    assert world.support == {"2": None, "3": "2", "4": "2"}
    pushed = predict([Call("push", ("3", ("left", "left", "forward")))], markers)
    assert np.allclose(pushed.markers["3"].position_m[:2], [0.45, 0.30])
    handed = predict([Call("pick", ("4",)), Call("hand_over")], markers)
    assert handed.handed == "4" and not handed.on_table("4")


def test_middle_of_a_row() -> None:
    row = {str(k): cube(str(k), 0.5, y) for k, y in enumerate([0.2, 0.0, -0.2])}
    assert middle_of(["0", "1", "2"], row) == "1"
    assert middle_of(["0", "1"], row) == "1"  # the one nearer the table's centre line
    twins = {"0": cube("0", 0.5, 0.1), "1": cube("1", 0.5, -0.1)}
    assert middle_of(["0", "1"], twins) is None


@pytest.mark.parametrize("n", [6, 12, 24])
def test_synthetic_layouts_are_valid(n: int) -> None:
    layout = synthetic_layout(n)
    assert len(layout.objects) == n and not layout.problems()
    assert len({s.marker_id for s in layout.objects}) == n


def test_tall_neighbours_must_clear_the_hand_and_low_ones_only_the_fingers() -> None:
    red = cube("3", 0.45, 0.0)
    rectangle_size = DEFAULT_SIZE_M[ObjectKind.RECTANGLE]
    tall = MarkerInfo("5", np.array([0.50, 0.09, rectangle_size[2]]), 0.0, ObjectKind.RECTANGLE, rectangle_size)
    low = cube("4", 0.50, 0.09)
    # Pushing forward (+x) sweeps the hand, 21 cm wide across y, past the neighbour 9 cm to the side.
    assert not PushSpace(red, red.position_m, [footprint_of(tall)]).walk(["forward", "forward"])
    assert PushSpace(red, red.position_m, [footprint_of(low)]).walk(["forward", "forward"])
    # A case is lower than the hand, but a rectangle standing in it is not.
    box = case("2", 0.50, 0.17)
    world = predict([], {"2": box, "3": red})
    assert PushSpace(red, red.position_m, world.obstacles(exclude=["3"])).walk(["forward"])
    inside = MarkerInfo(
        "5", np.array([0.50, 0.17, 0.006 + rectangle_size[2]]), 0.0, ObjectKind.RECTANGLE, rectangle_size
    )
    world = predict([Call("pick", ("5",)), Call("place", ("2",))], {"2": box, "3": red, "5": inside})
    standing = world.footprints(exclude=["3"])
    assert standing["2"].height_m == pytest.approx(0.05)  # the case's walls
    assert standing["5"].height_m == pytest.approx(0.096)  # the rectangle in it, at its slot
    assert np.allclose(standing["5"].centre_m, [0.464, 0.17])


def test_a_push_keeps_the_boxes_apart_not_circles_around_them() -> None:
    # a block passes the corner of a case 12.5 mm off its side: boxes clear, circles would touch
    block = cube("5", 0.42, 0.06)
    red_case = case("2", 0.60, 0.17)
    assert PushSpace(block, block.position_m, [footprint_of(red_case)]).walk(["forward", "forward"])
    # straight at the case's front it would end 2.5 mm from it: less than the margin
    blue = cube("4", 0.40, -0.20)
    blue_case = case("1", 0.60, -0.17)
    assert not PushSpace(blue, blue.position_m, [footprint_of(blue_case)]).walk(["forward", "forward"])
    assert PushSpace(blue, blue.position_m, [footprint_of(blue_case)]).walk(["forward"])
