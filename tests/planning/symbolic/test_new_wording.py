"""Wordings a new writer used: parts of the way, distances and counts said around the
direction, a holder as where a push heads, and places referred back to ("put the fuse in there")."""

from __future__ import annotations

import pytest

from leracs.planning.goal import AtPositionOf, Beside, DrawerOpen, HandOver, Hold, Inside, OnTop, Push, PushToward
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            COMPLEX,
            "Push the green rectangle a quarter of the way to the blue cube.",
            [PushToward(object="0", target="4", fraction=0.25)],
        ),
        (
            COMPLEX,
            "Move the yellow rectangle three quarters of the way over to the red cube. Push it, don't lift it.",
            [PushToward(object="5", target="3", fraction=0.75)],
        ),
        (
            COMPLEX,
            "Please push the blue cube towards the yellow rectangle, only half the distance, not fully.",
            [PushToward(object="4", target="5", fraction=0.5)],
        ),
        (
            FUSE,
            "Push the fuse in direction of the right holder, a quarter of the way.",
            [PushToward(object="2", target="4", fraction=0.25)],
        ),
        (FUSE, "Push the fuse halfway over to the middle holder.", [PushToward(object="2", target="0", fraction=0.5)]),
        (FUSE, "Push the fuse back toward your base, 10 cm.", [Push(object="2", directions=["backward", "backward"])]),
        (COMPLEX, "push the yellow one back toward you twice", [Push(object="5", directions=["backward", "backward"])]),
        (
            SIMPLE,
            "push the blue cube to the left um twice so two times",
            [Push(object="4", directions=["left", "left"])],
        ),
    ],
)
def test_pushes_are_read(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    "text",
    [
        "push the fuse towards the right holder",  # how far?
        "push the fuse forward, toward you",  # the gloss says the other way: not read as forward twice
    ],
)
def test_unsure_pushes_still_ask_or_stay_short(text: str) -> None:
    understanding = read_instruction(text, *FUSE)
    assert not understanding.goal.literals or understanding.goal.literals == [Push(object="2", directions=["forward"])]


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            FUSE,
            "Open the holder farthest from the fuse and put the fuse in there.",
            [DrawerOpen(holder="4"), Inside(object="2", container="4")],
        ),
        (
            FUSE,
            "The holder nearest the fuse: open it and put the fuse inside.",
            [DrawerOpen(holder="0"), Inside(object="2", container="0")],
        ),
        (FUSE, "opn middle holdr n put fuse in thx", [DrawerOpen(holder="0"), Inside(object="2", container="0")]),
        (
            FUSE,
            "Could you open the right-hand fuse holder and place the fuse in it, please?",
            [DrawerOpen(holder="4"), Inside(object="2", container="4")],
        ),
        (SIMPLE, "3 -> handover", [HandOver(object="3")]),
        (SIMPLE, "pls giv me 1 of the cubes thx", [HandOver(object=["3", "4"])]),
        (COMPLEX, "push 3 -> pos of 0", [AtPositionOf(object="3", target="0")]),
    ],
)
def test_places_said_again_and_ids_are_read(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


def test_inside_with_nothing_named_before_asks() -> None:
    understanding = read_instruction("put the fuse inside", *FUSE)
    assert not understanding.goal.literals and understanding.questions


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            SIMPLE,
            "put the red cube in the uh blue no wait the red case the red one",
            [Inside(object="3", container="2")],
        ),
        (COMPLEX, "give me the green no the yellow rectangle", [HandOver(object="5")]),
        (FUSE, "open the right holder no sorry the middle one the middle holder", [DrawerOpen(holder="0")]),
        (FUSE, "open the right holder, I mean the middle one", [DrawerOpen(holder="0")]),
        (SIMPLE, "give me the red cube, no, the right one", [HandOver(object="4")]),
    ],
)
def test_spoken_corrections_replace(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "drop the left block in the box at the back on the right side", [Inside(object="3", container="1")]),
        (
            SIMPLE,
            "The box at the back on the left: put the right-hand cube in it.",
            [Inside(object="4", container="2")],
        ),
        (
            COMPLEX,
            "The box on the right at the back: put the block on the far left in it.",
            [Inside(object="3", container="1")],
        ),
        (COMPLEX, "Slide the blue cube right up next to the green rectangle.", [Beside(object="4", target="0")]),
    ],
)
def test_places_in_turn_and_topics_before_a_colon(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


def test_the_back_alone_is_a_tie_between_the_cases() -> None:
    understanding = read_instruction("put the red cube in the box at the back", *SIMPLE)
    assert not understanding.goal.literals and understanding.questions


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "Please do one thing, keep the red block on top of the blue block.", [OnTop(object="3", support="4")]),
        (SIMPLE, "Come on, just give me a block, either one, I don't care.", [HandOver(object=["3", "4"])]),
        (
            SIMPLE,
            "Please push the red cube so that it ends up directly to the left of the blue cube, touching it.",
            [Beside(object="3", target="4", side="left")],
        ),
        (
            COMPLEX,
            "I need the red case to hold the yellow rectangle and the blue cube. Sort that out, thanks.",
            [Inside(object="5", container="2"), Inside(object="4", container="2")],
        ),
    ],
)
def test_parts_that_ask_for_nothing_are_left_out(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "both cubes in boxes, diff box each",
            [Inside(object="3", container=["2", "1"]), Inside(object="4", container=["2", "1"])],
        ),
        (
            "put the cubes in the cases, one in each",
            [Inside(object="3", container=["2", "1"]), Inside(object="4", container=["2", "1"])],
        ),
        (
            "The two cubes should end up as a tower, I don't mind which one is on top.",
            [OnTop(object=["3", "4"], support=["3", "4"])],
        ),
    ],
)
def test_one_to_a_case_and_towers_as_an_end_state(text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *SIMPLE).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (COMPLEX, "0 handover", [HandOver(object="0")]),
        (
            FUSE,
            "fuse to middle drawer, open it first, then open 4 as well",
            [Inside(object="2", container="0"), DrawerOpen(holder="0"), DrawerOpen(holder="4")],
        ),
    ],
)
def test_ids_before_a_verb_and_the_middle_holder_as_a_destination(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


def test_the_middle_of_the_table_is_still_a_table_place() -> None:
    understanding = read_instruction("move the red cube to the middle", *SIMPLE)
    assert not understanding.goal.literals


def test_a_place_after_an_open_is_where_the_next_object_goes() -> None:
    assert read_instruction("open 0, fuse 2 -> 0", *FUSE).goal.literals == [
        DrawerOpen(holder="0"),
        Inside(object="2", container="0"),
    ]


def test_one_in_each_case_after_a_wish() -> None:
    text = "I'd like the two cubes split up, one in each case, and honestly the rectangles can stay where they are."
    assert read_instruction(text, *COMPLEX).goal.literals == [
        Inside(object="3", container=["2", "1"]),
        Inside(object="4", container=["2", "1"]),
    ]


def test_a_pick_after_a_push_is_not_a_restatement() -> None:
    literals = read_instruction("Push the red cube forward once, then pick it up and hold it.", *SIMPLE).goal.literals
    assert literals == [Push(object="3", directions=["forward"]), Hold(object="3")]


def test_a_forbidden_opening_the_goal_needs_is_asked() -> None:
    understanding = read_instruction("Put the fuse into holder 4, but don't open any drawers.", *FUSE)
    assert not understanding.goal.literals and understanding.questions
    kept = read_instruction("open holder 4 and put the fuse in it, don't open the other one", *FUSE)
    assert kept.goal.literals == [DrawerOpen(holder="4"), Inside(object="2", container="4")]
