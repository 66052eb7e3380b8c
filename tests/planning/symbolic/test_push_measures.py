"""Pushes measured and corrected in one breath: "20 cm to your left", "forward by 15
centimetres", "toward you" (backward), a count after "side,", "then five more", and a
direction or count taken back ("left, sorry, I mean right")."""

from __future__ import annotations

import pytest

from leracs.planning.goal import Push
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)


@pytest.mark.parametrize(
    ("text", "directions"),
    [
        ("Push the red cube 20 cm to your left.", ["left"] * 4),
        ("Move the red cube forward by 15 centimetres.", ["forward"] * 3),
        ("Push the red cube one step toward you.", ["backward"]),
        ("move the red cube 15cm towards me", ["backward"] * 3),
        ("Red cube push to right side, two times.", ["right", "right"]),
        ("Push the red cube five centimetres to the right, then five more.", ["right", "right"]),
        ("push the red cube to the left twice, then two more", ["left"] * 4),
        ("Push the red cube left, sorry, I mean right, twice.", ["right", "right"]),
        ("push the red cube to the left two times no make that three times", ["left"] * 3),
        ("push the red cube left, not right", ["left"]),
        ("push the red cube forward, toward you", ["forward"]),  # a gloss of the other way is not a second push
    ],
)
def test_measured_and_corrected_pushes(text: str, directions: list[str]) -> None:
    assert read_instruction(text, *SIMPLE).goal.literals == [Push(object="3", directions=directions)]


def test_counted_pushes_said_first_or_as_nouns() -> None:
    text = "three nudges left for the red cube, then one nudge forward"
    assert read_instruction(text, *SIMPLE).goal.literals == [
        Push(object="3", directions=["left"] * 3),
        Push(object="3", directions=["forward"]),
    ]
    text = "Give the red cube two little shoves forward, and the blue one two toward your base."
    assert read_instruction(text, *SIMPLE).goal.literals == [
        Push(object="3", directions=["forward"] * 2),
        Push(object="4", directions=["backward"] * 2),
    ]


def test_counted_pushes_after_a_topic_and_a_plus_as_and() -> None:
    fuse = scene("fuse_rack", 0)
    assert read_instruction("Fuse: two nudges to the right, then one forward.", *fuse).goal.literals == [
        Push(object="2", directions=["right", "right"]),
        Push(object="2", directions=["forward"]),
    ]
    literals = read_instruction("opn mid holdr + fuse in thx", *fuse).goal.literals
    assert [lit.type for lit in literals] == ["drawer_open", "inside"]


def test_a_count_said_as_a_sentence_and_away_from_the_base() -> None:
    assert read_instruction("push the red cube right. Twice.", *SIMPLE).goal.literals == [
        Push(object="3", directions=["right", "right"])
    ]
    assert read_instruction("push the red cube away from your base", *SIMPLE).goal.literals == [
        Push(object="3", directions=["forward"])
    ]
