"""Feedback that names the plan's steps by number, counted as the plan's summary lists them."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import Act, DialogueState, TurnContext
from leracs.planning.symbolic.goal_edits.objects import goal_ids

from .helpers import scene
from .test_short_feedback import PLANNER, goal_of, inside, read

TWO = "put the yellow rectangle in the red case and the green one in the blue case"


@pytest.mark.parametrize(
    ("reply", "expected"),
    [
        ("step 2 should use the red case too", [inside("5", "2"), inside("0", "2")]),
        ("step 2 is wrong, the green one goes in the red case", [inside("5", "2"), inside("0", "2")]),
        ("swap steps 1 and 2", [inside("0", "1"), inside("5", "2")]),
        ("step 2 before step 1 pls", [inside("0", "1"), inside("5", "2")]),
        ("drop step 2", [inside("5", "2")]),
    ],
)
def test_a_numbered_step_is_edited(reply: str, expected: list) -> None:
    reading = read(TWO, reply, "complex")
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == expected


def test_steps_count_in_the_order_the_plan_does_them() -> None:
    """The hand-over said first is done last: step 1 is the placement."""
    reading = read(
        "hand me the yellow rectangle and put the green one in the red case",
        "step 1 should say blue case, not red. rest is fine",
        "complex",
    )
    assert goal_of(reading) == [inside("0", "1"), {"type": "hand_over", "object": ["5"]}]


def test_a_step_past_the_last_names_nothing() -> None:
    assert read(TWO, "drop step 3", "complex").act is not Act.EDIT


def test_a_follow_up_names_the_object_of_a_step() -> None:
    env, markers = scene("complex", 0)
    plan = PLANNER.plan(TWO, env, markers)
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)), approved=True, executed=True)
    reading = PLANNER.read_turn(state, "now give me the one from step 2", TurnContext(env, markers, plan))
    assert goal_of(reading) == [{"type": "hand_over", "object": ["0"]}]
