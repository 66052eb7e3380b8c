"""Checked effects in the executor (kinematic fake arm): each check can fail, and passes when it should."""

from __future__ import annotations

import numpy as np

from leracs.robot import REGISTRY, ExecutionContext, Executor
from leracs.robot.checks import EffectChecks, markers_used
from leracs.robot.executor import RECOVERABLE_REASONS
from leracs.robot.markers import MarkerMap
from tests.robot.fakes import FakeMarkers, FakeRobot, marker

MARKERS = {
    "3": marker("3", 0.40, 0.10, 0.045),
    "4": marker("4", 0.40, -0.10, 0.045),
    "2": marker("2", 0.60, 0.15, 0.006, kind="case"),
}
PICK = ['move_to_marker("3")', 'grasp("open")', 'pick("3")']


class NarrowGripRobot(FakeRobot):
    """Closes on something much thinner than the block (the wrong object, or a corner)."""

    def grasp(self, width_m: float = 0.0, force_n: float = 40.0) -> bool:
        held = super().grasp(width_m, force_n)
        if held:
            self.width_m = 0.015
        return held


class LyingMarkers(FakeMarkers):
    """A camera that sees the robot's objects where they really are."""

    def __init__(self, robot: FakeRobot, markers: MarkerMap) -> None:
        super().__init__(markers)
        self.robot = robot

    def markers(self) -> MarkerMap:
        return {k: v.moved_to(self.robot.objects[k]) for k, v in self._markers.items() if k in self.robot.objects}


def test_a_grasp_narrower_than_the_object_fails_with_grasp_failed() -> None:
    robot = NarrowGripRobot(MARKERS)
    ctx = ExecutionContext(robot=robot, source=FakeMarkers(MARKERS))
    result = Executor(ctx).run(["all_update()", *PICK])
    assert result.failure is not None and result.failure.reason == "grasp_failed"
    assert "the fingers stopped 15 mm apart; the object is 45-45 mm wide" in result.failure.message
    assert ctx.held is None and robot.width_m == 0.08  # released again


def test_a_grasp_of_the_right_width_passes() -> None:
    robot = FakeRobot(MARKERS)
    ctx = ExecutionContext(robot=robot, source=FakeMarkers(MARKERS))
    assert Executor(ctx).run(["all_update()", *PICK]).ok and ctx.held == "3"


def test_markers_moved_since_the_plan_fail_all_update_only_when_asked() -> None:
    robot = FakeRobot(MARKERS)
    moved = dict(MARKERS)
    moved["3"] = MARKERS["3"].moved_to(np.array([0.40, 0.20, 0.045]))  # 10 cm
    moved["4"] = MARKERS["4"].moved_to(np.array([0.40, -0.12, 0.045]))  # 2 cm: within tolerance
    steps = ["all_update()", *PICK]
    strict = Executor(
        ExecutionContext(robot=robot, source=FakeMarkers(moved), markers=dict(MARKERS)),
        checks=EffectChecks(moved_tolerance_m=0.03),
    ).run(steps)
    assert strict.failure is not None and strict.failure.reason == "moved" and strict.failure.index == 0
    assert 'marker "3" moved 10 cm' in strict.failure.message and '"4"' not in strict.failure.message
    # Without the check (the thesis's way) the fresh positions are taken and the plan goes on.
    loose = Executor(ExecutionContext(robot=robot, source=FakeMarkers(moved), markers=dict(MARKERS))).run(steps)
    assert loose.failure is None or loose.failure.reason != "moved"


def test_a_moved_marker_the_plan_does_not_use_is_no_mismatch() -> None:
    moved = dict(MARKERS)
    moved["4"] = MARKERS["4"].moved_to(np.array([0.30, -0.25, 0.045]))
    ctx = ExecutionContext(robot=FakeRobot(MARKERS), source=FakeMarkers(moved), markers=dict(MARKERS))
    assert Executor(ctx, checks=EffectChecks(moved_tolerance_m=0.03)).run(["all_update()", *PICK]).ok


class StuckObjects(FakeRobot):
    """Pushes do not move anything (the object is glued, or the push missed it)."""

    def move_to(self, pose, *, approach="direct", speed=1.0):  # type: ignore[no-untyped-def]
        held, self.held = self.held, None
        super().move_to(pose, approach=approach, speed=speed)
        self.held = held


def test_a_push_that_did_not_move_the_marker_fails_after_a_look() -> None:
    robot = StuckObjects(MARKERS)
    ctx = ExecutionContext(robot=robot, source=LyingMarkers(robot, MARKERS))
    result = Executor(ctx).run(["all_update()", 'move_to_marker("3")', 'push("3", ["left"])'])
    assert result.failure is not None and result.failure.reason == "push_missed"
    assert "5 cm from where it should be" in result.failure.message
    assert np.allclose(ctx.markers["3"].position_m, MARKERS["3"].position_m)  # the look, not the prediction
    unchecked = Executor(
        ExecutionContext(robot=StuckObjects(MARKERS), source=FakeMarkers(MARKERS)),
        checks=EffectChecks(push_tolerance_m=None),
    ).run(["all_update()", 'move_to_marker("3")', 'push("3", ["left"])'])
    assert unchecked.ok


def test_markers_used_and_the_recoverable_reasons() -> None:
    assert markers_used(['move_to_marker("3")', 'place("2")', "all_update()", "nonsense("], REGISTRY) == {"3", "2"}
    assert {"grasp_failed", "dropped", "moved", "push_missed"} <= RECOVERABLE_REASONS
    assert "cancelled" not in RECOVERABLE_REASONS and "invalid_step" not in RECOVERABLE_REASONS


def test_an_object_moved_after_the_look_is_seen_from_above_it_before_the_hand_goes_down() -> None:
    moved = dict(MARKERS)
    moved["3"] = MARKERS["3"].moved_to(np.array([0.46, 0.14, 0.045]))  # 7 cm, after all_update()
    robot = FakeRobot(MARKERS)
    ctx = ExecutionContext(robot=robot, source=FakeMarkers(MARKERS))
    checks = EffectChecks(moved_tolerance_m=0.03, approach_source=FakeMarkers(moved))
    result = Executor(ctx, checks=checks).run(["all_update()", *PICK])
    assert result.failure is not None and result.failure.reason == "moved"
    assert result.failure.call == 'move_to_marker("3")' and result.failure.index == 1
    assert 'marker "3" moved 7 cm (seen from above it)' in result.failure.message
    assert ctx.held is None, "the hand did not go down"


def test_the_look_from_above_passes_when_the_object_is_there_or_not_seen_and_skips_cases() -> None:
    steps = ["all_update()", *PICK, 'move_to_marker("2")', 'place("2")']
    for seen in (dict(MARKERS), {"2": MARKERS["2"].moved_to(np.array([0.5, 0.3, 0.006]))}):
        ctx = ExecutionContext(robot=FakeRobot(MARKERS), source=FakeMarkers(MARKERS))
        checks = EffectChecks(moved_tolerance_m=0.03, approach_source=FakeMarkers(seen))
        assert Executor(ctx, checks=checks).run(steps).ok, seen.keys()
    # Without moved_tolerance_m (no recovery) there is no such look.
    moved = {"3": MARKERS["3"].moved_to(np.array([0.46, 0.14, 0.045]))}
    ctx = ExecutionContext(robot=FakeRobot(MARKERS), source=FakeMarkers(MARKERS))
    assert Executor(ctx, checks=EffectChecks(approach_source=FakeMarkers(moved))).run(["all_update()", *PICK]).ok


def test_the_hand_goes_down_where_the_look_from_above_sees_the_object() -> None:
    near = dict(MARKERS)
    near["3"] = MARKERS["3"].moved_to(MARKERS["3"].position_m + np.array([0.0, 0.012, 0.0]))  # 12 mm: within 3 cm
    ctx = ExecutionContext(robot=FakeRobot(MARKERS), source=FakeMarkers(MARKERS))
    checks = EffectChecks(moved_tolerance_m=0.03, approach_source=FakeMarkers(near))
    steps = ["all_update()", 'move_to_marker("3")']
    assert Executor(ctx, checks=checks).run(steps).ok
    assert np.allclose(ctx.markers["3"].position_m, near["3"].position_m)
