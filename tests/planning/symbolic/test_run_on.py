"""Nothing dropped on a guess: a second command said without "and", one object for every
container."""

from __future__ import annotations

from leracs.planning.goal import DrawerOpen, HandOver, Inside, Push
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene


def test_a_command_said_right_after_another_is_read_not_dropped() -> None:
    understanding = read_instruction(
        "open the middle holder put the fuse in it and then open the right one too", *scene("fuse_rack", 0)
    )
    assert understanding.goal.literals == [
        DrawerOpen(holder=["0"]),
        Inside(object=["2"], container=["0"]),
        DrawerOpen(holder=["4"]),
    ]
    understanding = read_instruction("put the red cube in the red case push the blue cube left", *scene("simple", 0))
    assert understanding.goal.literals == [
        Inside(object=["3"], container=["2"]),
        Push(object=["4"], directions=["left"]),
    ]


def test_one_object_into_every_container_is_a_question() -> None:
    for text in ("Put the fuse in both holders.", "Fit a cartridge in each bay, both positions."):
        understanding = read_instruction(text, *scene("fuse_rack", 0))
        assert not understanding.goal.literals
        assert "only one of" in " ".join(understanding.questions)


def test_a_fuse_seated_with_no_place_goes_into_the_one_holder_opened() -> None:
    env, markers = scene("fuse_rack", 0)
    assert read_instruction("open the middle holder, seat the fuse", env, markers).goal.literals == [
        DrawerOpen(holder=["0"]),
        Inside(object=["2"], container=["0"]),
    ]
    assert not read_instruction("open both holders and insert the fuse", env, markers).goal.literals


def test_a_push_then_right_is_a_second_push_not_a_word_of_assent() -> None:
    env, markers = scene("fuse_rack", 0)
    assert read_instruction("push the fuse forward, then right", env, markers).goal.literals == [
        Push(object=["2"], directions=["forward"]),
        Push(object=["2"], directions=["right"]),
    ]
    assert read_instruction("push the fuse forward, right?", env, markers).goal.literals == [
        Push(object=["2"], directions=["forward"])
    ]


def test_an_end_state_said_with_with_and_one_with_a_hand() -> None:
    env, markers = scene("fuse_rack", 0)
    said = "The middle holder open with the fuse inside it, that's the state I need."
    assert read_instruction(said, env, markers).goal.literals == [
        DrawerOpen(holder=["0"]),
        Inside(object=["2"], container=["0"]),
    ]
    said = "Both holders open and the fuse in my hand, that's how I want it left."
    assert read_instruction(said, env, markers).goal.literals == [
        DrawerOpen(holder=["0"]),
        DrawerOpen(holder=["4"]),
        HandOver(object=["2"]),
    ]


def test_one_of_a_kind_per_container_said_after_the_step_makes_it_separate() -> None:
    understanding = read_instruction("Put both sticks in the crates, one stick per crate.", *scene("complex", 0))
    assert understanding.goal.literals == [
        Inside(object=["5"], container=["2", "1"]),
        Inside(object=["0"], container=["2", "1"]),
    ]
    assert understanding.goal.separate == [["5", "0"]]


def test_an_object_said_before_you_and_the_verb_is_its_object() -> None:
    said = "The yellow rectangle you shift two times forward, then the green one you give me."
    assert read_instruction(said, *scene("complex", 0)).goal.literals == [
        Push(object=["5"], directions=["forward", "forward"]),
        HandOver(object=["0"]),
    ]
