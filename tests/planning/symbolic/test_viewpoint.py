"""A user who says they face the robot: their sides and "toward me" are mirrored."""

from __future__ import annotations

import pytest

from leracs.planning.goal import DrawerOpen, HandOver, Push
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.viewpoint import as_robot_sees

from .helpers import scene


def test_without_a_word_of_facing_nothing_changes() -> None:
    text = "Push the red cube to my left, toward me."
    assert as_robot_sees(text) == (text, False)


def test_the_words_that_say_so_go_and_the_sides_turn() -> None:
    seen, facing = as_robot_sees("I'm opposite you, so my left is your right: push it to my left, not your left.")
    assert facing
    assert "opposite" not in seen and "is your" not in seen
    assert "to the right" in seen and "your left" in seen


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            "simple",
            "Standing opposite you, so my left is your right: slide the red cube one step to my left.",
            [Push(object=["3"], directions=["right"])],
        ),
        (
            "complex",
            "From where I'm standing, opposite you, give me the rectangle on my right.",
            [HandOver(object=["5"])],
        ),
        (
            "complex",
            "I'm opposite you. Push the green rectangle one step toward me.",
            [Push(object=["0"], directions=["forward"])],
        ),
        (
            "fuse_rack",
            "Facing the robot here, so sides are mirrored. Open the holder that's on my left.",
            [DrawerOpen(holder=["4"])],
        ),
    ],
)
def test_a_user_facing_the_robot_is_read_mirrored(setting: str, text: str, expected: list[object]) -> None:
    understanding = read_instruction(text, *scene(setting, 0))
    assert understanding.goal.literals == expected, understanding.questions
    assert any("you face me" in note for note in understanding.notes)
