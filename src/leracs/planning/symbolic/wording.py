"""Words for plans: one step instruction per primitive call, and a summary of the goal.

The step instructions follow the thesis's (App. 6.1.3, Fig. 17): "move the end-effector
to the red cube.", "pick the red cube by grasping with the end-effector.", ...
"""

from __future__ import annotations

from collections.abc import Sequence

from leracs.planning import goal as goals
from leracs.planning.symbolic.geometry import group_directions
from leracs.planning.symbolic.references import describe_id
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


#: How each literal reads, by type: its slots are filled with the names of their objects.
_TEMPLATES = {
    "hand_over": "hand {object} over to you", "hold": "pick up {object} and hold it",
    "inside": "put {object} into {container}", "on_top": "stack {object} on {support}",
    "on_table": "keep {object} on the table", "at_position_of": "push {object} to where {target} stood",
    "push": "push {object} {directions}", "push_toward": "push {object} {share} towards where {target} stood",
    "beside": "push {object} {side} {target}", "drawer_open": "open {holder}",
}


def literal_in_words(literal: goals.GoalLiteral, environment: Environment) -> str:
    """A grounded literal (one id per slot) in words."""

    def d(ids: list[str]) -> str:
        if len(ids) == 1:
            return describe_id(ids[0], environment)
        return "one of " + ", ".join(describe_id(m, environment) for m in ids)

    words = {slot: d(ids) for slot, ids in literal.slots().items()}
    if isinstance(literal, goals.Push):
        words["directions"] = pushes_in_words(literal.directions)
    elif isinstance(literal, goals.PushToward):
        share = "halfway" if abs(literal.fraction - 0.5) < 1e-9 else f"{literal.fraction:.0%} of the way"
        words["share"] = share
    elif isinstance(literal, goals.Beside):
        words["side"] = SIDE_WORDS.get(literal.side or "", "next to")
    return _TEMPLATES[literal.type].format(**words)


def summary(literals: Sequence[goals.GoalLiteral], environment: Environment) -> str:
    """The goal as one sentence: "put the red cube into the red case, then ..."."""
    if not literals:
        return ""
    text = ", then ".join(literal_in_words(lit, environment) for lit in literals)
    return text[0].upper() + text[1:]
