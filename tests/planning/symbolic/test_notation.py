"""Instructions written as code and in a speaker's Dutch, French or Spanish words."""

from __future__ import annotations

import pytest

from leracs.planning.goal import DrawerOpen, HandOver, Inside, OnTop, Push, PushToward
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.notation import in_words

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (SIMPLE, "stack(top=red_cube, bottom=blue_cube)", [OnTop(object="3", support="4")]),
        (SIMPLE, "stack(bottom=blue_cube, top=red_cube)", [OnTop(object="3", support="4")]),
        (FUSE, "fuse.push(right, 2)", [Push(object="2", directions=["right", "right"])]),
        (COMPLEX, "yellow_rect.push_toward(blue_case, frac=0.5)", [PushToward(object="5", target="1", fraction=0.5)]),
        (FUSE, "holder[0].open(); fuse.insert(holder[0])", [DrawerOpen(holder="0"), Inside(object="2", container="0")]),
        (COMPLEX, "hand_over(0)", [HandOver(object="0")]),
        (SIMPLE, "put the red block in de rode bak please", [Inside(object="3", container="2")]),
        (SIMPLE, "Geef me de blauwe kubus.", [HandOver(object="4")]),
        (FUSE, "Schuif de zekering naar voren.", [Push(object="2", directions=["forward"])]),
        (SIMPLE, "Mets the blue cube dans la boîte rouge, s'il te plaît.", [Inside(object="4", container="2")]),
        (SIMPLE, "Donne-moi le cube bleu, merci beaucoup.", [HandOver(object="4")]),
        (FUSE, "Abre el holder de la derecha, por favor.", [DrawerOpen(holder="4")]),
        (COMPLEX, "Pásame el rectángulo verde, porfa.", [HandOver(object="0")]),
        (SIMPLE, "push the red cube to the right, two times please", [Push(object="3", directions=["right", "right"])]),
    ],
)
def test_code_and_dutch_are_read(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected


def test_words_in_brackets_are_not_code() -> None:
    assert in_words("put the cube (the red one) in the case") == "put the cube (the red one) in the case"
