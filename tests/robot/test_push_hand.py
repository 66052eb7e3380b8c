"""The pushing hand turns for a sideways push only where its length would sweep over a tall
neighbour."""

from __future__ import annotations

import math

import numpy as np

from leracs.robot.context import MotionConfig
from leracs.robot.push_hand import push_pose, sweep_clear
from leracs.scene.footprint import Footprint

CONFIG = MotionConfig()
CUBE = np.array([0.42, -0.07])
LEFT = np.array([0.0, 1.0])
FORWARD = np.array([1.0, 0.0])
#: A standing rectangle 13 cm to the cube's left, as in the complex front row.
TALL_NEIGHBOUR = Footprint.box((0.42, 0.06), (0.015, 0.03), 0.0, 0.09)


def test_an_open_table_keeps_the_hand_unturned() -> None:
    for direction in (LEFT, -LEFT, FORWARD, -FORWARD):
        yaw, start, end, clear = push_pose(CUBE, 0.0225, direction, 0.05, CONFIG, [])
        assert yaw == 0.0 and clear
        assert float((end - start) @ direction) > 0.05


def test_a_sideways_push_beside_a_tall_neighbour_turns_the_hand() -> None:
    yaw, start, end, clear = push_pose(CUBE, 0.0225, LEFT, 0.05, CONFIG, [TALL_NEIGHBOUR])
    assert yaw == math.pi / 2 and clear
    assert not sweep_clear(start, end, False, [TALL_NEIGHBOUR])
    assert sweep_clear(start, end, True, [TALL_NEIGHBOUR])


def test_a_low_neighbour_does_not_turn_it_and_a_forward_push_never_turns() -> None:
    low = Footprint.box((0.42, 0.06), (0.0225, 0.0225), 0.0, 0.045)  # a cube: below the hand
    assert push_pose(CUBE, 0.0225, LEFT, 0.05, CONFIG, [low])[0] == 0.0
    assert push_pose(CUBE, 0.0225, FORWARD, 0.05, CONFIG, [TALL_NEIGHBOUR])[0] == 0.0
