"""Spoken and jargon wording inside one instruction: hesitations after "and", pointing words
before a colour, grid operators' names for the fuse and its holders, "a little bit"."""

from __future__ import annotations

import pytest

from leracs.planning.symbolic import read_instruction

from .helpers import scene


def goal(setting: str, text: str) -> list[dict[str, object]]:
    env, markers = scene(setting, 0)
    return [lit.model_dump(exclude_none=True) for lit in read_instruction(text, env, markers).goal.literals]


def inside(obj: str, case: str) -> dict[str, object]:
    return {"type": "inside", "object": [obj], "container": [case]}


def push(obj: str, *directions: str) -> dict[str, object]:
    return {"type": "push", "object": [obj], "directions": list(directions)}


def test_a_hesitation_after_and_continues_the_line() -> None:
    said = "so put the green one in the blue case and, hmm, the yellow one in the red case I guess"
    assert goal("complex", said) == [inside("0", "1"), inside("5", "2")]
    assert goal("complex", "put the green one in the red, hmm, the blue case") == [inside("0", "1")]


@pytest.mark.parametrize(
    "said",
    [
        "push this red one to the right a bit and that blue one to the left a bit",
        "push the red cube right and that blue cube left",
        "push the red cube right and this blue cube left",
    ],
)
def test_a_pointing_word_before_a_colour_is_no_correction(said: str) -> None:
    assert goal("simple", said) == [push("3", "right"), push("4", "left")]


@pytest.mark.parametrize(
    ("said", "expected"),
    [
        ("seat the cartridge in 0", [inside("2", "0")]),
        ("put the fuse in pos 4", [inside("2", "4")]),
        ("seat the cartridge in one of the slots", [{"type": "inside", "object": ["2"], "container": ["0", "4"]}]),
    ],
)
def test_grid_operators_words_for_the_fuse_and_its_holders(said: str, expected: list) -> None:
    assert goal("fuse_rack", said) == expected


@pytest.mark.parametrize(
    "said", ["push the yellow rectangle a little bit to the left", "push the yellow rectangle to the left a little bit"]
)
def test_a_little_bit_is_one_push(said: str) -> None:
    assert goal("complex", said) == [push("5", "left")]


def test_position_before_a_number_then_a_place_is_a_verb() -> None:
    from leracs.planning.symbolic.lexicon import normalise

    assert normalise("position 3 in the red case") == "position 3 in the red case"
    assert normalise("rack position 0, open it").startswith("#0,")


@pytest.mark.parametrize(
    "said",
    [
        "get it to put the red cube in the red case",
        "have it put the red cube in the red case",
        "make it put the red cube in the red case",
        "tell it to put the red cube in the red case",
    ],
)
def test_a_request_about_the_robot_in_the_third_person(said: str) -> None:
    assert goal("simple", said) == [inside("3", "2")]


def test_one_per_case_after_a_placement_keeps_the_objects_apart() -> None:
    env, markers = scene("complex", 0)
    understanding = read_instruction("put both rectangles in the cases, one per case", env, markers)
    assert understanding.goal.separate == [["5", "0"]]
