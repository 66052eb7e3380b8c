"""Instructions written as a form or work order, idioms, dictation and mixed languages."""

from __future__ import annotations

import pytest

from leracs.planning.goal import DrawerOpen, HandOver, Hold, Inside, OnTop, Push
from leracs.planning.symbolic.forms import in_words
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        ("simple", "TASK: transfer\nOBJ: red cube\nDEST: red case", [Inside(object=["3"], container=["2"])]),
        ("simple", "TICKET 4471 | ACTION: hand over | ITEM: blue cube | PRIORITY: normal", [HandOver(object=["4"])]),
        (
            "simple",
            "WO-12: OBJ blue cube -> DEST red case; OBJ red cube -> DEST blue case. Close ticket when done.",
            [Inside(object=["4"], container=["2"]), Inside(object=["3"], container=["1"])],
        ),
        (
            "complex",
            "TASK: stack\nOBJ: yellow rectangle\nSUPPORT: green rectangle",
            [OnTop(object=["5"], support=["0"])],
        ),
        (
            "complex",
            "TICKET: push / OBJ: yellow rectangle / DIR: backward / DIST: 10 cm",
            [Push(object=["5"], directions=["backward", "backward"])],
        ),
        ("fuse_rack", "TASK: open holder\nTARGET: middle fuse holder", [DrawerOpen(holder=["0"])]),
    ],
)
def test_a_form_is_read_as_the_steps_it_lists(setting: str, text: str, expected: list[object]) -> None:
    understanding = read_instruction(text, *scene(setting, 0))
    assert understanding.goal.literals == expected, understanding.questions


def test_words_in_a_sentence_are_no_form_and_a_bare_target_is_asked_about() -> None:
    for text in ("the object is the red cube, put it in the target case", "Push the cube in the direction of the case"):
        assert in_words(text) == text
    assert not read_instruction("object=red cube, target=blue case", *scene("simple", 0)).goal.literals


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (
            "complex",
            "Budge the blue cube over to the left a tad, cheers mate.",
            [Push(object=["4"], directions=["left"])],
        ),
        (
            "simple",
            "put the um the blue cube next to the red case comma on the right side of it",
            [{"type": "beside", "object": ["4"], "target": ["2"], "side": "right"}],
        ),
        (
            "simple",
            "The robot is to pick up the blue cube and keep holding it until further notice.",
            [Hold(object=["4"])],
        ),
        ("simple", "Dammi il cubo rosso, per favore.", [HandOver(object=["3"])]),
        (
            "complex",
            "Allora, metti il cubo blu nella scatola rossa, e poi il rettangolo giallo in the blue one, perfetto.",
            [Inside(object=["4"], container=["2"]), Inside(object=["5"], container=["1"])],
        ),
        (
            "complex",
            "Pon el rectángulo verde in the red case, y después give me the cubo azul.",
            [Inside(object=["0"], container=["2"]), HandOver(object=["4"])],
        ),
        ("simple", "i want the red cube in the red case", [Inside(object=["3"], container=["2"])]),
    ],
)
def test_idioms_dictation_and_mixed_languages(setting: str, text: str, expected: list[object]) -> None:
    literals = read_instruction(text, *scene(setting, 0)).goal.literals
    assert [lit.model_dump(exclude_none=True) for lit in literals] == [
        e if isinstance(e, dict) else e.model_dump(exclude_none=True) for e in expected
    ]


@pytest.mark.parametrize(
    ("text", "directions"),
    [
        ("push the red cube two notches right", ["right", "right"]),
        ("push the yellow rectangle one increment forward", ["forward"]),
    ],
)
def test_pushes_counted_in_notches_and_increments(text: str, directions: list[str]) -> None:
    assert read_instruction(text, *scene("complex", 0)).goal.literals[0].model_dump()["directions"] == directions
