"""Terse wordings: bare marker numbers as objects ("push 3 forward twice", "5 into 1"),
parts without commas or verbs, a side said after a place, places in turn ("the back right
case", "the box at the back right") and "behind" / "in front of" an object."""

from __future__ import annotations

import pytest

from leracs.planning.goal import Beside, DrawerOpen, HandOver, Inside, OnTop, Push, PushToward
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "3 into 1 and 4 into 2", [Inside(object="3", container="1"), Inside(object="4", container="2")]),
        (SIMPLE, "push 3 to the right 2 times", [Push(object="3", directions=["right", "right"])]),
        (COMPLEX, "give me 5", [HandOver(object="5")]),
        (COMPLEX, "put 0 on 5", [OnTop(object="0", support="5")]),
        (COMPLEX, "push 5 halfway to 3", [PushToward(object="5", target="3", fraction=0.5)]),
        (FUSE, "open 0, insert 2 into 0", [DrawerOpen(holder="0"), Inside(object="2", container="0")]),
    ],
)
def test_a_bare_number_that_is_a_marker_names_the_object(setting, text, expected) -> None:
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("push the blue cube 5 cm left", [Push(object="4", directions=["left"])]),
        ("push the red cube 1 time to the right", [Push(object="3", directions=["right"])]),
        ("push 4 left by 1", [Push(object="4", directions=["left"])]),
    ],
)
def test_counts_and_distances_stay_counts(text, expected) -> None:
    assert read_instruction(text, *SIMPLE).goal.literals == expected


def test_a_count_after_a_pronoun_is_no_object() -> None:
    understanding = read_instruction("push it 2 to the left", *SIMPLE)
    assert not any(getattr(lit, "object", None) == ["2"] for lit in understanding.goal.literals)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("3 next to 0, left side", [Beside(object="3", target="0", side="left")]),
        (
            "push the red cube next to the green rectangle, on the front side",
            [Beside(object="3", target="0", side="forward")],
        ),
        (
            "the red cube uh push it next to the yellow one on the um the front side",
            [Beside(object="3", target="5", side="forward")],
        ),
        (
            "the green rectangle should end up next to the blue cube, on its left side, where there's room",
            [Beside(object="0", target="4", side="left")],
        ),
    ],
)
def test_a_side_said_after_a_place_next_to_an_object(text, expected) -> None:
    assert read_instruction(text, *COMPLEX).goal.literals == expected


def test_parts_without_commas_or_verbs() -> None:
    literals = read_instruction("red cube in red case yellow rectangle in blue case", *COMPLEX).goal.literals
    assert literals == [Inside(object="3", container="2"), Inside(object="5", container="1")]
    assert read_instruction("the blue cube a quarter of the way to the green rectangle", *COMPLEX).goal.literals == [
        PushToward(object="4", target="0", fraction=0.25)
    ]


def test_right_before_a_count_is_a_direction() -> None:
    literals = read_instruction("push red cube right one time, then blue cube left one time", *SIMPLE).goal.literals
    assert literals == [Push(object="3", directions=["right"]), Push(object="4", directions=["left"])]


def test_places_in_turn() -> None:
    literals = read_instruction("put the right cube in the back left case", *SIMPLE).goal.literals
    assert literals == [Inside(object="4", container="2")]
    literals = read_instruction("put the red cube in the box at the back left", *COMPLEX).goal.literals
    assert literals == [Inside(object="3", container="2")]


def test_behind_and_in_front_of_an_object() -> None:
    literals = read_instruction("put the yellow rectangle in the case behind the blue cube", *COMPLEX).goal.literals
    assert literals == [Inside(object="5", container="1")]
    # nothing stands in front of the blue cube: asked, not guessed
    assert not read_instruction("put the red cube in the case in front of the blue cube", *COMPLEX).goal.literals


def test_prep_opens_a_holder() -> None:
    assert read_instruction("prep holder 4", *FUSE).goal.literals == [DrawerOpen(holder="4")]


def test_the_front_row_is_the_near_end() -> None:
    literals = read_instruction("Hand me the second object from the left in the front row.", *COMPLEX).goal.literals
    assert literals == [HandOver(object="5")]


def test_getting_holders_ready_opens_them() -> None:
    assert read_instruction("get both fuse holders ready", *FUSE).goal.literals == [
        DrawerOpen(holder="0"),
        DrawerOpen(holder="4"),
    ]
    assert not read_instruction("get the fuse ready", *FUSE).goal.literals


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("push the green rectangle until it touches the blue cube", [Beside(object="0", target="4")]),
        (
            "Push the green rectangle so it's touching the blue cube, on the cube's left.",
            [Beside(object="0", target="4", side="left")],
        ),
    ],
)
def test_touching_an_object_is_next_to_it(text, expected) -> None:
    assert read_instruction(text, *COMPLEX).goal.literals == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Push the red one 2 to the left", [Push(object="3", directions=["left", "left"])]),
        ("push the green rectangle left 1, then forward 1", None),
    ],
)
def test_a_number_after_a_noun_or_a_direction_counts(text, expected) -> None:
    literals = read_instruction(text, *COMPLEX).goal.literals
    if expected is not None:
        assert literals == expected
    assert not any(getattr(lit, "object", None) in (["1"], ["2"]) for lit in literals)


def test_behind_an_object_said_of_the_object_moved_is_where_it_goes() -> None:
    literals = read_instruction("I want the red cube behind the yellow rectangle", *COMPLEX).goal.literals
    assert literals == [Beside(object="3", target="5", side="backward")]
