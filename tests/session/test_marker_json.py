"""Markers that follow a corrected environment, and estimates for covered markers."""

from __future__ import annotations

import numpy as np

from leracs.robot.markers import MarkerInfo
from leracs.scene.entities import Entity, State
from leracs.scene.environment import table_environment
from leracs.scene.layout import ObjectKind
from leracs.session.marker_json import markers_beneath, markers_follow

RED = Entity(name="red_cube", marker_id="3")
GREEN = Entity(name="green_rectangle", marker_id="0")
RED_CASE = Entity(name="red_case", marker_id="2")
CUBE_M = (0.045, 0.045, 0.045)


def _seen(key: str, xyz: tuple[float, float, float], yaw: float = 0.3) -> MarkerInfo:
    return MarkerInfo(key, np.array(xyz), yaw, ObjectKind.CUBE, CUBE_M)


def test_a_block_under_a_seen_block_is_placed_below_it() -> None:
    env = table_environment([RED, GREEN, RED_CASE], {RED: State.on(GREEN)})
    markers = {"3": _seen("3", (0.5, 0.1, 0.09)), "2": _seen("2", (0.4, -0.2, 0.006))}
    out = markers_follow(markers, env)
    assert set(out) == {"0", "2", "3"}
    below = out["0"]
    assert np.allclose(below.position_m, (0.5, 0.1, 0.045)) and below.yaw_rad == 0.3
    assert below.kind is ObjectKind.RECTANGLE and below.size_m is not None


def test_a_case_with_a_block_on_its_marker_is_placed_under_the_block() -> None:
    env = table_environment([RED, RED_CASE], {RED: State.inside(RED_CASE)})
    estimate = markers_beneath({"3": _seen("3", (0.6, 0.2, 0.051))}, env)["2"]
    assert np.allclose(estimate.position_m, (0.6, 0.2, 0.006)) and estimate.kind is ObjectKind.CASE


def test_nothing_is_made_up_without_a_seen_object_on_it() -> None:
    env = table_environment([RED, GREEN, RED_CASE], {})
    assert markers_beneath({"3": _seen("3", (0.5, 0.1, 0.045))}, env) == {}
    assert set(markers_follow({"3": _seen("3", (0.5, 0.1, 0.045)), "9": _seen("9", (0, 0, 0))}, env)) == {"3"}
