"""Blocked placements are not repeated: the case's other slot, or a clear stop."""

from __future__ import annotations

import numpy as np
import pytest

from leracs.robot import blocked
from leracs.robot.base import CollisionError
from leracs.robot.markers import MarkerInfo
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind


class Arm:
    """Any object stands for the arm the memory is kept with."""


def test_a_blocked_slot_gives_the_other_slot_then_a_clear_stop() -> None:
    case = MarkerInfo("2", np.array([0.6, 0.15, 0.006]), 0.0, ObjectKind.CASE, DEFAULT_SIZE_M[ObjectKind.CASE])
    arm, other_arm = Arm(), Arm()
    slot = np.array([0.564, 0.15])
    assert np.allclose(blocked.avoid(arm, case, slot, other_free=True), slot), "nothing blocked yet"
    blocked.remember(arm, "2", slot)
    assert np.allclose(blocked.avoid(arm, case, slot, other_free=True), [0.636, 0.15])
    assert np.allclose(blocked.avoid(other_arm, case, slot, other_free=True), slot), "kept per arm"
    with pytest.raises(CollisionError, match='case with marker "2" before and its other slot is not free'):
        blocked.avoid(arm, case, slot, other_free=False)
    blocked.forget(arm, "2")
    assert np.allclose(blocked.avoid(arm, case, slot, other_free=False), slot)
