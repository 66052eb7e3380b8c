"""Words for plans: one step instruction per primitive call, and a summary of the goal.

The step instructions follow the thesis's (App. 6.1.3, Fig. 17): "move the end-effector
to the red cube.", "pick the red cube by grasping with the end-effector.", ...
"""

from __future__ import annotations

from collections.abc import Sequence

from leracs.planning.offline.geometry import group_directions
from leracs.planning.offline.goals import (
    AtPositionOf,
    Beside,
    DrawerOpen,
    GoalLiteral,
    HandOver,
    Hold,
    Inside,
    OnTable,
    OnTop,
    Push,
    PushToward,
)
from leracs.planning.offline.references import describe_id
from leracs.robot.calls import Call
from leracs.robot.symbolic import capacity
from leracs.scene.environment import Environment

_TIMES = {1: "once", 2: "twice"}
#: A side of an object in words (robot base frame: forward is away from the robot).
SIDE_WORDS = {
    "forward": "in front of",
    "backward": "behind",
    "left": "to the left of",
    "right": "to the right of",
}


def _times(count: int) -> str:
    return _TIMES.get(count, f"{count} times")


def pushes_in_words(directions: Sequence[str]) -> str:
    """ "5 cm to the right twice, then 5 cm forward once"."""
    parts = []
    for direction, count in group_directions(directions):
        where = f"to the {direction}" if direction in ("left", "right") else direction
        parts.append(f"5 cm {where} {_times(count)}")
    return ", then ".join(parts)


def step_instructions(calls: Sequence[Call], environment: Environment) -> list[str]:
    """One plain-language explanation per call (same length as *calls*)."""
    out: list[str] = []
    held = environment.held()
    holding = held.marker_id if held is not None else None
    for call in calls:
        arg = call.args[0] if call.args else ""
        name = describe_id(arg, environment) if isinstance(arg, str) and arg else ""
        if call.name == "all_update":
            out.append("update the marker and world positions.")
        elif call.name == "init_constraints":
            out.append("initialize constraints.")
        elif call.name == "move_to_marker":
            out.append(f"move the end-effector to {name}.")
        elif call.name == "grasp":
            out.append(f"{arg} the gripper.")
        elif call.name == "pick":
            out.append(f"pick {name} by grasping with the end-effector.")
            holding = str(arg)
        elif call.name == "place":
            what = describe_id(holding, environment) if holding else "the object"
            target = environment.by_marker(str(arg))
            word = "in" if target is not None and capacity(target) is not None else "on"
            out.append(f"place {what} {word} {name} by releasing with the end-effector.")
            holding = None
        elif call.name == "push":
            directions = call.args[1]
            assert isinstance(directions, tuple)
            out.append(f"push {name} {pushes_in_words(directions)} with the end-effector.")
        elif call.name == "opendrawer":
            out.append(f"open {name} by pulling out its drawer.")
        elif call.name == "hand_over":
            what = describe_id(holding, environment) if holding else "the object"
            out.append(f"hold {what} out to you at the hand-over position.")
        elif call.name == "move_camera_state_low":
            out.append("move the end-effector to the low camera position.")
        else:
            out.append(f"run {call}.")
    return out


def literal_in_words(literal: GoalLiteral, environment: Environment) -> str:
    """A grounded literal (one id per slot) in words."""

    def d(ids: list[str]) -> str:
        if len(ids) == 1:
            return describe_id(ids[0], environment)
        return "one of " + ", ".join(describe_id(m, environment) for m in ids)

    if isinstance(literal, HandOver):
        return f"hand {d(literal.object)} over to you"
    if isinstance(literal, Hold):
        return f"pick up {d(literal.object)} and hold it"
    if isinstance(literal, Inside):
        return f"put {d(literal.object)} into {d(literal.container)}"
    if isinstance(literal, OnTop):
        return f"stack {d(literal.object)} on {d(literal.support)}"
    if isinstance(literal, OnTable):
        return f"keep {d(literal.object)} on the table"
    if isinstance(literal, AtPositionOf):
        return f"push {d(literal.object)} to where {d(literal.target)} stood"
    if isinstance(literal, Push):
        return f"push {d(literal.object)} {pushes_in_words(literal.directions)}"
    if isinstance(literal, PushToward):
        share = "halfway" if abs(literal.fraction - 0.5) < 1e-9 else f"{literal.fraction:.0%} of the way"
        return f"push {d(literal.object)} {share} towards where {d(literal.target)} stood"
    if isinstance(literal, Beside):
        where = SIDE_WORDS.get(literal.side or "", "next to")
        return f"push {d(literal.object)} {where} {d(literal.target)}"
    if isinstance(literal, DrawerOpen):
        return f"open {d(literal.holder)}"
    raise AssertionError(f"unhandled literal {literal!r}")  # pragma: no cover


def summary(literals: Sequence[GoalLiteral], environment: Environment) -> str:
    """The goal as one sentence: "put the red cube into the red case, then ..."."""
    if not literals:
        return ""
    text = ", then ".join(literal_in_words(lit, environment) for lit in literals)
    return text[0].upper() + text[1:]
