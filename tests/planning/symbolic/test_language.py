"""Language -> goal: the thesis instructions, persona phrasing, references, refusals."""

from __future__ import annotations

import pytest

from leracs.planning.goal import (
    AtPositionOf,
    Beside,
    DrawerOpen,
    HandOver,
    Hold,
    Inside,
    OnTable,
    OnTop,
    Push,
    PushToward,
)
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.lexicon import normalise, tokenize

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


def goal_of(text: str, setting: tuple = SIMPLE):  # type: ignore[no-untyped-def, type-arg]
    understanding = read_instruction(text, *setting)
    return understanding


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "Give me one of the blocks.", [HandOver(object=["3", "4"])]),
        (SIMPLE, "Sort one of the blocks in one of the cases.", [Inside(object=["3", "4"], container=["2", "1"])]),
        (SIMPLE, "Place one of the blocks on top of the other blocks.", [OnTop(object=["3", "4"], support=["3", "4"])]),
        (
            SIMPLE,
            "Push one of the blocks to the position of the other block.",
            [AtPositionOf(object=["3", "4"], target=["3", "4"])],
        ),
        (
            SIMPLE,
            "Sort the blocks in the cases by color.",
            [Inside(object="3", container="2"), Inside(object="4", container="1")],
        ),
        (SIMPLE, "Give me the red block.", [HandOver(object="3")]),
        (SIMPLE, "Sort the blue block in the red case.", [Inside(object="4", container="2")]),
        (SIMPLE, "Place the blue block on top of the red block.", [OnTop(object="4", support="3")]),
        (SIMPLE, "Push the red block to the position of the blue block.", [AtPositionOf(object="3", target="4")]),
        (
            SIMPLE,
            "Sort the red block in the red case and the blue block in the blue case.",
            [Inside(object="3", container="2"), Inside(object="4", container="1")],
        ),
        (COMPLEX, "Give me one of the rectangles.", [HandOver(object=["5", "0"])]),
        (
            COMPLEX,
            "Sort the rectangles in the blue case.",
            [Inside(object="5", container="1"), Inside(object="0", container="1")],
        ),
        (COMPLEX, "Place the red block on top of the yellow rectangle.", [OnTop(object="3", support="5")]),
        (
            COMPLEX,
            "Push the blue block to the position of the yellow rectangle.",
            [AtPositionOf(object="4", target="5")],
        ),
        (
            COMPLEX,
            "Sort the blocks in the cases by color.",
            [Inside(object="3", container="2"), Inside(object="4", container="1")],
        ),
    ],
)
def test_thesis_instructions(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    understanding = read_instruction(text, *setting)
    assert not understanding.questions and not understanding.refusals
    assert understanding.goal.literals == expected


def test_each_in_a_separate_case() -> None:
    text = "Sort the blocks in the cases by color and the rectangles in each a separate case."
    goal = read_instruction(text, *COMPLEX).goal
    assert goal.literals == [
        Inside(object="3", container="2"),
        Inside(object="4", container="1"),
        Inside(object="5", container=["2", "1"]),
        Inside(object="0", container=["2", "1"]),
    ]
    assert goal.separate == [["5", "0"]]


def test_fuse_rack_instruction_opens_every_holder_and_uses_the_middle_one() -> None:
    text = "Can you prepare the fuse holders and then place the dummy fuse in the middle holder"
    goal = read_instruction(text, *FUSE).goal
    assert goal.literals == [DrawerOpen(holder="0"), DrawerOpen(holder="4"), Inside(object="2", container="0")]


def test_middle_needs_positions() -> None:
    env, _ = FUSE
    understanding = read_instruction("place the dummy fuse in the middle holder", env, None)
    assert not understanding.goal.literals
    assert "middle holder" in understanding.questions[0]


@pytest.mark.parametrize(
    ("text", "said"),
    [
        (
            "Hey robot, can you please give me the red block with the number '1' on it? Pretty please",
            "marker 1 is the blue case",
        ),
        ("give me the red cube (marker_id: 5)", "there is no marker 5"),
        ("give me the red cube (marker_id: 4)", "marker 4 is the blue cube"),
    ],
)
def test_a_wrong_marker_id_is_resolved_from_the_description_and_reported(text: str, said: str) -> None:
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == [HandOver(object="3")]
    assert any(said in note and "marker 3" in note for note in understanding.notes)


def test_marker_ids_alone_and_kind_numbers() -> None:
    for text in ("put marker 3 in marker 2", "put block 3 in case 2", "put the cube (id 3) into the box (#2)"):
        assert read_instruction(text, *SIMPLE).goal.literals == [Inside(object="3", container="2")], text


def test_persona_contradicting_case_ids() -> None:
    text = (
        "Robot, can you please place the red cube (marker_id: 3) in the red case (marker_id: 1) and the "
        "blue cube (marker_id: 4) in the blue case (marker_id: 2)?"
    )
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == [Inside(object="3", container="2"), Inside(object="4", container="1")]
    assert len(understanding.notes) == 2


@pytest.mark.parametrize(
    "text",
    [
        "Give me the block",
        "put the red cube in the box",
        "give me the block (marker 2)",
        "Put the cube in the case of the same color",
    ],
)
def test_ambiguous_references_ask_and_plan_nothing(text: str) -> None:
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == []
    assert understanding.questions and "?" in understanding.questions[0]


@pytest.mark.parametrize(
    ("text", "word"),
    [
        ("crush the red cube", "crush"),
        ("rotate the blue cube 180 degrees", "rotate"),
        ("Make a full rotation with the red cube", "rotate"),
        ("fly to the moon", "fly"),
        ("open the red case", "only open fuse holders"),
        ("move the red cube to the edge of the table", "spot on the table"),
    ],
)
def test_impossible_actions_are_refused_never_turned_into_steps(text: str, word: str) -> None:
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == []
    assert any(word in q for q in understanding.questions), understanding.questions


def test_a_refused_part_leaves_the_rest() -> None:
    text = (
        "Please pick up the blue cube (marker_id: 4), rotate it 180 degrees, and then place it inside the "
        "blue case (marker_id: 1)."
    )
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == [Inside(object="4", container="1")]
    assert understanding.refusals == ['I cannot rotate objects, so I left out "rotate it 180 degrees"']


def test_typos_emoticons_and_politeness() -> None:
    text = "Hey robot, plase put teh bleu cbue in the blu caes :) 😀 Thanks!! ;-)"
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == [Inside(object="4", container="1")]
    assert not understanding.questions


def test_filler_sentences_are_ignored() -> None:
    text = (
        "Alright robot, let's see if you can handle this. Pick up the red cube (marker_id: 3), bring it to me, "
        "but make sure you don't bump into anything or drop it. I'm watching closely for any mistakes."
    )
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == [HandOver(object="3")]
    assert not understanding.questions and not understanding.refusals


def test_several_sentences_and_pronouns() -> None:
    text = "Take the red block. Put it in the blue case. Then give me the blue block."
    assert read_instruction(text, *SIMPLE).goal.literals == [Inside(object="3", container="1"), HandOver(object="4")]
    text = "Robot, can you put the red block on the table and then put the blue block on top of it to make a tower?"
    assert read_instruction(text, *SIMPLE).goal.literals == [OnTable(object="3"), OnTop(object="4", support="3")]


def test_vice_versa_and_swaps() -> None:
    assert read_instruction("Put the red cube in the blue case and vice versa", *SIMPLE).goal.literals == [
        Inside(object="3", container="1"),
        Inside(object="4", container="2"),
    ]
    swap = [AtPositionOf(object="3", target="4"), AtPositionOf(object="4", target="3")]
    assert read_instruction("Swap the red and the blue cube", *SIMPLE).goal.literals == swap
    text = "Move the red cube to the exact spot where the blue cube is, and place the blue cube where the red cube was."
    assert read_instruction(text, *SIMPLE).goal.literals == swap


def test_pushes_with_counts_and_fractions() -> None:
    assert read_instruction("push the red cube twice to the right", *SIMPLE).goal.literals == [
        Push(object="3", directions=["right", "right"])
    ]
    assert read_instruction("push the red cube 10 cm forward", *SIMPLE).goal.literals == [
        Push(object="3", directions=["forward", "forward"])
    ]
    assert read_instruction("nudge the blue cube halfway to the red cube", *SIMPLE).goal.literals == [
        PushToward(object="4", target="3", fraction=0.5)
    ]
    vague = read_instruction("push the red cube towards the blue cube", *SIMPLE)
    assert not vague.goal.literals and "how far" in vague.questions[0].lower()


def test_stacking_phrases() -> None:
    assert read_instruction("build a tower with the blue block on top", *SIMPLE).goal.literals == [
        OnTop(object="4", support=["3"])
    ]
    # either on the other: the planner picks the cheaper
    assert read_instruction("stack the blocks", *SIMPLE).goal.literals == [OnTop(object=["3", "4"], support=["3", "4"])]


def test_a_pick_alone_holds_and_a_pick_before_work_is_absorbed() -> None:
    assert read_instruction("pick up the red cube", *SIMPLE).goal.literals == [Hold(object="3")]
    assert read_instruction("pick up the red cube and hand it to me", *SIMPLE).goal.literals == [HandOver(object="3")]


def test_a_yellow_block_is_the_yellow_rectangle_when_there_is_no_yellow_cube() -> None:
    assert read_instruction("put the yellow block on the green block", *COMPLEX).goal.literals == [
        OnTop(object="5", support="0")
    ]


@pytest.mark.parametrize(
    ("text", "tokens"),
    [
        ("the red cube (marker_id: 3)", ["the", "red", "cube", "#3"]),
        ('the red block with the number "1" on it', ["the", "red", "block", "#1"]),
        ("block 4 and case 1", ["block", "#4", "and", "case", "#1"]),
        ("the cube 2 times to the right", ["the", "cube", "2", "times", "to", "the", "right"]),
        ("put the blokcs in the caess :D", ["put", "the", "block", "in", "the", "case"]),
        ("don't move it", ["do", "not", "move", "it"]),
    ],
)
def test_tokens(text: str, tokens: list[str]) -> None:
    assert [t.text for t in tokenize(normalise(text))] == tokens


def test_towers_from_the_blocks() -> None:
    # Thesis Fig. 17: "blocks" are the cubes and the rectangles when the cubes alone are too few.
    pool = ["3", "4", "5", "0"]
    for text in ("Build two towers from the blocks", "make two towers", "stack the blocks into two towers"):
        understanding = read_instruction(text, *COMPLEX)
        assert understanding.goal.literals == [OnTop(object=pool, support=pool)] * 2, text
        assert understanding.goal.separate == [pool]
    asked = read_instruction("Build two towers from the blocks", *SIMPLE)
    assert asked.goal.literals == [] and "at most 1 tower" in asked.questions[0]
    for text in ("stack all blocks", "make a tower of the red and blue block", "build a tower"):
        assert read_instruction(text, *SIMPLE).goal.literals == [OnTop(object=["3", "4"], support=["3", "4"])], text


def test_towers_of_named_objects_and_onto_several_supports() -> None:
    assert read_instruction(
        "make a tower of the red cube, the green rectangle and the blue cube", *COMPLEX
    ).goal.literals == [
        OnTop(object="0", support="3"),
        OnTop(object="4", support="0"),
    ]
    # One tower of everything: the rectangles at the bottom.
    assert read_instruction("make one tower out of all the objects", *COMPLEX).goal.literals == [
        OnTop(object="0", support="5"),
        OnTop(object="3", support="0"),
        OnTop(object="4", support="3"),
    ]
    cubes_on_rectangles = read_instruction("put the cubes on the rectangles", *COMPLEX).goal
    assert cubes_on_rectangles.literals == [
        OnTop(object="3", support=["5", "0"]),
        OnTop(object="4", support=["5", "0"]),
    ]
    assert cubes_on_rectangles.separate == [["3", "4"]]
    assert read_instruction("put the red and the blue cube on the yellow rectangle", *COMPLEX).goal.literals == [
        OnTop(object="3", support="5"),
        OnTop(object="4", support="3"),
    ]


@pytest.mark.parametrize(
    ("text", "side"),
    [
        ("push the red cube next to the blue cube", None),
        ("put the red cube beside the blue cube", None),
        ("put the red cube in front of the blue cube", "forward"),
        ("move the red cube behind the blue cube", "backward"),
        ("push the red cube to the left of the blue cube", "left"),
        ("slide the red cube on the right side of the blue cube", "right"),
    ],
)
def test_places_beside_an_object_are_pushes(text: str, side: str | None) -> None:
    understanding = read_instruction(text, *SIMPLE)
    assert understanding.goal.literals == [Beside(object="3", target="4", side=side)]
    assert understanding.questions == []
