"""Spanish words of a speaker who mixes languages, shares of the way in per cent, and
"put in the fuse" as "put the fuse in"."""

from __future__ import annotations

import pytest

from leracs.planning.goal import DrawerOpen, HandOver, Inside, PushToward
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
