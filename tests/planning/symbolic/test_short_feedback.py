"""Short feedback on a shown plan, read by the symbolic planner's turn reader against the plan
it made: objects left where they are, the other object of a kind, one destination corrected
for every object the plan puts there, and no approval without an approval word."""

from __future__ import annotations

import json

import pytest

from leracs.planning.dialogue_state import Act, DialogueState, Reading, TurnContext
from leracs.planning.symbolic import SymbolicPlanner
from leracs.planning.symbolic.goal_edits import goal_ids

from .helpers import scene

SIMPLE = scene("simple", 0)  # red cube 3, blue cube 4, red case 2, blue case 1
COMPLEX = scene("complex", 0)  # and the yellow rectangle 5, the green rectangle 0

PLANNER = SymbolicPlanner()


def read(instruction: str, feedback: str, setting: str = "simple") -> Reading:
    env, markers = {"simple": SIMPLE, "complex": COMPLEX}.get(setting) or scene(setting, 0)
    plan = PLANNER.plan(instruction, env, markers)
    assert plan.task_cohesion.task_sequence, plan.question
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)))
    return PLANNER.read_turn(state, feedback, TurnContext(env, markers, plan))


def goal_of(reading: Reading) -> list[dict[str, object]]:
    assert reading.goal is not None, reading.reply
    return [lit.model_dump(exclude_none=True) for lit in reading.goal.literals]


def _key(literal: dict[str, object]) -> str:
    return json.dumps(literal, sort_keys=True)


def inside(obj: str, case: str) -> dict[str, object]:
    return {"type": "inside", "object": [obj], "container": [case]}


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        ("simple", "Put both cubes in the red case", "leave the red cube where it is", [inside("4", "2")]),
        ("simple", "Put both cubes in the red case", "don't move the red cube", [inside("4", "2")]),
        ("simple", "Put both cubes in the red case", "do not touch the red cube", [inside("4", "2")]),
        ("simple", "Put both cubes in the red case", "keep the blue cube where it is", [inside("3", "2")]),
        ("simple", "Put both cubes in the red case", "no, leave the blue cube alone", [inside("3", "2")]),
        (
            "complex",
            "Put both rectangles in the blue case",
            "keep the yellow rectangle where it is",
            [inside("0", "1")],
        ),
        ("complex", "Put both rectangles in the blue case", "do not touch the green rectangle", [inside("5", "1")]),
    ],
)
def test_an_object_left_where_it_is_leaves_the_goal_and_the_plan_is_made_again(
    setting: str, instruction: str, feedback: str, expected: list[dict[str, object]]
) -> None:
    reading = read(instruction, feedback, setting)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == expected


@pytest.mark.parametrize(
    "feedback", ["leave the red cube where it is", "keep the red cube in place", "don't move the red cube"]
)
def test_leaving_the_only_moved_object_in_place_asks_what_to_do_instead(feedback: str) -> None:
    reading = read("Put the red cube in the red case", feedback)
    assert reading.act is Act.ASK
    assert reading.goal is None
    assert "What should I do instead?" in reading.reply or "leave out" in reading.reply


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        ("simple", "Put the red cube in the red case", "wrong cube, the other one", [inside("4", "2")]),
        ("simple", "Put the red cube in the red case", "the other cube", [inside("4", "2")]),
        ("simple", "Put the red cube in the red case", "wrong case, the other one", [inside("3", "1")]),
        ("simple", "Put both cubes in the red case", "use the other case", [inside("3", "1"), inside("4", "1")]),
        ("complex", "Put the yellow rectangle in the red case", "the other rectangle", [inside("0", "2")]),
        (
            "complex",
            "Put the green rectangle in the blue case",
            "no, wrong rectangle - the other one",
            [inside("5", "1")],
        ),
    ],
)
def test_the_other_object_of_a_kind_takes_the_place_of_the_one_in_the_goal(
    setting: str, instruction: str, feedback: str, expected: list[dict[str, object]]
) -> None:
    reading = read(instruction, feedback, setting)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == expected


def test_the_other_cube_when_the_goal_uses_every_cube_asks_and_keeps_the_plan() -> None:
    reading = read("Stack the red cube on the blue cube", "wrong cube, the other one")
    assert reading.act is Act.ASK
    assert reading.goal is None
    assert '"the other cube" names nothing else' in reading.reply


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        ("simple", "Put both cubes in the red case", "no, into the blue case", [inside("3", "1"), inside("4", "1")]),
        (
            "simple",
            "Put both cubes in the blue case",
            "no, in the red case instead",
            [inside("3", "2"), inside("4", "2")],
        ),
        (
            "complex",
            "Put both rectangles in the red case",
            "wrong case, into the blue one",
            [inside("5", "1"), inside("0", "1")],
        ),
    ],
)
def test_a_corrected_destination_moves_every_object_the_plan_puts_there(
    setting: str, instruction: str, feedback: str, expected: list[dict[str, object]]
) -> None:
    reading = read(instruction, feedback, setting)
    assert reading.act is Act.EDIT, reading.reply
    assert sorted(goal_of(reading), key=_key) == sorted(expected, key=_key)


def test_a_destination_for_objects_that_go_to_different_places_asks() -> None:
    reading = read("Put the red cube in the red case and the blue cube in the blue case", "no, on the green rectangle")
    assert reading.act is not Act.APPROVE
    assert reading.goal is None or reading.act is Act.ASK


@pytest.mark.parametrize(
    "feedback",
    [
        "leave the red cube where it is",
        "don't move the blue cube",
        "the other cube",
        "wrong case, the other one",
        "into the blue case",
        "the blue one",
        "not the red case",
        "red case",
    ],
)
def test_feedback_that_names_an_object_or_a_place_is_never_an_approval(feedback: str) -> None:
    reading = read("Put both cubes in the red case", feedback)
    assert reading.act is not Act.APPROVE
    if reading.act is Act.CONFIRM:  # only a restatement of the goal keeps the plan
        assert goal_of(reading) == [inside("3", "2"), inside("4", "2")]
        assert "red case" in feedback and "not" not in feedback


@pytest.mark.parametrize("feedback", ["yes", "looks good", "ok, go ahead", "perfect, do it"])
def test_an_approval_word_alone_approves(feedback: str) -> None:
    assert read("Put both cubes in the red case", feedback).act is Act.APPROVE


@pytest.mark.parametrize(
    ("feedback", "expected"),
    [
        ("ok, leave the red cube where it is", [inside("4", "2")]),
        ("good, but into the blue case", [inside("3", "1"), inside("4", "1")]),
        ("fine, but don't move the blue cube", [inside("3", "2")]),
    ],
)
def test_an_approval_word_before_an_edit_is_the_edit(feedback: str, expected: list[dict[str, object]]) -> None:
    reading = read("Put both cubes in the red case", feedback)
    assert reading.act is Act.EDIT, reading.reply
    assert sorted(goal_of(reading), key=_key) == sorted(expected, key=_key)
