"""Unknown obstacles in the marker map: stored, replaced by a fresh look, explained away by a
marked object found later, kept through an environment correction, and cleared by travel."""

from __future__ import annotations

import numpy as np

from leracs.perception.observed import Footprint, SceneDescription
from leracs.robot.context import ExecutionContext
from leracs.robot.markers import (
    MarkerInfo,
    MarkerMap,
    StaticMarkers,
    is_unmarked,
    unmarked_obstacle,
    without_explained,
)
from leracs.scene.environment import Environment
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind
from leracs.session.marker_json import markers_follow
from leracs.session.perception_interpreter import marker_map

CASE = MarkerInfo("2", np.array([0.55, 0.10, 0.006]), 0.3, ObjectKind.CASE, DEFAULT_SIZE_M[ObjectKind.CASE])
CUBE = MarkerInfo("3", np.array([0.45, -0.10, 0.045]), 0.0, ObjectKind.CUBE, DEFAULT_SIZE_M[ObjectKind.CUBE])


def _ctx(markers: MarkerMap) -> ExecutionContext:
    return ExecutionContext(robot=None, source=StaticMarkers(markers))  # type: ignore[arg-type]


def test_an_unknown_obstacle_is_a_box_on_the_table_without_kind() -> None:
    info = unmarked_obstacle(1, (0.5, 0.2), 0.4, (0.05, 0.03, 0.04))
    assert is_unmarked(info.marker_id) and not is_unmarked("3")
    assert info.kind is None and info.top_z_m == 0.04 and info.size_m == (0.05, 0.03, 0.04)


def test_a_description_s_obstacles_enter_the_marker_map_beside_the_markers() -> None:
    description = SceneDescription(objects=(), obstacles=(Footprint((0.5, 0.2), 0.1, (0.05, 0.04, 0.03)),))
    markers = marker_map(description)
    assert list(markers) == ["obstacle_1"]
    assert markers["obstacle_1"].position_m.tolist() == [0.5, 0.2, 0.03]


def test_a_fresh_look_with_obstacles_replaces_the_stored_ones_and_one_without_keeps_them() -> None:
    old = unmarked_obstacle(1, (0.4, 0.0), 0.0, (0.04, 0.04, 0.03))
    ctx = _ctx({"3": CUBE, "obstacle_1": unmarked_obstacle(1, (0.6, 0.2), 0.0, (0.04, 0.04, 0.03))})
    other = unmarked_obstacle(2, (0.5, 0.3), 0.0, (0.04, 0.04, 0.03))
    ctx.markers = {"3": CUBE, "obstacle_1": old, "obstacle_2": other}
    ctx.update_markers()
    assert sorted(ctx.markers) == ["3", "obstacle_1"]
    assert ctx.markers["obstacle_1"].position_m[:2].tolist() == [0.6, 0.2]
    ctx.source = StaticMarkers({"3": CUBE})
    ctx.update_markers()
    assert sorted(ctx.markers) == ["3", "obstacle_1"]


def test_travel_clears_an_obstacle_and_a_block_names_it() -> None:
    ctx = _ctx({})
    ctx.markers = {"3": CUBE, "obstacle_1": unmarked_obstacle(1, (0.6, 0.2), 0.0, (0.04, 0.04, 0.08))}
    around = ctx.surroundings()
    assert around.tallest_top_m() == 0.08
    assert "unmarked obstacle" in around.describe_near(np.array([0.6, 0.21, 0.05]))


def test_an_obstacle_on_a_case_found_later_is_that_case() -> None:
    on_case = unmarked_obstacle(1, (0.57, 0.12), 0.0, (0.15, 0.15, 0.05))
    beside = unmarked_obstacle(2, (0.40, 0.25), 0.0, (0.04, 0.04, 0.03))
    kept = without_explained({"2": CASE, "3": CUBE, "obstacle_1": on_case, "obstacle_2": beside})
    assert sorted(kept) == ["2", "3", "obstacle_2"]


def test_an_environment_correction_keeps_the_obstacles() -> None:
    env = Environment.loads(
        '{"assets": ["<table>"], "asset_states": {}, "objects": ["<red_cube(marker_id:\\"3\\")>"],'
        ' "object_states": {"<red_cube(marker_id:\\"3\\")>": "on_something(<table>)"}}'
    )
    beside = unmarked_obstacle(1, (0.40, 0.25), 0.0, (0.04, 0.04, 0.03))
    followed = markers_follow({"3": CUBE, "4": CUBE, "obstacle_1": beside}, env)
    assert sorted(followed) == ["3", "obstacle_1"]


def test_a_look_that_cannot_read_a_stored_case_s_marker_does_not_make_the_case_an_obstacle() -> None:
    ctx = _ctx({"3": CUBE, "obstacle_1": unmarked_obstacle(1, (0.56, 0.11), 0.3, (0.15, 0.15, 0.05))})
    ctx.markers = {"2": CASE, "3": CUBE}
    ctx.update_markers()
    assert sorted(ctx.markers) == ["2", "3"]
