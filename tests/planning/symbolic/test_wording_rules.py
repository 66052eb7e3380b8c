"""Language -> goal: the general rules behind wording nobody on the team wrote (issue 13).

Each case names the rule it checks; the sentences are not in the corpus, so a rule that
only matched one corpus line fails here.
"""

from __future__ import annotations

import pytest

from leracs.planning.corpus.judge import same_goal
from leracs.planning.goal import DrawerOpen, Goal, HandOver, Inside, OnTop, Push
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.lexicon import normalise

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)
SORTED = [Inside(object="3", container="2"), Inside(object="4", container="1")]
REVERSED = [Inside(object="3", container="1"), Inside(object="4", container="2")]
EVERYTHING = [Inside(object=m, container=["1", "2"]) for m in ("3", "4", "5", "0")]


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        # "put away": into a case, the one named or any
        (SIMPLE, "Put the blue cube away.", [Inside(object="4", container=["1", "2"])]),
        (SIMPLE, "Stow the red block away into the red box.", [Inside(object="3", container="2")]),
        # empty / clear / tidy the table: everything on it into the cases
        (COMPLEX, "Please clear the table.", EVERYTHING),
        (COMPLEX, "Tidy up the table, thanks.", EVERYTHING),
        (COMPLEX, "Move everything on the table into the cases.", EVERYTHING),
        # a restatement after a comma: "each" is the objects before it
        (SIMPLE, "Sort the cubes into the cases by colour, each into the case of its own colour.", SORTED),
        (SIMPLE, "Put the blocks in the boxes, each one into the box of the same colour.", SORTED),
        # sorting the wrong way round
        (SIMPLE, "Put each cube in the case with the opposite colour.", REVERSED),
        (SIMPLE, "Sort the blocks the wrong way round.", REVERSED),
        (COMPLEX, "Each cube into a case that does not match its colour.", REVERSED),
        # "the other" after a relation: the other one of the object's kind
        (COMPLEX, "Stack one rectangle on the other.", [OnTop(object=["5", "0"], support=["5", "0"])]),
        # "them" with nothing named before: the only two objects there are
        (SIMPLE, "pile them up", [OnTop(object=["3", "4"], support=["3", "4"])]),
        # a push as a noun, counts as x2
        (SIMPLE, "Give the red cube two little nudges to the left.", [Push(object="3", directions=["left", "left"])]),
        (SIMPLE, "push #3 left 2x", [Push(object="3", directions=["left", "left"])]),
        # numbers after container words, bare ids around a relation, a kindless "to"
        (SIMPLE, "Cube three into bin one.", [Inside(object="3", container="1")]),
        (SIMPLE, "Desired state: 4 in 2.", [Inside(object="4", container="2")]),
        (SIMPLE, "marker 3 to marker 2", [Inside(object="3", container="2")]),
        (SIMPLE, "Lift marker 3 and release it over the blue case.", [Inside(object="3", container="1")]),
        # storeys by first / next / last and in the middle
        (
            COMPLEX,
            "Tower: yellow rectangle first, green rectangle next, blue cube last.",
            [OnTop(object="0", support="5"), OnTop(object="4", support="0")],
        ),
        (
            COMPLEX,
            "Yellow bar at the bottom, blue cube in the middle and red cube at the top.",
            [OnTop(object="4", support="5"), OnTop(object="3", support="4")],
        ),
        # participles after a noun, see/watch and arrange-for frames, one wish with two subjects
        (SIMPLE, "I want the cubes stacked with the blue one on top.", [OnTop(object="4", support="3")]),
        (SIMPLE, "I'd love to watch the red cube land in the blue case.", [Inside(object="3", container="1")]),
        (COMPLEX, "Arrange for the green bar to be placed in the blue case.", [Inside(object="0", container="1")]),
        (
            COMPLEX,
            "I'd like the red cube and the blue cube to end up in the red case.",
            [Inside(object="3", container="2"), Inside(object="4", container="2")],
        ),
        # remarks and keep-in-place constraints ask for nothing
        (
            COMPLEX,
            "You know how the blue cube is lying there? Put it in the red case, the rest can stay where it is.",
            [Inside(object="4", container="2")],
        ),
        # "do the same with X and Y", a means clause, "after opening it"
        (
            SIMPLE,
            "Put the blue cube in the blue case, then do the same with the red cube and the red case.",
            [Inside(object="4", container="1"), Inside(object="3", container="2")],
        ),
        (SIMPLE, "Help me out by handing me the blue cube.", [HandOver(object="4")]),
        (
            FUSE,
            "Slot the fuse into holder 4 after opening it.",
            [DrawerOpen(holder="4"), Inside(object="2", container="4")],
        ),
        # the one not in the middle; an apposition that names the container
        (FUSE, "Put the fuse into the holder which is not in the middle.", [Inside(object="2", container="4")]),
        (FUSE, "Open the outer drawer.", [DrawerOpen(holder="4")]),
        (
            SIMPLE,
            "Put the two cubes into one case, the red one.",
            [Inside(object="3", container="2"), Inside(object="4", container="2")],
        ),
        # "that's all" corrects nothing
        (SIMPLE, "Put the red cube in the blue case, that's all.", [Inside(object="3", container="1")]),
    ],
)
def test_general_wording_rules(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    understanding = read_instruction(text, *setting)
    assert not understanding.questions, understanding.questions
    assert same_goal(Goal(literals=expected), understanding.goal), understanding.goal.literals


def test_a_push_count_is_not_a_marker_id() -> None:
    assert "#1" not in normalise("give the blue cube one push forward")
    assert "#2" in normalise("put it in container two")


@pytest.mark.parametrize(
    "text",
    [
        "Put the red cube away somewhere on the left.",  # a spot on the table: no primitive
        "Stack them.",  # four objects: which ones?
        "Put everything in the box, the blue one, no wait, the green one.",  # no green case
    ],
)
def test_what_stays_a_question(text: str) -> None:
    understanding = read_instruction(text, *COMPLEX)
    assert understanding.questions and not understanding.goal.literals
