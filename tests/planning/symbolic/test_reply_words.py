"""Replies in other registers: approvals in jargon, Dutch or emoji, 'N more' pushes, 'and the
other one, same', another ending for the same object, and answers beside a clause that says
something stays as it is."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import Act

from .test_answers import answered
from .test_corrections_short import push
from .test_short_feedback import goal_of, inside, read


@pytest.mark.parametrize("reply", ["send it", "ship it", "make it so", "copy, proceed", "ja, doe maar", "👍", "🚀"])
def test_approvals_in_other_registers(reply: str) -> None:
    reading = read("Put both cubes in the red case", reply)
    assert reading.act is Act.APPROVE, reading.reply


@pytest.mark.parametrize("reply", ["👎", "send it to the blue case"])
def test_no_approval_where_the_reply_says_more(reply: str) -> None:
    assert read("Put both cubes in the red case", reply).act is not Act.APPROVE


@pytest.mark.parametrize(
    ("reply", "count"),
    [("twice more", 3), ("and again. twice more actually", 3), ("two more times", 3), ("and again", 2)],
)
def test_more_pushes_the_way_the_last_went(reply: str, count: int) -> None:
    reading = read("push the red cube right once", reply)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [push("3", *["right"] * count)]


def test_and_the_other_one_same_adds_the_task() -> None:
    reading = read("push the red cube right twice", "and the other one, same")
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [push("3", "right", "right"), push("4", "right", "right")]


@pytest.mark.parametrize("reply", ["No, not bring. Only pick it up and hold it.", "only pick it up and hold it"])
def test_another_ending_for_the_same_object_replaces_it(reply: str) -> None:
    reading = read("give me the red cube", reply)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [{"type": "hold", "object": ["3"]}]


def test_a_clause_that_something_stays_as_it_is_is_no_answer() -> None:
    reading = answered("fuse_rack", "open the holder", "The middle one. Holder 4 stays closed, correct?")
    assert goal_of(reading) == [{"type": "drawer_open", "holder": ["0"]}]
    assert goal_of(read("put the cubes in a box", "not the blue box")) == [inside("3", "2"), inside("4", "2")]


@pytest.mark.parametrize(
    ("instruction", "reply", "expected"),
    [
        ("Put the red cube in the red case", "the red cube should not go in the red case", [inside("3", "1")]),
        ("put the red cube in a case", "use the case on the right, the left one has to stay empty", [inside("3", "1")]),
        ("put the red cube in a case", "the left one has to stay empty", [inside("3", "1")]),
        (
            "put one of the cubes in a case",
            "Use the case on the right only. Confirm?",
            [{"type": "inside", "object": ["3", "4"], "container": ["1"]}],
        ),
    ],
)
def test_a_container_left_out_or_kept_empty(instruction: str, reply: str, expected: list) -> None:
    reading = read(instruction, reply)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == expected


def test_a_case_kept_free_of_one_object_keeps_one_per_case() -> None:
    reading = read(
        "Put both rectangles in the cases, one per case.",
        "Kindly ensure that the yellow rectangle does not go into the red case.",
        "complex",
    )
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading)[0] == inside("5", "1")


@pytest.mark.parametrize(
    ("setting", "instruction", "reply", "first"),
    [
        ("fuse_rack", "put the fuse in holder 0 and open 4", "do 4 first", {"type": "drawer_open", "holder": ["4"]}),
        (
            "complex",
            "push the blue cube right once then stack the red cube on the yellow one",
            "stack 1st",
            {"type": "on_top", "object": ["3"], "support": ["5"]},
        ),
    ],
)
def test_an_order_by_marker_number_or_by_1st(setting: str, instruction: str, reply: str, first: dict) -> None:
    reading = read(instruction, reply, setting)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading)[0] == first


def test_extend_the_plan_so_that_adds_a_step() -> None:
    reading = read(
        "Would you place the yellow rectangle in the red case.",
        "Kindly extend the plan so that the green rectangle is placed in the same case afterwards.",
        "complex",
    )
    assert goal_of(reading) == [inside("5", "2"), inside("0", "2")]


@pytest.mark.parametrize("reply", ["don't bother with 0, leave it shut", "leave 0 shut", "don't bother with 0"])
def test_a_holder_left_shut_drops_its_opening_only(reply: str) -> None:
    reading = read("open both holders and put the fuse in 4", reply, "fuse_rack")
    assert goal_of(reading) == [{"type": "drawer_open", "holder": ["4"]}, inside("2", "4")]


@pytest.mark.parametrize(
    ("instruction", "reply", "expected"),
    [
        (
            "Put both cubes in the red case and then push the green rectangle right once.",
            "only the first part",
            [inside("3", "2"), inside("4", "2")],
        ),
        (
            "put the red cube in the red case and the blue cube in the blue case",
            "only the first part",
            [inside("3", "2")],
        ),
    ],
)
def test_a_part_is_what_differs_only_in_its_object(instruction: str, reply: str, expected: list) -> None:
    assert goal_of(read(instruction, reply, "complex")) == expected


@pytest.mark.parametrize("reply", ["can it be the one beside the red cube?", "how about the yellow one"])
def test_an_answer_said_as_a_question(reply: str) -> None:
    assert goal_of(answered("complex", "hand me the long piece", reply)) == [{"type": "hand_over", "object": ["5"]}]


@pytest.mark.parametrize("reply", ["no, the opposite way. right, like yesterday", "other direction"])
def test_the_opposite_way_reverses_the_push(reply: str) -> None:
    assert goal_of(read("push the blue cube left", reply)) == [push("4", "right")]


def test_an_order_said_as_what_comes_after() -> None:
    reading = read(
        "stack the yellow rectangle on the green one, then push the blue cube left.",
        "It should do the push first. The stacking after.",
        "complex",
    )
    assert goal_of(reading) == [push("4", "left"), {"type": "on_top", "object": ["5"], "support": ["0"]}]
    later = read("put the red cube in the red case and the blue cube in the blue case", "the red cube last")
    assert goal_of(later) == [inside("4", "1"), inside("3", "2")]


def test_a_tag_question_says_no_direction() -> None:
    reading = read("can you push the yellow rectangle forward a bit?", "just the once, right? ok. yes", "complex")
    assert reading.goal is None or goal_of(reading) == [push("5", "forward")]


def test_the_one_there_chooses_among_the_goals_open_choice() -> None:
    """A choice among the cases: "the one on the right" is the case there, not the cube."""
    reading = read("Pop both blocks in a tray.", "The one on the right, mind.")
    assert goal_of(reading) == [inside("3", "1"), inside("4", "1")]


def test_an_answer_that_also_answers_the_next_question() -> None:
    reading = answered(
        "complex", "Push the rectangle to where the cube is standing.", "The green rectangle. And to the blue cube."
    )
    assert goal_of(reading) == [{"type": "at_position_of", "object": ["0"], "target": ["4"]}]


def test_a_second_answer_without_a_kind_is_not_guessed() -> None:
    """After "which case?", "the red one, the blue one" may mean either order: ask."""
    reading = answered("simple", "Put the cube in the case.", "the red one, the blue one")
    assert reading.goal is None or not reading.goal.literals


def test_right_that_judges_is_no_direction() -> None:
    reading = read("push the yellow one forward once", "twice is right but backwards, not forward", "complex")
    assert goal_of(reading) == [push("5", "backward", "backward")]


def test_for_both_after_a_case_names_it_for_every_object() -> None:
    reading = read("Could you please put the cubes in the cases?", "please use the case on the right for both")
    assert goal_of(reading) == [inside("3", "1"), inside("4", "1")]


def test_a_place_for_an_object_and_a_restatement_after_but() -> None:
    reading = read(
        "put both cubes in the blue case",
        "hm no, red case after all for the red one, but the blue one in the blue case",
    )
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [inside("3", "2"), inside("4", "1")]


def test_which_goes_where_asks_for_the_object_first_and_an_answer_fills_it() -> None:
    reading = answered("simple", "put cube in case pls", "the blue one")
    assert goal_of(reading)[0]["object"] == ["4"]


def test_dutch_replies_are_read_as_their_english() -> None:
    reading = read("zet de fuse in holder 0", "nee, de andere. holder 4", "fuse_rack")
    assert goal_of(reading) == [inside("2", "4")]
