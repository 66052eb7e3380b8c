"""Verb senses and sentence shapes read since the fourth writer's lines: "pop open" opens,
a push into a container puts it there, "or actually" corrects, "whichever cube is closer"."""

from __future__ import annotations

import pytest

from leracs.planning.goal import DrawerOpen, HandOver, Inside, OnTop
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (FUSE, "pop open the right holder", [DrawerOpen(holder="4")]),
        (FUSE, "shove the fuse into the right holder", [Inside(object="2", container="4")]),
        (SIMPLE, "push the red cube into the blue case", [Inside(object="3", container="1")]),
        (SIMPLE, "Push the red cube to the blue case, then give me the blue cube.", []),
        (SIMPLE, "Give me the blue cube, or actually the red one.", [HandOver(object="3")]),
        (SIMPLE, "Put the red cube in the red case, or rather the blue one.", [Inside(object="3", container="1")]),
        (SIMPLE, "Hand me whichever cube is closer to the blue case.", [HandOver(object="4")]),
        (SIMPLE, "Hand me whichever of the cubes is nearest to the red case.", [HandOver(object="3")]),
        (COMPLEX, "Set the blue cube on top from the green rectangle.", [OnTop(object="4", support="0")]),
        (SIMPLE, "Put the cube by the red case into the blue case.", [Inside(object="3", container="1")]),
        (
            COMPLEX,
            "Put the blue cube on the red cube, then put them both on the green rectangle.",
            [OnTop(object="3", support="0"), OnTop(object="4", support="3")],
        ),
        (
            COMPLEX,
            "Build a tower: the green rectangle stays at the bottom, the blue cube goes on it, "
            "the red cube sits on the very top.",
            [OnTop(object="4", support="0"), OnTop(object="3", support="4")],
        ),
        (
            SIMPLE,
            "Red cube into the blue case, blue cube into the red case. Swap the colours.",
            [Inside(object="3", container="1"), Inside(object="4", container="2")],
        ),
        (
            SIMPLE,
            "I want the red cube in the blue case, and the blue one in the red case, so they're swapped.",
            [Inside(object="3", container="1"), Inside(object="4", container="2")],
        ),
        (SIMPLE, "Give me the red block, please. The one by the red box.", [HandOver(object="3")]),
        (
            COMPLEX,
            "Give me the blue cube after you have put the red cube in the blue case.",
            [Inside(object="3", container="1"), HandOver(object="4")],
        ),
        (
            SIMPLE,
            "Put the cubes into the red case, the left one first, then the right one.",
            [Inside(object="3", container="2"), Inside(object="4", container="2")],
        ),
        (SIMPLE, "red in blue blue in red", [Inside(object="3", container="1"), Inside(object="4", container="2")]),
        (
            COMPLEX,
            "sort the cubes please red in red blue in blue",
            [Inside(object="3", container="2"), Inside(object="4", container="1")],
        ),
        (
            COMPLEX,
            "sort the cubes, red in red, blue in blue",
            [Inside(object="3", container="2"), Inside(object="4", container="1")],
        ),
        (
            COMPLEX,
            "There are two cubes here. I want them in a stack, any one on top.",
            [OnTop(object=["3", "4"], support=["3", "4"])],
        ),
        (
            FUSE,
            "Open the right holder and put the fuse in it, I'll take it from there.",
            [DrawerOpen(holder="4"), Inside(object="2", container="4")],
        ),
        (SIMPLE, "ez: red cube -> blue case", [Inside(object="3", container="1")]),
        (
            SIMPLE,
            "Exchange them: the red cube into the blue case, and the blue cube into the red case.",
            [Inside(object="3", container="1"), Inside(object="4", container="2")],
        ),
        (
            SIMPLE,
            "put the red cube in the red case, just kidding, put it into the blue case",
            [Inside(object="3", container="1")],
        ),
    ],
)
def test_verb_senses(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected  # [] : asked ("push it to the case": where?)


def test_one_object_named_after_the_cubes_is_still_asked_about() -> None:
    understanding = read_instruction("Put the cubes in the red case, the left one too.", *SIMPLE)
    assert understanding.questions and not understanding.goal.literals


def test_by_a_case_as_a_destination_is_still_asked_about() -> None:
    understanding = read_instruction("Put the red cube by the blue case.", *SIMPLE)
    assert understanding.questions and not understanding.goal.literals


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (FUSE, "1) open holder 0 2) fuse into holder 0", [DrawerOpen(holder="0"), Inside(object="2", container="0")]),
        (
            SIMPLE,
            "1) red cube into the blue case 2) hand me the blue cube 3) that's it",
            [Inside(object="3", container="1"), HandOver(object="4")],
        ),
        (SIMPLE, "3 in 1. 4 in 2.", [Inside(object="3", container="1"), Inside(object="4", container="2")]),
    ],
)
def test_numbered_steps_are_sentences_not_ids(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            FUSE,
            "Open the holder on the right (the one at the far end, not the middle one) and put the fuse in it.",
            [DrawerOpen(holder="4"), Inside(object="2", container="4")],
        ),
        (
            SIMPLE,
            "Take the red cube (the one on your left, not the blue one) and put it into the blue case.",
            [Inside(object="3", container="1")],
        ),
        (
            COMPLEX,
            "Goal: inside(5, 1), inside(0, 1).",
            [Inside(object="5", container="1"), Inside(object="0", container="1")],
        ),
    ],
)
def test_asides_in_brackets(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected
