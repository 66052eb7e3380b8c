"""References by place, size and order: reading the words, ranking by the marker map, ties."""

from __future__ import annotations

import numpy as np
import pytest

from leracs.planning.goal import HandOver, Inside, OnTop
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.lexicon import normalise, tokenize
from leracs.planning.symbolic.phrases import parse_np
from leracs.planning.symbolic.spatial import POSITION_TIE_M, Qualifier, rank
from leracs.robot.markers import MarkerInfo
from leracs.scene.layout import ObjectKind

from .helpers import scene

SIMPLE = scene("simple", 0)  # red cube 3 and red case 2 on the left (+y), blue ones on the right
COMPLEX = scene("complex", 0)  # as simple, plus the yellow (5, left) and green (0) rectangles
SIMPLE_1 = scene("simple", 1)  # red cube 3 nearer the robot than the blue cube 4; cases 2.8 cm apart in y


def _cube(x: float, y: float, height_m: float = 0.045) -> MarkerInfo:
    return MarkerInfo("", np.array([x, y, height_m]), 0.0, ObjectKind.CUBE, (0.045, 0.045, height_m))


def test_rank_keeps_every_candidate_within_the_tolerance() -> None:
    markers = {"a": _cube(0.4, 0.20), "b": _cube(0.4, 0.20 - POSITION_TIE_M / 2), "c": _cube(0.4, -0.1)}
    assert rank([Qualifier("y", True)], ["a", "b", "c"], markers) == ["a", "b"]
    assert rank([Qualifier("y", False)], ["a", "b", "c"], markers) == ["c"]
    # a second qualifier breaks the tie the first one left
    markers["b"] = _cube(0.5, 0.19)
    assert rank([Qualifier("y", True), Qualifier("x", True)], ["a", "b", "c"], markers) == ["b"]


def test_rank_by_size_order_and_distance() -> None:
    markers = {"a": _cube(0.4, 0.2), "b": _cube(0.5, 0.0, 0.09), "c": _cube(0.6, -0.2)}
    assert rank([Qualifier("height", True)], ["a", "b", "c"], markers) == ["b"]
    assert sorted(rank([Qualifier("volume", False)], ["a", "b", "c"], markers)) == ["a", "c"]  # a tie
    assert rank([Qualifier("y", True, rank=2)], ["a", "b", "c"], markers) == ["b"]
    assert rank([Qualifier("y", True, rank=-1)], ["a", "b", "c"], markers) == ["c"]
    near_c = Qualifier("distance", False, anchor_ids=["c"])
    assert rank([near_c], ["a", "b", "c"], markers) == ["b"]  # the anchor itself is not a candidate


@pytest.mark.parametrize(
    ("text", "measure", "most", "anchored"),
    [
        ("the cube on the left", "y", True, False),
        ("the rightmost case", "y", False, False),
        ("the one closest to me", "x", False, False),
        ("the case furthest from you", "x", True, False),
        ("the block that is furthest away", "x", True, False),
        ("the block next to the red case", "distance", False, True),
        ("the biggest block", "volume", True, False),
        ("the tallest one", "height", True, False),
        ("the object furthest to the right", "y", False, False),
    ],
)
def test_place_words_are_read_into_the_noun_phrase(text: str, measure: str, most: bool, anchored: bool) -> None:
    tokens = tokenize(normalise(text))
    np_, end = parse_np(tokens, 0)
    assert np_ is not None and end == len(tokens)
    assert [(q.measure, q.most) for q in np_.places] == [(measure, most)]
    assert (np_.places[0].anchor is not None) is anchored


def test_a_side_after_a_placing_verbs_object_is_its_destination() -> None:
    tokens = tokenize(normalise("put the cube on the left"))
    np_, end = parse_np(tokens, 1)
    assert np_ is not None and not np_.places and end == 3
    tokens = tokenize(normalise("put the cube on the left into the red case"))
    np_, end = parse_np(tokens, 1)
    assert np_ is not None and [q.measure for q in np_.places] == ["y"] and tokens[end].text == "into"


@pytest.mark.parametrize(
    ("setting", "text", "expected", "said"),
    [
        (SIMPLE, "Give me the cube on the left.", [HandOver(object=["3"])], "on your left"),
        (
            SIMPLE,
            "Put the right cube into the case next to the red cube.",
            [Inside(object=["4"], container=["2"])],
            "on your right",
        ),
        (SIMPLE_1, "Hand me the block closest to me.", [HandOver(object=["3"])], "closest to you"),
        (
            SIMPLE_1,
            "Put the blue cube in the case furthest from you.",
            [Inside(object=["4"], container=["1"])],
            "furthest from you",
        ),
        (COMPLEX, "Give me the tallest one on the left.", [HandOver(object=["5"])], "the tallest, on your left"),
        (
            COMPLEX,
            "Put the red cube on the rectangle next to it.",
            [OnTop(object=["3"], support=["5"])],
            "next to the red cube",
        ),
        (COMPLEX, "Give me the second rectangle from the left.", [HandOver(object=["0"])], "second from the left"),
    ],
)
def test_the_reply_names_the_object_chosen(setting, text, expected, said) -> None:  # type: ignore[no-untyped-def]
    understanding = read_instruction(text, *setting)
    assert understanding.goal.literals == expected, understanding.questions
    assert any(said in note for note in understanding.notes), understanding.notes


@pytest.mark.parametrize(
    ("setting", "text", "named"),
    [
        (SIMPLE, "Give me the biggest block.", ["red cube", "blue cube"]),  # equal cubes
        (SIMPLE, "Give me the one closest to me.", ["red cube", "blue cube"]),  # both at x = 0.40 m
        (SIMPLE_1, "Put the blue cube in the case on the left.", ["red case", "blue case"]),  # 2.8 cm apart
    ],
)
def test_a_tie_is_a_question_naming_the_candidates(setting, text, named) -> None:  # type: ignore[no-untyped-def]
    understanding = read_instruction(text, *setting)
    assert not understanding.goal.literals
    question = " ".join(understanding.questions)
    assert all(name in question for name in named), question


@pytest.mark.parametrize(
    ("setting", "text", "expected", "said"),
    [
        (
            COMPLEX,
            "Hand me the piece between the yellow rectangle and the blue cube.",
            [HandOver(object=["0"])],
            "between the yellow rectangle (marker 5) and the blue cube (marker 4)",
        ),
        (
            SIMPLE,
            "The cube in front of the blue case, put it in the red case.",
            [Inside(object=["4"], container=["2"])],
            "in front of the blue case",
        ),
        (
            SIMPLE,
            "The box behind the red cube: put the blue cube in there.",
            [Inside(object=["4"], container=["2"])],
            "behind the red cube",
        ),
        (COMPLEX, "The third one from the left, hand it to me.", [HandOver(object=["0"])], "third from the left"),
    ],
)
def test_a_place_phrase_said_first_stands_for_it_later(setting, text, expected, said) -> None:  # type: ignore[no-untyped-def]
    understanding = read_instruction(text, *setting)
    assert understanding.goal.literals == expected, understanding.questions
    assert any(said in note for note in understanding.notes), understanding.notes


def test_between_needs_an_object_that_lies_between() -> None:
    markers = {"a": _cube(0.4, 0.2), "b": _cube(0.4, 0.0), "c": _cube(0.4, -0.2), "d": _cube(0.6, 0.3)}
    between = Qualifier("between", False, anchor_ids=["a", "c"])
    assert rank([between], ["b", "d"], markers) == ["b"]
    assert rank([Qualifier("between", False, anchor_ids=["a", "b"])], ["c", "d"], markers) == []


def test_whatever_is_there_and_a_relative_clause_with_also() -> None:
    assert read_instruction("Hand me whatever is sitting in front of the blue case.", *SIMPLE).goal.literals == [
        HandOver(object=["4"])
    ]
    said = "The red cube you must put in the box which is also red, yes?"
    assert read_instruction(said, *SIMPLE).goal.literals == [Inside(object=["3"], container=["2"])]
