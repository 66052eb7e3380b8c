"""Fixtures for the simulated world."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from leracs.scene import make_layout
from leracs.sim import World


@pytest.fixture
def make_world() -> Iterator[Callable[..., World]]:
    """Build worlds by setting and seed; all are closed after the test."""
    made: list[World] = []

    def make(setting: str = "simple", seed: int = 0) -> World:
        world = World.from_layout(make_layout(setting, seed))
        made.append(world)
        return world

    yield make
    for world in made:
        world.close()
