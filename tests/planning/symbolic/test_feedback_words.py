"""Feedback on a plan in few words: "wrong one. the right holder, 4", "same case", a push
count with a remark beside it."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import DialogueState, TurnContext
from leracs.planning.symbolic import SymbolicPlanner

from .helpers import scene
from .test_short_feedback import goal_of, inside, read

PLANNER = SymbolicPlanner()


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        (
            "fuse_rack",
            "open holder 0 and put the fuse in",
            "wrong one. the right holder, 4",
            [{"type": "drawer_open", "holder": ["4"]}, inside("2", "4")],
        ),
        (
            "complex",
            "put the green rectangle in the blue case",
            "nee, not the green, I mean the yellow one. same case",
            [inside("5", "1")],
        ),
        (
            "complex",
            "Put the green rectangle in the blue case.",
            "Also the blue cube, in the same case please.",
            [inside("0", "1"), inside("4", "1")],
        ),
    ],
)
def test_short_feedback_edits_the_goal(setting: str, instruction: str, feedback: str, expected: list) -> None:
    assert goal_of(read(instruction, feedback, setting)) == expected


@pytest.mark.parametrize(
    ("instruction", "feedback", "directions"),
    [
        ("push the red cube forward three times", "just once, don't waste time", ["forward"]),
        (
            "push the yellow rectangle twice to the left",
            "that's the wrong direction, it should go right. still twice",
            ["right", "right"],
        ),
    ],
)
def test_a_push_the_planner_refused_is_edited_by_count_or_direction(
    instruction: str, feedback: str, directions: list[str]
) -> None:
    env, markers = scene("complex", 0)
    plan = PLANNER.plan(instruction, env, markers)
    assert not plan.task_cohesion.task_sequence  # the cases or the neighbours are in the way
    reading = PLANNER.read_turn(DialogueState(), feedback, TurnContext(env, markers, plan))
    assert goal_of(reading)[0]["directions"] == directions


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        (
            "complex",
            "stack a cube on a rectangle",
            "only on the yelow one",
            [{"type": "on_top", "object": ["3", "4"], "support": ["5"]}],
        ),
        (
            "complex",
            "push one of the rectangles forward",
            "the one closest to the blue cube, come on",
            [{"type": "push", "object": ["0"], "directions": ["forward"]}],
        ),
        (
            "fuse_rack",
            "Open a holder and insert the fuse.",
            "4 only",
            [{"type": "drawer_open", "holder": ["4"]}, inside("2", "4")],
        ),
    ],
)
def test_a_choice_left_open_is_narrowed_by_a_phrase(
    setting: str, instruction: str, feedback: str, expected: list
) -> None:
    assert goal_of(read(instruction, feedback, setting)) == expected


@pytest.mark.parametrize("said", ["Brilliant, crack on", "yes. go. faster", "copy, proceed"])
def test_approvals_in_other_words(said: str) -> None:
    env, markers = scene("simple", 0)
    plan = PLANNER.plan("Stack the blue cube on the red one, please.", env, markers)
    reading = PLANNER.read_turn(DialogueState(), said, TurnContext(env, markers, plan))
    assert reading.act.value == "approve"


def test_a_rejection_before_a_terse_instruction_replaces_the_goal() -> None:
    assert goal_of(read("0 in 1", "cancel. 3 on 4", "complex")) == [
        {"type": "on_top", "object": ["3"], "support": ["4"]}
    ]


def test_on_top_of_it_turns_a_push_next_to_an_object_into_stacking_on_it() -> None:
    assert goal_of(read("put the red cube next to the blue cube", "nooo ON TOP of it", "complex")) == [
        {"type": "on_top", "object": ["3"], "support": ["4"]}
    ]


@pytest.mark.parametrize(
    ("setting", "instruction", "follow_up", "expected"),
    [
        ("simple", "put the red cube in the blue case", "same again with the blue", [inside("4", "1")]),
        (
            "fuse_rack",
            "open holder 4 and put the fuse in it",
            "now hand it over",
            [{"type": "hand_over", "object": ["2"]}],
        ),
        ("fuse_rack", "open the middle holder", "fuse in it", [inside("2", "0")]),
    ],
)
def test_a_follow_up_after_the_plan_ran(setting: str, instruction: str, follow_up: str, expected: list) -> None:
    env, markers = scene(setting, 0)
    plan = PLANNER.plan(instruction, env, markers)
    moved = [m for lit in plan.goal.literals for ids in lit.slots().values() for m in ids]
    state = DialogueState(focus=moved, moved=moved, approved=True, executed=True)
    assert goal_of(PLANNER.read_turn(state, follow_up, TurnContext(env, markers, plan))) == expected


def test_just_the_pushes_one_way_keeps_those_only() -> None:
    assert goal_of(read("Push the blue cube forward once, then left once.", "just the forward bit")) == [
        {"type": "push", "object": ["4"], "directions": ["forward"]}
    ]


def test_a_side_alone_after_in_the_is_the_object_there() -> None:
    assert goal_of(read("open the middle holder", "and the right one too. then fuse in the right", "fuse_rack")) == [
        {"type": "drawer_open", "holder": ["0"]},
        {"type": "drawer_open", "holder": ["4"]},
        inside("2", "4"),
    ]


@pytest.mark.parametrize(
    "said", ["Ah sorry, my mistake, one in each case actually", "separate cases please", "keep them apart"]
)
def test_one_in_each_case_spreads_the_objects_over_the_cases(said: str) -> None:
    reading = read("Could you put both cubes in the red case?", said)
    assert goal_of(reading) == [
        inside("3", "2") | {"container": ["2", "1"]},
        inside("4", "2") | {"container": ["2", "1"]},
    ]
    assert reading.goal is not None and reading.goal.separate == [["3", "4"]]


def test_one_more_push_another_way_is_added_at_the_end() -> None:
    assert goal_of(read("push the blue cube left two times", "then one more time forward")) == [
        {"type": "push", "object": ["4"], "directions": ["left", "left", "forward"]}
    ]
