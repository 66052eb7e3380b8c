"""Verb senses and sentence shapes read since the fourth writer's lines: "pop open" opens,
a push into a container puts it there."""

from __future__ import annotations

import pytest

from leracs.planning.goal import DrawerOpen, Inside
from leracs.planning.symbolic.language import read_instruction

from .helpers import scene

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)
FUSE = scene("fuse_rack", 0)


@pytest.mark.parametrize(
    ("setting", "text", "expected"),
    [
        (FUSE, "pop open the right holder", [DrawerOpen(holder="4")]),
        (FUSE, "shove the fuse into the right holder", [Inside(object="2", container="4")]),
        (SIMPLE, "push the red cube into the blue case", [Inside(object="3", container="1")]),
    ],
)
def test_verb_senses(setting: tuple, text: str, expected: list) -> None:  # type: ignore[type-arg]
    assert read_instruction(text, *setting).goal.literals == expected
