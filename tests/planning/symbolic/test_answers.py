"""Answers to the robot's question, read by the symbolic planner's turn reader: the option the
answer names (by colour, place or a bare marker number), with what else it says ("twice")."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import Act, DialogueState, Reading, TurnContext
from leracs.planning.symbolic import SymbolicPlanner, answers, read_instruction

from .helpers import scene
from .test_short_feedback import goal_of

PLANNER = SymbolicPlanner()


def answered(setting: str, instruction: str, reply: str) -> Reading:
    env, markers = scene(setting, 0)
    plan = PLANNER.plan(instruction, env, markers)
    assert not plan.task_cohesion.task_sequence, "the instruction must ask"
    pending = answers.pending_of(read_instruction(instruction, env, markers), instruction, env)
    assert pending is not None
    return PLANNER.read_turn(DialogueState(pending=pending), reply, TurnContext(env, markers, plan))


@pytest.mark.parametrize(
    ("setting", "instruction", "reply", "expected"),
    [
        (
            "simple",
            "Would you push the cube to the left, please?",
            "The blue cube, twice, if you would.",
            [{"type": "push", "object": ["4"], "directions": ["left", "left"]}],
        ),
        ("complex", "hold the rectangle", "0", [{"type": "hold", "object": ["0"]}]),
        (
            "fuse_rack",
            "Could you pop the fuse into the fuse holder?",
            "oh, the one in the middle, number 0",
            [{"type": "inside", "object": ["2"], "container": ["0"]}],
        ),
        (
            "simple",
            "push the block forward",
            "the one on the right",
            [{"type": "push", "object": ["4"], "directions": ["forward"]}],
        ),
        # a place said of "one" ranks the options, not every object on the table
        (
            "complex",
            "push the rectangle a bit forward",
            "the one on the left",
            [{"type": "push", "object": ["5"], "directions": ["forward"]}],
        ),
        # an answer that corrects itself: the last one said counts
        (
            "simple",
            "um take the cube and uh hold on to it",
            "the the red no the blue one sorry the blue one",
            [{"type": "hold", "object": ["4"]}],
        ),
        ("fuse_rack", "Open the holder.", "nr 0", [{"type": "drawer_open", "holder": ["0"]}]),
    ],
)
def test_the_answer_fills_the_question(setting: str, instruction: str, reply: str, expected: list) -> None:
    reading = answered(setting, instruction, reply)
    assert reading.act is Act.ANSWER, reading.reply
    assert goal_of(reading) == expected


def test_a_bare_number_is_a_marker_only_where_the_table_has_one() -> None:
    env, _ = scene("simple", 0)
    assert answers.numbered(["4", "7", "put it in 2"], env) == ["#4", "7", "put it in 2"]


def test_a_follow_up_about_the_other_object_of_a_kind() -> None:
    env, markers = scene("fuse_rack", 0)
    plan = PLANNER.plan("Could you put the fuse in holder 0?", env, markers)
    state = DialogueState(focus=["2", "0"], moved=["2"], approved=True, executed=True)
    said = "awesome, now could you open the other holder too?"
    reading = PLANNER.read_turn(state, said, TurnContext(env, markers, plan))
    assert reading.goal is not None and [lit.model_dump(exclude_none=True) for lit in reading.goal.literals] == [
        {"type": "drawer_open", "holder": ["4"]}
    ]
