"""The perception interpreter's look: the gripper's width, not the picture, says what the hand holds."""

from __future__ import annotations

from types import SimpleNamespace

from leracs.robot.base import GripperState
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment
from leracs.session.perception_interpreter import hand_is_empty, not_in_an_empty_hand
from tests.robot.fakes import marker


def _environment(states: dict[str, str]) -> Environment:
    return Environment.model_validate(
        {"assets": ["<table>"], "asset_states": {}, "objects": list(states), "object_states": states}
    )


GREEN = '<green_rectangle(marker_id:"0")>'
YELLOW = '<yellow_rectangle(marker_id:"5")>'
RED = '<red_cube(marker_id:"3")>'


def test_an_object_seen_resting_on_nothing_stands_on_what_is_below_it_when_thehand_is_empty() -> None:
    env = _environment({GREEN: "inside_hand()", YELLOW: "on_something(<table>)", RED: "on_something(<table>)"})
    markers = {
        "0": marker("0", 0.42, -0.07, 0.18, kind="rectangle"),
        "5": marker("5", 0.43, -0.06, 0.09, kind="rectangle"),
        "3": marker("3", 0.40, 0.20, 0.045),
    }
    fixed = not_in_an_empty_hand(env, markers)
    green, yellow = fixed.by_marker("0"), fixed.by_marker("5")
    assert green is not None and yellow is not None
    state = fixed.state_of(green)
    assert state is not None and state.kind is StateKind.ON_SOMETHING and state.target == yellow
    assert fixed.held() is None


def test_with_nothing_seen_below_it_the_object_stands_on_the_table() -> None:
    env = _environment({GREEN: "inside_hand()", RED: "on_something(<table>)"})
    markers = {"0": marker("0", 0.42, -0.07, 0.18, kind="rectangle"), "3": marker("3", 0.40, 0.20, 0.045)}
    fixed = not_in_an_empty_hand(env, markers)
    green = fixed.by_marker("0")
    state = fixed.state_of(green) if green is not None else None
    assert state is not None and state.kind is StateKind.ON_SOMETHING and state.target is not None
    assert state.target.name == "table"


def test_thehand_is_empty_only_when_the_arm_measures_no_grasp() -> None:
    def rig(grasped: bool) -> SimpleNamespace:
        return SimpleNamespace(robot=SimpleNamespace(gripper_state=lambda: GripperState(0.08, grasped)))

    assert hand_is_empty(rig(False))  # type: ignore[arg-type]
    assert not hand_is_empty(rig(True))  # type: ignore[arg-type]
    assert not hand_is_empty(SimpleNamespace())  # type: ignore[arg-type]  # no arm to ask: the picture stands
