"""Short corrections of a shown plan: a push's direction or count, one object for another
without a comma or with an insisting tail, "wrong X. Y", and approvals in chat spelling."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import Act
from leracs.planning.goal import Push
from leracs.planning.symbolic.goal_edits.pushes import push_params

from .test_short_feedback import goal_of, inside, read


def push(obj: str, *directions: str) -> dict[str, object]:
    return {"type": "push", "object": [obj], "directions": list(directions)}


@pytest.mark.parametrize(
    ("instruction", "feedback", "expected"),
    [
        ("Push the red cube 3 times to the right", "Not 3 times, 2 times is enough", push("3", "right", "right")),
        ("Push the blue cube left twice", "right, not left", push("4", "right", "right")),
        ("Push the blue cube left twice", "sorry, not left, to the right two times", push("4", "right", "right")),
        ("Push the red cube forward", "twice", push("3", "forward", "forward")),
        ("Push the blue cube forward", "no, backward instead", push("4", "backward")),
    ],
)
def test_a_push_correction_changes_only_what_it_says(instruction: str, feedback: str, expected: dict) -> None:
    reading = read(instruction, feedback)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [expected]


def test_a_push_correction_needs_one_push_and_only_push_words() -> None:
    one = [Push(object=["3"], directions=["left"])]
    two = [*one, Push(object=["4"], directions=["right"])]
    assert push_params("twice", two) is None, "which push?"
    assert push_params("put it in marker 2", one) is None
    assert push_params("the red case, not left", one) is None
    edited = push_params("three times", one)
    assert edited is not None and edited[0].directions == ["left"] * 3  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        ("complex", "Put the green rectangle on top of the blue cube", "Not green, yellow one I am telling", "5"),
        ("complex", "Push the red cube to where the blue cube is", "not the red one the yellow one", "5"),
        ("simple", "Put the red cube in the red case", "wrong case. the blue one", "1"),
    ],
)
def test_one_object_for_another(setting: str, instruction: str, feedback: str, expected: str) -> None:
    reading = read(instruction, feedback, setting)
    assert reading.act is Act.EDIT, reading.reply
    assert expected in {m for lit in goal_of(reading) for v in lit.values() if isinstance(v, list) for m in v}


@pytest.mark.parametrize(
    "feedback", ["ya thats it", "exec", "Yes dear, that's fine, off you go.", "yea, go ahead mate"]
)
def test_approval_in_chat_spelling(feedback: str) -> None:
    assert read("Put the red cube in the red case", feedback).act is Act.APPROVE


@pytest.mark.parametrize(
    "feedback", ["ya but the blue case", "not the one", "exec the other one", "the one on the right"]
)
def test_not_an_approval(feedback: str) -> None:
    assert read("Put the red cube in the red case", feedback).act is not Act.APPROVE


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        ("fuse_rack", "fuse in holder", "4. the right one", {"type": "inside", "object": ["2"], "container": ["4"]}),
        ("complex", "rectangle into a case", "5. case 2", {"type": "inside", "object": ["5"], "container": ["2"]}),
    ],
)
def test_a_bare_marker_number_makes_the_choice(setting: str, instruction: str, feedback: str, expected: dict) -> None:
    reading = read(instruction, feedback, setting)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [expected]


@pytest.mark.parametrize(
    ("instruction", "feedback", "expected"),
    [
        ("stack red on blue", "nah. put the blue cube in the red case", [inside("4", "2")]),
        ("Give me the red cube", "No wait, other thing: push the blue cube left", [push("4", "left")]),
    ],
)
def test_a_rejection_with_an_instruction_replaces_the_goal(instruction: str, feedback: str, expected: list) -> None:
    reading = read(instruction, feedback)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == expected


def test_a_rejection_without_an_instruction_keeps_the_plan() -> None:
    reading = read("Put the red cube in the red case", "no, cancel that")
    assert reading.act is Act.ASK and reading.goal is None


def test_two_constraints_in_two_sentences_both_hold() -> None:
    reading = read("put a rectangle on a cube", "not the green one. and not the red cube", "complex")
    assert goal_of(reading) == [{"type": "on_top", "object": ["5"], "support": ["4"]}]


def test_a_description_the_goals_object_fits_is_no_swap() -> None:
    reading = read("give me the green long block", "yes the green one! the long one!", "complex")
    assert reading.act is not Act.EDIT, reading.reply


def test_an_addition_to_the_same_place() -> None:
    reading = read("yellow rect into blue case", "also green rect, same case", "complex")
    assert goal_of(reading) == [inside("5", "1"), inside("0", "1")]


def test_other_without_its_article() -> None:
    reading = read("put the red cube in the case on the right", "no. other case")
    assert goal_of(reading) == [inside("3", "2")]


def test_a_rejection_after_a_remark_replaces_the_goal() -> None:
    reading = read(
        "I want the blue cube in the red case and the red cube in the blue case",
        "hm, no, I got that backwards. each cube in the case of its own colour",
    )
    assert sorted(goal_of(reading), key=str) == sorted([inside("3", "2"), inside("4", "1")], key=str)


def test_spoken_fillers_and_a_restatement_after_the_correction() -> None:
    reading = read("put the blue cube in the blue case", "no no wait um in the red case I meant red case")
    assert goal_of(reading) == [inside("4", "2")]


def test_just_that_for_the_one_object_replaces_its_task() -> None:
    reading = read("Give me the red cube", "Oh sorry, not to me — just pick it up and keep holding it.")
    assert goal_of(reading) == [{"type": "hold", "object": ["3"]}]


def test_the_whole_order_said() -> None:
    reading = read("Push red cube right one time, then push blue cube left one time", "Blue first, then red")
    assert goal_of(reading) == [push("4", "left"), push("3", "right")]


def test_an_approval_that_holds_a_negating_word() -> None:
    assert read("Put the red cube in the red case", "OK, no problem, you can do").act is Act.APPROVE


def test_the_other_one_that_may_mean_two_swaps_asks() -> None:
    reading = read("Put the red cube in the red case", "the other one")
    assert reading.act is Act.ASK and reading.goal is None
