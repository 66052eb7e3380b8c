"""Choices the words leave open or settle: two bare nouns ("Block in box."), "every block
except ..." with rectangles on the table, and ordinals past "second" ("the third object
from the left")."""

from __future__ import annotations

from leracs.planning.goal import HandOver, Inside, Push
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)


def test_two_bare_nouns_ask_which_goes_where() -> None:
    understanding = read_instruction("Block in box.", *SIMPLE)
    assert not understanding.goal.literals and understanding.questions
    assert read_instruction("cube to me", *SIMPLE).goal.literals == [HandOver(object=["3", "4"])]


def test_every_block_except_a_cube_asks_about_the_rectangles() -> None:
    understanding = read_instruction("Put every block except the red cube into a case.", *COMPLEX)
    assert not understanding.goal.literals and "rectangle" in understanding.questions[0]


def test_the_third_object_from_the_left() -> None:
    text = "Hand me the third object from the left in the front row."
    assert read_instruction(text, *COMPLEX).goal.literals == [HandOver(object="0")]
    understanding = read_instruction("The third one from the left, hand it to me.", *COMPLEX)
    assert not understanding.goal.literals  # the third counting the cases, or not?


def test_exclusions_after_a_colour_or_something() -> None:
    text = "Push the rectangle that isn't yellow one step forward."
    assert read_instruction(text, *COMPLEX).goal.literals == [Push(object="0", directions=["forward"])]
    text = "Put something in the blue case, anything but a cube."
    assert read_instruction(text, *COMPLEX).goal.literals == [Inside(object=["5", "0"], container="1")]
    understanding = read_instruction("give me anything but the red cube", *COMPLEX)
    assert not understanding.goal.literals and "all of them" in understanding.questions[0]  # one, or all?
