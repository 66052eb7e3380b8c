"""Wordings a new writer used: parts of the way, distances and counts said around the
direction, a holder as where a push heads, and places referred back to ("put the fuse in there")."""

from __future__ import annotations

import pytest

from leracs.planning.goal import Push, PushToward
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
