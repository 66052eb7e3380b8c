"""Retractions and corrections said in one breath: the action after "no wait" replaces the
one before, and a phrase said again after "yeah" is one correction."""

from __future__ import annotations

import pytest

from leracs.planning.goal import HandOver, Hold, Inside, OnTop
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "pick up the red cube and put it in the uh the red case no wait the blue case yeah the blue case",
            [Inside(object="3", container="1")],
        ),
        ("put the red cube in the red case, no wait put it in the blue case", [Inside(object="3", container="1")]),
        ("give me the red cube, no wait give me the blue cube", [HandOver(object="4")]),
        (
            "put the red cube in the red case, no wait also give me the blue cube",
            [Inside(object="3", container="2"), HandOver(object="4")],
        ),
    ],
)
def test_the_action_after_a_retraction_replaces_the_one_before(text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *SIMPLE).goal.literals == expected


@pytest.mark.parametrize(
    "text",
    [
        "pick up the blue cube and hold on to it for me",
        "hold the blue cube, do not give it to me",
        "the blue cube held in your gripper (not given to me)",
    ],
)
def test_holding_for_me_or_not_to_me_is_holding(text: str) -> None:
    assert read_instruction(text, *SIMPLE).goal.literals == [Hold(object="4")]


def test_more_objects_counted_than_there_are_is_a_question() -> None:
    fuse = scene("fuse_rack", 0)
    understanding = read_instruction("Could you put two fuses into the holders, one in each?", *fuse)
    assert not understanding.goal.literals and "not two" in understanding.questions[0]
    understanding = read_instruction("put three cubes in the blue case", *SIMPLE)
    assert not understanding.goal.literals and understanding.questions
    both = read_instruction("put the two cubes in the blue case", *SIMPLE).goal.literals
    assert both == [Inside(object="3", container="1"), Inside(object="4", container="1")]


def test_all_the_blocks_with_rectangles_on_the_table_asks_unless_they_are_named() -> None:
    complex_ = scene("complex", 0)
    understanding = read_instruction("can you put ALL the blocks in the red box", *complex_)
    assert not understanding.goal.literals and "rectangle" in understanding.questions[0]
    named = read_instruction("Put all the blocks and the rectangles into the red case.", *complex_).goal.literals
    assert len(named) == 4
    simple = read_instruction("put all the blocks in the red box", *SIMPLE).goal.literals
    assert simple == [Inside(object="3", container="2"), Inside(object="4", container="2")]


def test_skip_that_one_takes_back_the_action_before() -> None:
    complex_ = scene("complex", 0)
    text = "1) red cube on the blue cube 2) yellow on green? no, skip that one 3) done"
    assert read_instruction(text, *complex_).goal.literals == [OnTop(object="3", support="4")]
    text = "give me the red cube, and put the blue cube in the red case, forget it"
    assert read_instruction(text, *SIMPLE).goal.literals == [HandOver(object="3")]


def test_hold_it_for_me_is_still_a_hand_over() -> None:
    assert read_instruction("hold the red cube for me", *SIMPLE).goal.literals == [HandOver(object="3")]
