"""Conditions the planner checks in the Environment before it acts."""

from __future__ import annotations

from leracs.planning.goal import DrawerOpen, Inside
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
FUSE = scene("fuse_rack", 0)


def test_a_condition_that_holds_asks_nothing() -> None:
    understanding = read_instruction("If the red case is empty, put the red cube in it.", *SIMPLE)
    assert understanding.goal.literals == [Inside(object="3", container="2")]
    understanding = read_instruction("If holder four is closed, open it first, then put the fuse in.", *FUSE)
    assert understanding.goal.literals == [DrawerOpen(holder="4"), Inside(object="2", container="4")]


def test_a_condition_that_does_not_hold_or_cannot_be_checked_is_asked_about() -> None:
    for text in ("If holder four is open, put the fuse in it.", "If the fuse is hot, open the middle holder."):
        understanding = read_instruction(text, *FUSE)
        assert understanding.questions and not understanding.goal.literals
    understanding = read_instruction("If the red case is full, put the red cube in the blue case.", *SIMPLE)
    assert understanding.questions and not understanding.goal.literals


def test_a_condition_with_an_alternative_is_asked_about_even_when_it_holds() -> None:
    understanding = read_instruction(
        "If the red case is empty, put the red cube in it, otherwise give it to me.", *SIMPLE
    )
    assert understanding.questions and not understanding.goal.literals
