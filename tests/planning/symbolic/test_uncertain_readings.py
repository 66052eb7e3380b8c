"""Readings that used to be guesses: unknown words, exclusions, relative clauses,
corrections and conditions inside one line. Each either reads the goal meant or asks."""

from __future__ import annotations

import pytest

from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.lexicon import DATA, KNOWN_WORDS, normalise, tokenize, unknown_words

from .helpers import scene

SIMPLE = scene("simple", 0)  # red cube 3, blue cube 4, red case 2, blue case 1
COMPLEX = scene("complex", 0)  # as simple, plus the yellow (5) and green (0) rectangles


def _goal(text: str, where: tuple = SIMPLE) -> list:  # type: ignore[type-arg]
    env, markers = where
    und = read_instruction(text, env, markers)
    assert not und.questions, und.questions
    return [
        (lit.type, *(sorted(v) for k, v in lit.model_dump().items() if k not in ("type",))) for lit in und.goal.literals
    ]


def _question(text: str, where: tuple = SIMPLE) -> str:  # type: ignore[type-arg]
    env, markers = where
    und = read_instruction(text, env, markers)
    assert und.questions and not und.goal.literals
    return " ".join(und.questions)


@pytest.mark.parametrize(
    ("text", "word"),
    [
        ("Put the red cube upside down in the blue case.", "upside"),
        ("Put the blue cube on the gizmo.", "gizmo"),
        ("Put the red cube into the teal case.", "teal"),
        ("Put the red cube lengthwise in the blue case.", "lengthwise"),
    ],
)
def test_an_unknown_word_in_a_request_is_asked_about_quoting_it(text: str, word: str) -> None:
    question = _question(text)
    assert f'"{word}"' in question
    assert "red cube" in question and "blue case" in question  # it names what is on the table


def test_unknown_words_in_remarks_change_nothing() -> None:
    assert _goal("Put the red cube in the blue case. My kid loves robots.") == [("inside", ["3"], ["1"])]
    assert _goal("can you give me the red one pleeeease") == [("hand_over", ["3"])]


def test_shades_are_read_as_the_colour_they_are_a_shade_of() -> None:
    assert _goal("Kindly deposit the crimson cube within the azure container.") == [("inside", ["3"], ["1"])]
    assert all(
        colour in ("red", "blue", "yellow", "green", "orange", "purple", "white", "black", "grey")
        for colour in DATA.colour_shades.shades.values()
    )


def test_every_word_of_the_lexicon_data_is_known_and_lower_case() -> None:
    for words in (DATA.function.words, DATA.grammar.words, DATA.harmless.words):
        assert all(w == w.lower() and w.isalpha() and w in KNOWN_WORDS for w in words)
    assert unknown_words(tokenize(normalise("please put the cube into the box"))) == []
    assert unknown_words(tokenize(normalise("put the cube in the zorbl"))) == ["zorbl"]


@pytest.mark.parametrize(
    ("text", "goal"),
    [
        ("Put all the cubes in the blue case except the red one.", [("inside", ["4"], ["1"])]),
        (
            "Put everything except the rectangles into the blue case.",
            [("inside", ["3"], ["1"]), ("inside", ["4"], ["1"])],
        ),
        ("Give me every rectangle except the green one.", [("hand_over", ["5"])]),
        (
            "Put all the objects apart from the cubes in the red case.",
            [("inside", ["0"], ["2"]), ("inside", ["5"], ["2"])],
        ),
    ],
)
def test_except_leaves_objects_out(text: str, goal: list) -> None:  # type: ignore[type-arg]
    assert sorted(_goal(text, COMPLEX)) == sorted(goal)


def test_an_except_that_leaves_nothing_out_is_a_question() -> None:
    assert '"except"' in _question("Put the red cube in the blue case except gently.")


@pytest.mark.parametrize(
    ("text", "goal"),
    [
        ("Give me the cube that isn't red.", [("hand_over", ["4"])]),
        ("Hand me the block which is not blue.", [("hand_over", ["3"])]),
        ("Put the bar which is green into the red case.", [("inside", ["0"], ["2"])]),
        ("Put the cube that is not blue on the green rectangle.", [("on_top", ["3"], ["0"])]),
    ],
)
def test_a_colour_in_a_relative_clause_narrows_the_noun(text: str, goal: list) -> None:  # type: ignore[type-arg]
    assert _goal(text, COMPLEX) == goal


@pytest.mark.parametrize(
    ("text", "goal"),
    [
        ("Put the red cube on the green bar, I mean the yellow bar.", [("on_top", ["3"], ["5"])]),
        ("Put the red cube in the blue case. No wait, I mean the red case.", [("inside", ["3"], ["2"])]),
        ("Put the red cube in the blue case, sorry, the red case.", [("inside", ["3"], ["2"])]),
        ("Hand me the blue cube, not the red one.", [("hand_over", ["4"])]),
    ],
)
def test_corrections_inside_one_line(text: str, goal: list) -> None:  # type: ignore[type-arg]
    assert _goal(text, COMPLEX) == goal


def test_a_condition_on_the_scene_is_a_question() -> None:
    assert "condition" in _question("If the red cube is in the blue case, take it out.")
    assert _goal("If you could, put the red cube in the blue case.") == [("inside", ["3"], ["1"])]


def test_the_other_one_excludes_the_object_of_its_kind_named_last() -> None:
    goal = _goal("Pop the red one into the blue box, then hand me the other cube.")
    assert goal == [("inside", ["3"], ["1"]), ("hand_over", ["4"])]


@pytest.mark.parametrize(
    ("text", "goal"),
    [
        ("Give me a cube, but not the blue one.", [("hand_over", ["3"])]),
        ("Hand me any cube other than the red one.", [("hand_over", ["4"])]),
        ("Put the red cube in the blue case -- scratch that, in the red case.", [("inside", ["3"], ["2"])]),
        ("cna you put the red cube on the blue cube", [("on_top", ["3"], ["4"])]),
        ("Pass me the block that's sitting on the right.", [("hand_over", ["4"])]),
    ],
)
def test_exceptions_dashes_and_swapped_letters(text: str, goal: list) -> None:  # type: ignore[type-arg]
    assert _goal(text) == goal


def test_everything_but_one_object() -> None:
    goal = _goal("Put everything but the yellow rectangle into the red case.", COMPLEX)
    assert sorted(goal) == [("inside", ["0"], ["2"]), ("inside", ["3"], ["2"]), ("inside", ["4"], ["2"])]


@pytest.mark.parametrize(
    ("text", "quoted"),
    [
        ("Put the red cube in the blue case and wiggle it.", '"wiggle"'),
        ("Hand me whichever cube is closer.", '"closer"'),
        ("Give me the blue cube, or the red one.", "or the red one"),
    ],
)
def test_what_the_rules_cannot_finish_is_asked(text: str, quoted: str) -> None:
    assert quoted in _question(text)


@pytest.mark.parametrize(
    ("text", "quoted"),
    [
        ("Put the red cube green side up in the blue case.", '"green"'),
        ("Put the red cube in the blue case with the green side up.", '"green"'),
        ("Put the red cube into the case with marker 9 in it.", "marker 9"),
        ("Put the red cube in the blue case next to marker 9.", "marker 9"),
    ],
)
def test_a_colour_or_marker_no_phrase_read_is_asked_about(text: str, quoted: str) -> None:
    assert quoted in _question(text)


def test_a_colour_that_only_rules_out_is_read() -> None:
    assert _goal("Put the red cube in the red case instead of the blue one.") == [("inside", ["3"], ["2"])]


@pytest.mark.parametrize(
    ("text", "surface", "word"),
    [("pu the red cube in the red case", "pu", "put"), ("put the red cub in the red bo", "bo", "box")],
)
def test_an_unknown_word_one_edit_from_one_word_of_the_class_expected_is_read_and_said(
    text: str, surface: str, word: str
) -> None:
    env, markers = SIMPLE
    und = read_instruction(text, env, markers)
    assert not und.questions and und.goal.literals
    assert f'reading "{surface}" as "{word}"' in und.notes


def test_an_unknown_word_one_edit_from_two_verbs_is_asked_about() -> None:
    assert "pash" in _question("pash the red cube into the red case")  # push or pass: not chosen


def test_an_action_after_a_correction_marker_replaces_the_one_before() -> None:
    assert _goal("Put the red cube in the red case, no wait, hand it to me") == [("hand_over", ["3"])]
    assert _goal("Put the red cube in the red case, no wait, also give me the blue cube") == [
        ("inside", ["3"], ["2"]),
        ("hand_over", ["4"]),
    ]


def test_by_and_an_object_is_not_sorting_by_colour() -> None:
    assert "blue" in _question("Put the red cube by the blue case")


@pytest.mark.parametrize(
    ("text", "asked"),
    [
        ("Put the red cube on the blue cube and then give it to me", "the red cube or the blue cube"),
        ("Take the red cube and the blue cube and put it in the red case", '"it"'),
        ("Put the red cube between the two cases", "where should the object go"),
        ("Give the red cube to the blue case", "hand it to you, or put it into the blue case"),
        ("Put the red cube in the red case and the blue cube next to it", "the blue cube next to it"),
    ],
)
def test_a_reading_with_two_meanings_is_asked_about(text: str, asked: str) -> None:
    assert asked in _question(text)


def test_the_other_one_after_a_destination_is_the_other_object_not_the_case() -> None:
    assert _goal("Put the red cube in the blue case and then the other one in the red case") == [
        ("inside", ["3"], ["1"]),
        ("inside", ["4"], ["2"]),
    ]


def test_distributing_between_the_cases_still_shares_them_out() -> None:
    goal = _goal("Split the cubes between the two cases")
    assert [lit[0] for lit in goal] == ["inside", "inside"]
