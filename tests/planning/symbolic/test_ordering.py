"""Steps in the order they are done, and pushes said with where they stop."""

from __future__ import annotations

import pytest

from leracs.planning.goal import Beside, DrawerOpen, HandOver, Inside, OnTop, Push
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            "complex",
            "Give me the green rectangle, but only after the yellow one has gone into the blue case.",
            [Inside(object=["5"], container=["1"]), HandOver(object=["0"])],
        ),
        (
            "simple",
            "Stack the red cube on the blue one, but before you do, push the blue cube one step back.",
            [Push(object=["4"], directions=["backward"]), OnTop(object=["3"], support=["4"])],
        ),
        (
            "simple",
            "before you hand me the blue one, put the red one in its case",
            [Inside(object=["3"], container=["2"]), HandOver(object=["4"])],
        ),
        (
            "complex",
            "give me the green rectangle once the yellow one is in the blue case",
            [Inside(object=["5"], container=["1"]), HandOver(object=["0"])],
        ),
        (
            "simple",
            "Put the red cube in the red case. Before that, push the blue cube left.",
            [Push(object=["4"], directions=["left"]), Inside(object=["3"], container=["2"])],
        ),
        (
            "simple",
            "put the red cube in the red case, after that push the blue cube left",
            [Inside(object=["3"], container=["2"]), Push(object=["4"], directions=["left"])],
        ),
        (
            "fuse_rack",
            "insert the fuse into holder 0 after opening it",
            [DrawerOpen(holder=["0"]), Inside(object=["2"], container=["0"])],
        ),
    ],
)
def test_steps_are_done_in_the_order_meant(setting: str, text: str, expected: list[object]) -> None:
    understanding = read_instruction(text, *scene(setting, 0))
    assert understanding.goal.literals == expected, understanding.questions


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "Push the green rectangle right until it's up against the blue cube.",
            Beside(object=["0"], target=["4"], side="left"),
        ),
        (
            "push the red cube right until it touches the yellow rectangle",
            Beside(object=["3"], target=["5"], side="left"),
        ),
        ("push the blue cube forward until it hits the blue case", Beside(object=["4"], target=["1"], side="backward")),
        ("push the block on the left until it's next to the block on the right", Beside(object=["3"], target=["4"])),
    ],
)
def test_a_push_until_it_touches_ends_beside_on_the_side_it_comes_from(text: str, expected: Beside) -> None:
    understanding = read_instruction(text, *scene("complex", 0))
    assert understanding.goal.literals == [expected], understanding.questions


@pytest.mark.parametrize(
    ("text", "directions"),
    [
        ("Push the blue cube left twice... make that once.", ["left"]),
        ("push the blue cube backward once um twice actually twice", ["backward", "backward"]),
        ("Shove the green rectangle a bit to the back, I mean away from you.", ["forward"]),
        ("push the blue cube left left", ["left", "left"]),
    ],
)
def test_a_count_or_direction_said_again_counts_last(text: str, directions: list[str]) -> None:
    literals = read_instruction(text, *scene("complex", 0)).goal.literals
    assert [lit.model_dump().get("directions") for lit in literals] == [directions]


def test_a_step_said_again_is_done_twice_and_the_second_counts_like_the_first() -> None:
    literals = read_instruction("push the green rectangle right, then push it right again", *scene("complex", 0)).goal
    assert literals.literals == [Push(object=["0"], directions=["right"])] * 2
    said = "Open the first holder from the left, then the second."
    assert read_instruction(said, *scene("fuse_rack", 0)).goal.literals == [
        DrawerOpen(holder=["0"]),
        DrawerOpen(holder=["4"]),
    ]
