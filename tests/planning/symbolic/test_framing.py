"""Sentence shapes that hide the request (leracs.planning.symbolic.framing), read through
the whole parser; the questions of today still hold."""

from __future__ import annotations

import pytest

from leracs.planning.goal import AtPositionOf, DrawerOpen, HandOver, Inside, OnTop
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        # purpose clauses
        (SIMPLE, "Move the red cube so that it ends up in the red case.", [Inside(object="3", container="2")]),
        (SIMPLE, "Rearrange things so the blue block sits in the blue case.", [Inside(object="4", container="1")]),
        (
            COMPLEX,
            "Shift the blue cube in order to put it where the yellow rectangle is.",
            [AtPositionOf(object="4", target="5")],
        ),
        # clefts and the destination first
        (SIMPLE, "What I want in the blue case is the red cube.", [Inside(object="3", container="1")]),
        (SIMPLE, "The red case is where I want the blue cube.", [Inside(object="4", container="2")]),
        (SIMPLE, "Into the blue case with the red cube, please.", [Inside(object="3", container="1")]),
        # hedges, asides, frames
        (
            SIMPLE,
            "I think maybe the red cube should probably go in the blue case?",
            [Inside(object="3", container="1")],
        ),
        (SIMPLE, "The red block, the one my kid likes, belongs in the blue case.", [Inside(object="3", container="1")]),
        (
            SIMPLE,
            "I'd like you to push, not carry, the red cube over to wherever the blue cube happens to be.",
            [AtPositionOf(object="3", target="4")],
        ),
        (
            COMPLEX,
            "It would be nice to have the blue block sitting on the yellow rectangle.",
            [OnTop(object="4", support="5")],
        ),
        (COMPLEX, "make the red one go on the yellow one!!", [OnTop(object="3", support="5")]),
        (SIMPLE, "I'd love it if the red cube went into the blue case.", [Inside(object="3", container="1")]),
        # telegraphic fragments
        (SIMPLE, "red cube. blue case.", [Inside(object="3", container="1")]),
        (SIMPLE, "block. me. now.", [HandOver(object=["3", "4"])]),
        (SIMPLE, "tower. blue on top.", [OnTop(object="4", support="3")]),
        # steps in the order they are done, goal literals written out
        (
            FUSE,
            "Insert the dummy fuse (marker 2) into fuse holder 0 after opening holders 0 and 4.",
            [DrawerOpen(holder="0"), DrawerOpen(holder="4"), Inside(object="2", container="0")],
        ),
        (
            COMPLEX,
            "Goal: inside(5, 1), inside(0, 1).",
            [Inside(object="5", container="1"), Inside(object="0", container="1")],
        ),
    ],
)
def test_hidden_requests_are_read(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    understanding = read_instruction(text, *setting)
    assert not understanding.questions, understanding.questions
    assert understanding.goal.literals == expected


@pytest.mark.parametrize(
    "text",
    [
        "The block needs to be standing in one of the cases.",
        "Put the block in one of the cases.",
        "Take the block, doesn't matter which, and give it to me.",
    ],
)
def test_the_block_is_either_when_the_instruction_says_any_will_do(text: str) -> None:
    understanding = read_instruction(text, *SIMPLE)
    assert not understanding.questions
    objects = understanding.goal.literals[0].slots()["object"]
    assert sorted(objects) == ["3", "4"]
    assert any("will do" in note for note in understanding.notes)


@pytest.mark.parametrize(
    "text", ["Give me the block.", "Move the block.", "Put the cube in the case.", "Put a block on the case."]
)
def test_the_block_still_gets_a_question_otherwise(text: str) -> None:
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.questions
    assert not understanding.goal.literals


@pytest.mark.parametrize(
    ("restated", "plain"),
    [
        # The simulated user's restatement of complex 10 (validation, clutter): "each" is
        # the two blocks named, not "the cases"; a "then" step after it is a step of its own.
        (
            "Sort the red block and the blue block into the cases by colour, each into the case of its own colour",
            "Sort the red block and the blue block into the cases by colour",
        ),
        (
            "Sort the red block and the blue block into the cases by colour, each into the case of its own colour, "
            "then put the green rectangle and the yellow rectangle each into a separate case.",
            "Sort the red block and the blue block into the cases by colour, then put the green rectangle and the "
            "yellow rectangle each into a separate case.",
        ),
    ],
)
def test_a_restatement_after_a_comma_means_the_objects_named_before_it(restated: str, plain: str) -> None:
    read, expected = read_instruction(restated, *COMPLEX), read_instruction(plain, *COMPLEX)
    assert not read.questions and not expected.questions, (read.questions, expected.questions)
    assert read.goal.literals == expected.goal.literals and read.goal.literals
