"""Layout: what physically stands on the table, and its validity checks."""

from __future__ import annotations

import math

import pytest

from leracs.errors import LeracsError
from leracs.scene.entities import Entity
from leracs.scene.layout import (
    DEFAULT_SIZE_M,
    MARKER_DICTIONARY,
    MARKER_SIZE_M,
    REACH_MAX_M,
    REACH_MIN_M,
    Layout,
    ObjectKind,
    ObjectSpec,
    UnknownObjectError,
)


def cube(name: str, x: float, y: float, marker: int | None = None, yaw: float = 0.0) -> ObjectSpec:
    return ObjectSpec(
        name=name,
        kind=ObjectKind.CUBE,
        colour=name.split("_")[0],
        size_m=DEFAULT_SIZE_M[ObjectKind.CUBE],
        position_m=(x, y, 0.0),
        yaw_rad=yaw,
        marker_id=marker,
    )


def layout(*objects: ObjectSpec) -> Layout:
    return Layout(setting="test", seed=0, configuration="hand_made", objects=list(objects))


def test_marker_leaves_a_coloured_margin_on_the_cube_face() -> None:
    face_m = DEFAULT_SIZE_M[ObjectKind.CUBE][0]
    # The black square is 6 cells (4x4 data + black border); the white border adds one
    # cell each side: 8 cells in all, which must leave the cube's colour visible.
    assert face_m > MARKER_SIZE_M * 8 / 6
    assert MARKER_DICTIONARY == "DICT_4X4_50"


def test_object_spec_entity_and_footprint() -> None:
    spec = cube("red_cube", 0.5, 0.0, marker=3)
    assert spec.entity == Entity(name="red_cube", marker_id="3")
    assert cube("red_cube", 0.5, 0.0).entity == Entity(name="red_cube")
    assert spec.footprint_radius_m == pytest.approx(0.045 / math.sqrt(2))


def test_kinds_know_what_can_be_grasped_and_what_holds_things() -> None:
    assert {k for k in ObjectKind if k.graspable} == {
        ObjectKind.CUBE,
        ObjectKind.RECTANGLE,
        ObjectKind.DUMMY_FUSE,
    }
    assert {k for k in ObjectKind if k.container} == {ObjectKind.CASE, ObjectKind.FUSE_HOLDER}
    assert set(DEFAULT_SIZE_M) == set(ObjectKind)


def test_lookups_by_marker_and_name() -> None:
    scene = layout(cube("red_cube", 0.5, 0.1, marker=3), cube("blue_cube", 0.5, -0.1, marker=4))
    assert scene.by_marker(4).name == "blue_cube"
    assert scene.by_name("red_cube").marker_id == 3
    assert scene.marker_ids() == [3, 4]
    with pytest.raises(UnknownObjectError) as exc:
        scene.by_marker(7)
    assert isinstance(exc.value, LeracsError) and isinstance(exc.value, KeyError)
    assert str(exc.value) == "no object with marker 7; markers: 3, 4"
    with pytest.raises(LeracsError, match="names: red_cube, blue_cube"):
        scene.by_name("green_cube")


def test_a_valid_layout_has_no_problems() -> None:
    scene = layout(cube("red_cube", 0.5, 0.1), cube("blue_cube", 0.5, -0.1))
    assert scene.problems() == []


def test_overlap_is_found_with_yaw_and_a_margin() -> None:
    assert layout(cube("red_cube", 0.5, 0.0), cube("blue_cube", 0.5, 0.04)).problems() == [
        "red_cube overlaps blue_cube"
    ]
    # 8 cm apart with a 1.5 cm margin: clear when aligned (3.75 cm half-widths each),
    # overlapping when one is turned 45 degrees (its grown corner reaches 5.3 cm out).
    assert layout(cube("red_cube", 0.5, 0.0), cube("blue_cube", 0.5, 0.08)).problems() == []
    turned = layout(cube("red_cube", 0.5, 0.0), cube("blue_cube", 0.5, 0.08, yaw=math.pi / 4))
    assert turned.problems() == ["red_cube overlaps blue_cube"]


def test_reach_and_view_are_checked() -> None:
    near = layout(cube("red_cube", REACH_MIN_M - 0.02, 0.0))
    assert near.problems() and "out of reach" in near.problems()[0]
    far = layout(cube("red_cube", 0.45, 0.62))
    problems = far.problems()
    assert any("out of reach" in p for p in problems)
    assert any("outside the camera's view" in p for p in problems)
    assert math.hypot(0.45, 0.62) > REACH_MAX_M


def test_stacked_objects_and_assets_are_not_floor_overlaps() -> None:
    bottom = cube("red_cube", 0.5, 0.0)
    top = bottom.model_copy(update={"name": "blue_cube", "position_m": (0.5, 0.0, 0.045)})
    assert layout(bottom, top).problems() == []
    rail = ObjectSpec(
        name="fuse_rail",
        kind=ObjectKind.FUSE_RAIL,
        colour="grey",
        size_m=DEFAULT_SIZE_M[ObjectKind.FUSE_RAIL],
        position_m=(0.5, 0.0, 0.0),
        is_asset=True,
    )
    assert layout(bottom, rail).problems() == []
