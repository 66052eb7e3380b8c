"""Choices the words leave open or settle: two bare nouns ("Block in box."), "every block
except ..." with rectangles on the table, and ordinals past "second" ("the third object
from the left")."""

from __future__ import annotations

from leracs.planning.goal import Beside, HandOver, Inside, OnTop, Push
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
    # said first and then "it": counted among what can be handed over (the cases cannot)
    understanding = read_instruction("The third one from the left, hand it to me.", *COMPLEX)
    assert understanding.goal.literals == [HandOver(object="0")]
    understanding = read_instruction("The third one from the left is the one I mean.", *COMPLEX)
    assert not understanding.goal.literals


def test_exclusions_after_a_colour_or_something() -> None:
    text = "Push the rectangle that isn't yellow one step forward."
    assert read_instruction(text, *COMPLEX).goal.literals == [Push(object="0", directions=["forward"])]
    text = "Put something in the blue case, anything but a cube."
    assert read_instruction(text, *COMPLEX).goal.literals == [Inside(object=["5", "0"], container="1")]
    understanding = read_instruction("give me anything but the red cube", *COMPLEX)
    assert not understanding.goal.literals and "all of them" in understanding.questions[0]  # one, or all?


def test_a_verbless_object_beside_another_said_first_is_a_push() -> None:
    text = "green one beside yellow, right side, fast"
    assert read_instruction(text, *COMPLEX).goal.literals == [Beside(object="0", target="5", side="right")]
    understanding = read_instruction("put the red cube in the red case, and the blue cube next to it", *SIMPLE)
    assert not understanding.goal.literals  # after an action that has its destination: asked


def test_texting_and_lead_ins() -> None:
    text = "cn u put a cube in the red case, any 1 is fine"
    assert read_instruction(text, *SIMPLE).goal.literals == [Inside(object=["3", "4"], container="2")]
    text = "Begin by pushing the blue cube one step rightwards."
    assert read_instruction(text, *SIMPLE).goal.literals == [Push(object="4", directions=["right"])]


def test_a_later_ordinal_counts_the_same_kind_from_the_same_side() -> None:
    text = "Take the first cube counting from the left and stack it on the second one."
    assert read_instruction(text, *SIMPLE).goal.literals == [OnTop(object="3", support="4")]
