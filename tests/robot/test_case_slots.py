"""Where an object goes into a case that holds one already."""

from __future__ import annotations

import math

import numpy as np

from leracs.robot.context import MotionConfig
from leracs.robot.markers import MarkerInfo
from leracs.robot.primitives import case_slot_xy, half_extent_along
from leracs.scene.layout import CASE_WALL_M, ObjectKind

CASE = MarkerInfo("2", np.array([0.5, 0.1, 0.006]), 0.3, ObjectKind.CASE, (0.15, 0.15, 0.05))
CUBE = (0.045, 0.045, 0.045)


def _along(case: MarkerInfo, xy: np.ndarray) -> float:
    return float((xy - case.position_m[:2]) @ np.array([math.cos(case.yaw_rad), math.sin(case.yaw_rad)]))


def test_an_empty_case_and_one_holding_a_block_in_its_slot_use_the_two_slots() -> None:
    slot = MotionConfig().case_slot_offset_m
    first = case_slot_xy(CASE, [])
    assert math.isclose(_along(CASE, first), -slot, abs_tol=1e-9)
    there = MarkerInfo("3", np.array([*first, 0.05]), CASE.yaw_rad, ObjectKind.CUBE, CUBE)
    assert math.isclose(_along(CASE, case_slot_xy(CASE, [there])), slot, abs_tol=1e-9)


def test_a_block_a_person_left_turned_near_the_middle_is_cleared_inside_the_walls() -> None:
    centre = CASE.position_m[:2] + 0.01 * np.array([math.cos(CASE.yaw_rad), math.sin(CASE.yaw_rad)])
    there = MarkerInfo("3", np.array([*centre, 0.05]), CASE.yaw_rad + math.pi / 4, ObjectKind.CUBE, CUBE)
    held = MarkerInfo("4", np.zeros(3), 0.0, ObjectKind.CUBE, CUBE)
    u = _along(CASE, case_slot_xy(CASE, [there], held))
    assert u < -MotionConfig().case_slot_offset_m  # further than the slot: the turned block reaches 3.2 cm
    assert abs(u) + 0.0225 <= 0.075 - CASE_WALL_M + 1e-9  # inside the walls
    reach = half_extent_along(CUBE, there.yaw_rad, np.array([math.cos(CASE.yaw_rad), math.sin(CASE.yaw_rad)]))
    assert 0.01 - u - reach - 0.0225 > 0.0  # a gap is left
