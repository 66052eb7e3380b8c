"""Shared fixtures: simulated worlds are built once per module and closed afterwards."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from leracs.scene.settings import make_layout
from leracs.sim import World


@pytest.fixture
def make_world() -> Iterator:
    """A factory of worlds (setting, seed) that closes them after the test."""
    made: list[World] = []

    def build(setting: str, seed: int = 0) -> World:
        world = World.from_layout(make_layout(setting, seed))
        made.append(world)
        return world

    yield build
    for world in made:
        world.close()
