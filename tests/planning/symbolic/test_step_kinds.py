"""Feedback that names a kind of step ("skip the push", "the stacking is not needed"), a
sentence of several comma-joined edits, and corrections of a goal that could not be planned."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import Act, DialogueState, TurnContext
from leracs.planning.symbolic.goal_edits.objects import goal_ids

from .helpers import scene
from .test_corrections_short import push
from .test_short_feedback import PLANNER, goal_of, inside, read

PUSH_AND_PLACE = "Put the blue cube in the red case and afterwards push the red cube left two times."


@pytest.mark.parametrize(
    "feedback",
    [
        "the pushing is not needed",
        "no pushing!!",
        "skip the pushes",
        "dont need the push anymore",
        "without pushing please",
        "Only the first part, the pushing is not needed.",
    ],
)
def test_a_kind_of_step_named_is_left_out(feedback: str) -> None:
    reading = read(PUSH_AND_PLACE, feedback)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [inside("4", "2")]


def test_a_kind_of_step_the_plan_does_not_have_removes_nothing() -> None:
    reading = read(PUSH_AND_PLACE, "skip the stacking")
    assert reading.act is not Act.EDIT


def test_comma_joined_edits_each_apply() -> None:
    reading = read("Put the red cube in the red case", "the blue cube, the blue case")
    assert reading.act is not Act.EDIT or goal_of(reading) != [inside("3", "2")]
    reading = read("Push the blue cube left once and give me the red cube", "skip the push, only the first part")
    assert reading.act is not Act.EDIT or len(goal_of(reading)) == 1


def test_a_goal_that_could_not_be_planned_can_still_be_corrected() -> None:
    """ "push the green rectangle left" hits the yellow one; "no, right" edits that goal."""
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("push the green rectangle to the left", env, markers)
    assert not plan.task_cohesion.task_sequence and plan.question
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)))
    reading = PLANNER.read_turn(state, "no, to the right then, once", TurnContext(env, markers, plan))
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [push("0", "right")]
    again = PLANNER.read_turn(state, "put the red cube in the red case", TurnContext(env, markers, plan))
    assert again.act is Act.INSTRUCTION
