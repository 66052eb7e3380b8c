"""Steps said in turn: labelled steps ("Step one: ..."), a new step after "then" that names
its object by place ("..., then the one on the right"), and a side before the noun."""

from __future__ import annotations

from leracs.planning.goal import DrawerOpen, HandOver, Hold, Inside, Push
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
FUSE = scene("fuse_rack", 0)


def test_labelled_steps_are_sentences() -> None:
    text = "Step one: push the red cube to the right. Step two: push it forward. Step three: pick it up and hold it."
    assert read_instruction(text, *SIMPLE).goal.literals == [
        Push(object="3", directions=["right"]),
        Push(object="3", directions=["forward"]),
        Hold(object="3"),
    ]


def test_a_step_after_then_is_not_a_place_said_again() -> None:
    text = "First open the middle holder, then the one on the right, and lastly hand me the fuse."
    assert read_instruction(text, *FUSE).goal.literals == [
        DrawerOpen(holder="0"),
        DrawerOpen(holder="4"),
        HandOver(object="2"),
    ]


def test_a_side_before_the_noun() -> None:
    text = "Please help me open right side holder, then fuse put inside."
    assert read_instruction(text, *FUSE).goal.literals == [DrawerOpen(holder="4"), Inside(object="2", container="4")]


def test_just_hold_it_for_me_is_holding() -> None:
    complex_ = scene("complex", 0)
    text = "If it's no trouble, would you pick up one of the rectangles and just hold it for me?"
    assert read_instruction(text, *complex_).goal.literals == [Hold(object=["5", "0"])]
    assert read_instruction("hold the red cube for me", *SIMPLE).goal.literals == [HandOver(object="3")]


def test_times_change_nothing_and_a_part_after_an_action_may_hold_or_hand_over() -> None:
    opened = [DrawerOpen(holder="0"), DrawerOpen(holder="4")]
    text = "I want both holders open and the fuse in your gripper when you're done."
    assert read_instruction(text, *FUSE).goal.literals == [*opened, Hold(object="2")]
    text = "both holders open then fuse to me"
    assert read_instruction(text, *FUSE).goal.literals == [*opened, HandOver(object="2")]
    text = "Place the red block inside the blue box at the earliest."
    assert read_instruction(text, *SIMPLE).goal.literals == [Inside(object="3", container="1")]


def test_reasons_before_so_are_remarks() -> None:
    text = "the red case is for rejects, and the red cube failed inspection, so the red cube goes there"
    assert read_instruction(text, *SIMPLE).goal.literals == [Inside(object="3", container="2")]
    complex_ = scene("complex", 0)
    text = "the yellow one is for the customer, so give it to me, then he can take it home"
    assert read_instruction(text, *complex_).goal.literals == [HandOver(object="5")]


def test_in_it_is_never_the_object_itself() -> None:
    text = "the red case is for rejects, and the red cube failed inspection, so the red cube goes in it"
    assert read_instruction(text, *SIMPLE).goal.literals == [Inside(object="3", container="2")]
