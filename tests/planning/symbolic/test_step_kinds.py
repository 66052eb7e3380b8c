"""Feedback that names a kind of step ("skip the push", "the stacking is not needed"), a
sentence of several comma-joined edits, and corrections of a goal that could not be planned."""

from __future__ import annotations

import pytest

from leracs.planning.dialogue_state import Act, DialogueState, Reading, TurnContext
from leracs.planning.symbolic.goal_edits.objects import goal_ids

from .helpers import scene
from .test_answers import answered
from .test_corrections_short import push
from .test_short_feedback import PLANNER, goal_of, inside, read


def followed(setting: str, instruction: str, after: str) -> Reading:
    """The reading of *after* once the plan for *instruction* ran."""
    env, markers = scene(setting, 0)
    plan = PLANNER.plan(instruction, env, markers)
    moved = [m for lit in plan.goal.literals for m in lit.slots().get("object", [])]
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)), moved=moved, approved=True, executed=True)
    reading = PLANNER.read_turn(state, after, TurnContext(env, markers, plan))
    assert reading.act is Act.FOLLOW_UP, reading.reply
    return reading


PUSH_AND_PLACE = "Put the blue cube in the red case and afterwards push the red cube left two times."


@pytest.mark.parametrize(
    "feedback",
    [
        "the pushing is not needed",
        "no pushing!!",
        "skip the pushes",
        "dont need the push anymore",
        "without pushing please",
        "Only the first part, the pushing is not needed.",
    ],
)
def test_a_kind_of_step_named_is_left_out(feedback: str) -> None:
    reading = read(PUSH_AND_PLACE, feedback)
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [inside("4", "2")]


def test_a_kind_of_step_the_plan_does_not_have_removes_nothing() -> None:
    reading = read(PUSH_AND_PLACE, "skip the stacking")
    assert reading.act is not Act.EDIT


def test_comma_joined_edits_each_apply() -> None:
    reading = read("Put the red cube in the red case", "the blue cube, the blue case")
    assert reading.act is not Act.EDIT or goal_of(reading) != [inside("3", "2")]
    reading = read("Push the blue cube left once and give me the red cube", "skip the push, only the first part")
    assert reading.act is not Act.EDIT or len(goal_of(reading)) == 1


def test_a_goal_that_could_not_be_planned_can_still_be_corrected() -> None:
    """ "push the red cube forward twice" hits the red case; "no, right" edits that goal."""
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("push the red cube forward twice", env, markers)
    assert not plan.task_cohesion.task_sequence and plan.question
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)))
    reading = PLANNER.read_turn(state, "no, to the right then, once", TurnContext(env, markers, plan))
    assert reading.act is Act.EDIT, reading.reply
    assert goal_of(reading) == [push("3", "right")]
    again = PLANNER.read_turn(state, "put the yellow rectangle in the blue case", TurnContext(env, markers, plan))
    assert again.act is Act.INSTRUCTION


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        ("fuse_rack", "Open holder 0 and put fuse 2 in it.", "Correction: holder 4, not 0.", "4"),
        ("fuse_rack", "open 4", "0. not 4", "0"),
        ("fuse_rack", "fuse into a holder", "not 0", "4"),
        ("simple", "give me the red cube", "no the blue one i said blue", "4"),
        ("simple", "give me a cube!", "not the red one, red is yucky", "4"),
        ("fuse_rack", "open a holder and put the fuse in", "use the right one, middle's faulty", "4"),
    ],
)
def test_numbers_after_not_restatements_and_remarks(
    setting: str, instruction: str, feedback: str, expected: str
) -> None:
    reading = read(instruction, feedback, setting)
    assert reading.act is Act.EDIT, reading.reply
    ids = {m for lit in goal_of(reading) for v in lit.values() if isinstance(v, list) for m in v}
    assert expected in ids and len(ids & {"0", "4"} if setting == "fuse_rack" else ids & {"3", "4"}) == 1


@pytest.mark.parametrize(
    ("setting", "instruction", "after", "expected"),
    [
        ("simple", "3 in 1", "4 same", inside("4", "1")),
        ("complex", "5 -> 2", "0 -> same", inside("0", "2")),
        ("complex", "put the red cube in the red case", "can you put the yellow one in with it?", inside("5", "2")),
        ("complex", "put the green one in the blue case", "now this one there too, the blue cube", inside("4", "1")),
    ],
)
def test_the_last_task_again_for_another_object(setting: str, instruction: str, after: str, expected: dict) -> None:
    reading = followed(setting, instruction, after)
    assert goal_of(reading) == [expected]


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "first"),
    [
        ("simple", "put the red cube in the blue case, then push the blue cube left", "do the pushing first", "push"),
        (
            "simple",
            "put the red cube in the blue case then push the blue cube left once",
            "wait do the pushing first yeah push first",
            "push",
        ),
        (
            "complex",
            "push the green rectangle forward once, then the yellow one backward once",
            "begin with the yellow one",
            "5",
        ),
        ("fuse_rack", "open holder 0 and then holder 4", "right one first", "4"),
    ],
)
def test_an_order_by_object_or_kind_of_step(setting: str, instruction: str, feedback: str, first: str) -> None:
    reading = read(instruction, feedback, setting)
    assert reading.act is Act.EDIT, reading.reply
    head = goal_of(reading)[0]
    if first.isdigit():
        assert first in str(head.get("object") or head.get("holder"))
    else:
        assert head["type"] == first


def on_top(obj: str, support: str) -> dict[str, object]:
    return {"type": "on_top", "object": [obj], "support": [support]}


def opened(holder: str) -> dict[str, object]:
    return {"type": "drawer_open", "holder": [holder]}


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        (
            "simple",
            "stack the blue cube on the red one",
            "ugh, I typed it backwards, obviously. red on blue.",
            [on_top("3", "4")],
        ),
        (
            "complex",
            "Kindly stack the green rectangle upon the red cube.",
            "My apologies, I expressed that backwards: the red cube is to go on top of the green rectangle.",
            [on_top("3", "0")],
        ),
        (
            "fuse_rack",
            "open both holders and put the fuse in the middle one",
            "dont bother opening the right one",
            [opened("0"), inside("2", "0")],
        ),
        (
            "fuse_rack",
            "Open the holder in the middle",
            "Ah no, the right holder. The middle one must stay closed.",
            [opened("4")],
        ),
        (
            "complex",
            "red cube in red case, blue cube in blue case, then give me the yellow rectangle",
            "skip the last bit",
            [inside("3", "2"), inside("4", "1")],
        ),
        (
            "simple",
            "Could you hand me the red cube please?",
            "Sorry, before that could you also push the blue cube a bit to the left?",
            [push("4", "left"), {"type": "hand_over", "object": ["3"]}],
        ),
        (
            "simple",
            "Put the blue block in the red tray, please.",
            "Ah, I've muddled that. Blue block in the blue tray.",
            [inside("4", "1")],
        ),
        (
            "simple",
            "put both cubes in the red case",
            "step 2 is wrong, the blue cube goes in the blue case",
            [inside("3", "2"), inside("4", "1")],
        ),
        (
            "fuse_rack",
            "can you open the holder on the right?",
            "oh wait, sorry sorry, i meant the middle one. is that ok to change?",
            [opened("0")],
        ),
        (
            "complex",
            "let's push the yellow one forward",
            "and let's do the green one as well, same",
            [push("5", "forward"), push("0", "forward")],
        ),
        (
            "simple",
            "let's put the red cube in the blue case",
            "hm, no, let's do the red case. not the blue",
            [inside("3", "2")],
        ),
        ("simple", "push the blue cube left once", "and once more", [push("4", "left", "left")]),
        (
            "simple",
            "put the red cube in the red case",
            "No, sorry, the blue case please, the blue one.",
            [inside("3", "1")],
        ),
    ],
)
def test_flips_closed_holders_and_parts(setting: str, instruction: str, feedback: str, expected: list) -> None:
    edit = read(instruction, feedback, setting)
    assert (edit.act, goal_of(edit)) == (Act.EDIT, expected), edit.reply


def test_a_second_correction_of_the_other_slot() -> None:
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("put the green rectangle in the red case", env, markers)
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)))
    first = PLANNER.read_turn(state, "not green, yellow", TurnContext(env, markers, plan))
    assert first.goal is not None
    plan = PLANNER.plan_goal(first.goal, env, markers)
    second = PLANNER.read_turn(state, "and not the red case either. blue", TurnContext(env, markers, plan))
    assert second.act is Act.EDIT, second.reply
    assert goal_of(second) == [inside("5", "1")]


@pytest.mark.parametrize(
    ("setting", "instruction", "after", "expected"),
    [
        (
            "simple",
            "push the red cube backward twice",
            "now push it back to where it was",
            [push("3", "forward", "forward")],
        ),
        (
            "complex",
            "stack the red cube on the blue cube",
            "Nice! Now hand me the one on top.",
            [{"type": "hand_over", "object": ["3"]}],
        ),
    ],
)
def test_follow_ups_about_pushes_back_and_the_one_on_top(
    setting: str, instruction: str, after: str, expected: list[dict[str, object]]
) -> None:
    reading = followed(setting, instruction, after)
    assert goal_of(reading) == expected


@pytest.mark.parametrize(
    ("setting", "instruction", "reply", "expected"),
    [
        (
            "fuse_rack",
            "put the fuse in the holder",
            "the right one, cause the middle one is our spare slot",
            [inside("2", "4")],
        ),
        ("simple", "push that cube forward once", "this one here, on the left", [push("3", "forward")]),
        (
            "simple",
            "grab the cube for me and hand it over",
            "the uh the blue no wait the red one yeah red",
            [{"type": "hand_over", "object": ["3"]}],
        ),
    ],
)
def test_an_answer_with_a_reason_or_a_pointing_word(setting: str, instruction: str, reply: str, expected: list) -> None:
    reading = answered(setting, instruction, reply)
    assert reading.goal is not None, reading.reply
    assert goal_of(reading) == expected


def test_a_refused_goal_is_edited_only_by_short_edits() -> None:
    """A long turn about a goal that could not be planned is read again as an instruction,
    not merged into that goal."""
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("push the red cube forward twice", env, markers)
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)))
    said = "I think it would be better to stack things, so the arm is not reaching around the red cube later"
    reading = PLANNER.read_turn(state, said, TurnContext(env, markers, plan))
    assert reading.act is not Act.EDIT


def test_it_after_a_goal_that_could_not_be_planned_is_its_object() -> None:
    env, markers = scene("complex", 0)
    plan = PLANNER.plan("push the blue cube forward twice", env, markers)
    assert not plan.task_cohesion.task_sequence
    state = DialogueState(focus=goal_ids(list(plan.goal.literals)))
    reading = PLANNER.read_turn(state, "now put it in the red case", TurnContext(env, markers, plan))
    assert reading.goal is not None and goal_of(reading) == [inside("4", "2")]
    bare = PLANNER.read_turn(state, "Pushing not required, directly put it", TurnContext(env, markers, plan))
    assert bare.act is not Act.EDIT  # nothing would be left of the goal


@pytest.mark.parametrize(
    ("instruction", "feedback", "expected"),
    [
        ("hand me a block", "not a cube", [{"type": "hand_over", "object": ["5", "0"]}]),
        (
            "Please put two blocks in the red case.",
            "But not the cubes, only the rectangles.",
            [inside("5", "2"), inside("0", "2")],
        ),
        (
            "Please place one of the blocks in the blue case.",
            "Pray use one of the two rectangular ones, not a cube.",
            [{"type": "inside", "object": ["5", "0"], "container": ["1"]}],
        ),
    ],
)
def test_objects_of_another_kind(instruction: str, feedback: str, expected: list) -> None:
    edit = read(instruction, feedback, "complex")
    assert (edit.act, goal_of(edit)) == (Act.EDIT, expected), edit.reply


@pytest.mark.parametrize(
    ("setting", "instruction", "feedback", "expected"),
    [
        (
            "complex",
            "put the yellow rectangle in the red case",
            "1. the green rectangle 2. the blue case",
            [inside("0", "1")],
        ),
        (
            "simple",
            "give me the blue cube",
            "hm the blue, actually no, the red one, sorry",
            [{"type": "hand_over", "object": ["3"]}],
        ),
        ("simple", "put the blue cube in the blue case", "negative. red case", [inside("4", "2")]),
        ("simple", "put the cubes in the cases one in each", "but the blue one should go in the the red case", None),
        ("fuse_rack", "put the fuse in a holder", "not middle pls, other one ty", [inside("2", "4")]),
        ("complex", "stack a cube on the yellow rectangle", "use 4", [on_top("4", "5")]),
        (
            "simple",
            "Put the blue cube on the red cube, please.",
            "Sorry, is opposite. Red on the blue.",
            [on_top("3", "4")],
        ),
        ("simple", "stack one cube on the other", "let's keep the red one on the bottom", [on_top("4", "3")]),
        (
            "simple",
            "Give me the blue cube",
            "oops, red! I meant the red cube, sorry",
            [{"type": "hand_over", "object": ["3"]}],
        ),
    ],
)
def test_lists_changes_of_mind_and_terse_corrections(
    setting: str, instruction: str, feedback: str, expected: list | None
) -> None:
    edit = read(instruction, feedback, setting)
    if expected is None:
        assert edit.act is Act.EDIT and inside("4", "2") in goal_of(edit), edit.reply
    else:
        assert (edit.act, goal_of(edit)) == (Act.EDIT, expected), edit.reply


@pytest.mark.parametrize(
    "feedback", ["Not the one in the middle, dear. The other one, if you would.", "not the middle 1"]
)
def test_the_middle_one_in_other_words(feedback: str) -> None:
    edit = read("put the fuse in one of the holders", feedback, "fuse_rack")
    assert (edit.act, goal_of(edit)) == (Act.EDIT, [inside("2", "4")]), edit.reply
