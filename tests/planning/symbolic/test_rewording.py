"""Spanish words of a speaker who mixes languages, shares of the way in per cent, and
"put in the fuse" as "put the fuse in"."""

from __future__ import annotations

import pytest

from leracs.planning.goal import Beside, DrawerOpen, HandOver, Inside, OnTop, Push, PushToward
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.rewording import in_english

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


def test_spanish_nouns_before_their_colour_are_put_in_the_english_order() -> None:
    assert in_english("Dame el cubo azul, por favor") == "give me the blue cube, please"


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "Pon el cubo rojo en la caja azul, gracias.", [Inside(object="3", container="1")]),
        (COMPLEX, "Dame la pieza amarilla, por favor.", [HandOver(object="5")]),
        (COMPLEX, "push 3 toward 5, 50%", [PushToward(object="3", target="5", fraction=0.5)]),
        (
            FUSE,
            "Open the middle holder and put in the fuse.",
            [DrawerOpen(holder="0"), Inside(object="2", container="0")],
        ),
    ],
)
def test_reworded(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            COMPLEX,
            "Push the blue cube fifteen centimetres towards the robot.",
            [Push(object="4", directions=["backward"] * 3)],
        ),
        (COMPLEX, "shove blue cube back toward you one notch", [Push(object="4", directions=["backward"])]),
        (COMPLEX, "push grn 1 step lft thx", [Push(object="0", directions=["left"])]),
        (COMPLEX, "End result: blue cube stacked on the green rectangle.", [OnTop(object="4", support="0")]),
        (
            SIMPLE,
            "Tell the robot to push the red cube forward twice and the blue one backward once.",
            [Push(object="3", directions=["forward", "forward"]), Push(object="4", directions=["backward"])],
        ),
    ],
)
def test_counts_units_and_frames(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (FUSE, "Note for Sam: open the middle holder.", [DrawerOpen(holder="0")]),
        (SIMPLE, "For the night shift: get the robot to give me the red cube.", [HandOver(object="3")]),
        (SIMPLE, "Lena, the robot should put the red cube in the blue case.", [Inside(object="3", container="1")]),
        (FUSE, "The fuse is to be handed to the technician.", [HandOver(object="2")]),
        (SIMPLE, "Red cube, blue case.", [Inside(object="3", container="1")]),
    ],
)
def test_notes_to_a_colleague(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "Make the red cube in the red case, yes?", [Inside(object="3", container="2")]),
        (
            FUSE,
            "Open the holder in the middle and then make the fuse inside.",
            [DrawerOpen(holder="0"), Inside(object="2", container="0")],
        ),
        (COMPLEX, "Hand me the short chunky red one.", [HandOver(object="3")]),
        (COMPLEX, "Put the long yellow stick into the blue box.", [Inside(object="5", container="1")]),
        (COMPLEX, "make a tower of the cubes", [OnTop(object=["3", "4"], support=["3", "4"])]),
    ],
)
def test_make_as_put_and_shape_words(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "Take the little red thing and drop it into the blue box.", [Inside(object="3", container="1")]),
        (
            SIMPLE,
            "Put the red cube on the blue cube and then the whole thing left alone.",
            [OnTop(object="3", support="4")],
        ),
        (SIMPLE, "Because I need the blue block, please hand it to me.", [HandOver(object="4")]),
    ],
)
def test_reasons_and_remarks(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            SIMPLE,
            "Put the second cube, the one on the right, in the first case, the one on the left.",
            [Inside(object="4", container="2")],
        ),
        (SIMPLE, "The red block, the one on the left, belongs in the blue case.", [Inside(object="3", container="1")]),
        (
            FUSE,
            "Open the second holder, the one furthest to the right, and put the fuse there.",
            [DrawerOpen(holder="4"), Inside(object="2", container="4")],
        ),
        (
            SIMPLE,
            "Put the red cube in the red case. Put the blue cube there too.",
            [Inside(object="3", container="2"), Inside(object="4", container="2")],
        ),
    ],
)
def test_places_said_again_and_there(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Give me a cube, the blue one.", [HandOver(object="4")]),
        ("Give me a cube, the blue one I guess.", [HandOver(object="4")]),
        ("Put the cube, the red one, in the blue case.", [Inside(object="3", container="1")]),
        ("Put the blue cube into the red case (the case on the left).", [Inside(object="4", container="2")]),
    ],
)
def test_a_colour_said_again_in_an_aside(text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *SIMPLE).goal.literals == expected


def test_a_colour_said_again_that_differs_is_asked_about() -> None:
    understanding = read_instruction("Give me the red cube, the blue one.", *SIMPLE)
    assert understanding.questions and not understanding.goal.literals


def test_there_with_no_container_named_is_still_asked_about() -> None:
    understanding = read_instruction("put the red cube there", *SIMPLE)
    assert understanding.questions and not understanding.goal.literals


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            FUSE,
            "Slide open the drawer on the right and put the small fuse piece inside.",
            [DrawerOpen(holder="4"), Inside(object="2", container="4")],
        ),
        (
            SIMPLE,
            "robot push the blue cube to the left uh three times three times to the left period",
            [Push(object="4", directions=["left"] * 3)],
        ),
        (
            SIMPLE,
            "push the blue cube left twice and then left once",
            [Push(object="4", directions=["left"] * 2), Push(object="4", directions=["left"])],
        ),
    ],
)
def test_dictation(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (COMPLEX, "yelow rect n2 red case pls", [Inside(object="5", container="2")]),
        (SIMPLE, "giv me a cube, either 1 is fine", [HandOver(object=["3", "4"])]),
        (FUSE, "fuse -> middle holdr pls (open it 1st)", [DrawerOpen(holder="0"), Inside(object="2", container="0")]),
        (
            COMPLEX,
            "push the green rectangle a little way toward the blue cube, say a quarter of the way",
            [PushToward(object="0", target="4", fraction=0.25)],
        ),
    ],
)
def test_texting_and_hedged_measures(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert sorted(map(repr, read_instruction(text, *setting).goal.literals)) == sorted(map(repr, expected))


def test_a_side_said_after_a_place_with_a_colour_in_the_owner() -> None:
    text = "It is requested that the yellow rectangle be pushed next to the red cube, on the red cube's left."
    assert read_instruction(text, *COMPLEX).goal.literals == [Beside(object="5", target="3", side="left")]


def test_wondering_aloud_asks_for_nothing() -> None:
    text = "I wonder if the blue cube would stay on the yellow rectangle... put the blue cube on the yellow rectangle."
    assert read_instruction(text, *COMPLEX).goal.literals == [OnTop(object="4", support="5")]


def test_left_of_an_object_is_the_nearest_on_that_side() -> None:
    understanding = read_instruction("Push the one just left of the blue cube two steps forward.", *COMPLEX)
    assert understanding.goal.literals == [Push(object="0", directions=["forward", "forward"])]
    assert read_instruction("Give me the cube right of the yellow rectangle.", *COMPLEX).goal.literals == [
        HandOver(object="4")
    ]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("I wonder if you could put the red cube in the blue case.", [Inside(object="3", container="1")]),
        ("I wonder whether you could hand me the blue cube.", [HandOver(object="4")]),
    ],
)
def test_i_wonder_if_you_could_is_a_request(text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *SIMPLE).goal.literals == expected


def test_a_reason_that_asks_for_an_action_is_asked_about() -> None:
    understanding = read_instruction("since the red case is full put the red cube in the blue case", *SIMPLE)
    assert understanding.questions and not understanding.goal.literals


def test_a_direction_said_again_with_its_own_count_is_another_push() -> None:
    literals = read_instruction("push the blue cube forward once forward once", *SIMPLE).goal.literals
    assert literals == [Push(object="4", directions=["forward", "forward"])]


@pytest.mark.parametrize(
    ("text", "directions"),
    [
        ("push the red cube left, left, left", ["left", "left", "left"]),
        ("push the red cube left left", ["left", "left"]),
        ("push the red cube left, then give me the blue cube", ["left"]),
    ],
)
def test_a_direction_said_again_after_a_comma_is_one_more_push(text: str, directions: list[str]) -> None:
    env, markers = SIMPLE
    literals = read_instruction(text, env, markers).goal.literals
    assert isinstance(literals[0], Push) and literals[0].directions == directions
