"""Blocked placements and grasps are not repeated: the case's other slot or the other grasp, or a clear stop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from leracs.robot import blocked, primitives
from leracs.robot.base import CollisionError, Pose
from leracs.robot.context import ExecutionContext
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind
from tests.robot.fakes import FakeMarkers, FakeRobot, marker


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


class _StoppedOnFirstDescent(FakeRobot):
    """A fake arm whose first descent to grasp height is stopped, as by a neighbour in the way."""

    def __init__(self, objects: MarkerMap) -> None:
        super().__init__(objects)
        self.descents: list[float] = []

    def move_to(self, pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        if pose.position_m[2] < 0.05 and self.held is None:
            w, x, y, z = pose.quat_wxyz
            self.descents.append(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
            if len(self.descents) == 1:
                raise CollisionError("the arm was blocked on the way down")
        super().move_to(pose, approach=approach, speed=speed)


def test_a_pick_stopped_on_its_way_down_takes_the_other_grasp_next_time() -> None:
    markers = {"4": marker("4", 0.45, -0.2, 0.045), "3": marker("3", 0.45, 0.2, 0.045)}
    arm = _StoppedOnFirstDescent(markers)
    ctx = ExecutionContext(robot=arm, source=FakeMarkers(markers), markers=dict(markers))
    with pytest.raises(CollisionError):
        primitives.pick(ctx, markers["4"])
    assert ctx.held is None
    primitives.pick(ExecutionContext(robot=arm, source=FakeMarkers(markers), markers=dict(markers)), markers["4"])
    first, second = arm.descents[0], arm.descents[-1]
    turned = abs((second - first + math.pi / 2) % math.pi - math.pi / 2)
    assert turned == pytest.approx(math.pi / 2, abs=0.05), "the second pick comes down a quarter turn from the first"
    assert arm.held == "4"
    assert not blocked.grasp_blocked(arm, "4", first), "a pick that went through forgets the blocked grasp"


def test_a_pick_blocked_both_ways_says_so_instead_of_trying_again() -> None:
    markers = {"4": marker("4", 0.45, -0.2, 0.045)}
    arm = _StoppedOnFirstDescent(markers)
    arm.descents = [0.0]  # every descent from now on is stopped: pretend the first one happened
    arm.move_to = _always_stopped(arm)  # type: ignore[method-assign]

    def context() -> ExecutionContext:
        return ExecutionContext(robot=arm, source=FakeMarkers(markers), markers=dict(markers))

    for _ in range(2):
        with pytest.raises(CollisionError, match="on the way down"):
            primitives.pick(context(), markers["4"])
    with pytest.raises(CollisionError, match='both ways of grasping the object with marker "4"'):
        primitives.pick(context(), markers["4"])


def _always_stopped(arm: FakeRobot):  # type: ignore[no-untyped-def]
    plain = FakeRobot.move_to

    def move_to(pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        if pose.position_m[2] < 0.05:
            raise CollisionError("the arm was blocked on the way down")
        plain(arm, pose, approach=approach, speed=speed)

    return move_to
