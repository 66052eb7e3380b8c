"""A closed world's rendering context serves the next world with the same assets, and renders
exactly what a fresh context renders."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from leracs.scene import make_layout
from leracs.sim import World, render_contexts
from leracs.sim.render import IMAGE_KINDS

pytestmark = pytest.mark.skipif(not render_contexts.pooling_enabled(), reason="contexts are pooled on EGL only")


def images(world: World) -> list[np.ndarray]:
    kinds = IMAGE_KINDS
    return [world.render(camera, kind, 160, 120) for camera in ("top", "wrist") for kind in kinds]


def test_same_assets_share_a_key_and_other_assets_or_sizes_do_not() -> None:
    a, b, c = (World.from_layout(make_layout(s, seed)) for s, seed in (("simple", 1), ("simple", 2), ("complex", 1)))
    try:
        key = render_contexts.assets_key(a.model, 160, 120)
        assert render_contexts.assets_key(b.model, 160, 120) == key
        assert render_contexts.assets_key(c.model, 160, 120) != key
        assert render_contexts.assets_key(a.model, 320, 240) != key
        b.model.tex_data[0] ^= 1
        assert render_contexts.assets_key(b.model, 160, 120) != key
    finally:
        for world in (a, b, c):
            world.close()


def test_a_kept_context_renders_what_a_fresh_one_does(monkeypatch: pytest.MonkeyPatch) -> None:
    render_contexts.free_all()
    first = World.from_layout(make_layout("complex", 3))
    first.render("top", "rgb", 160, 120)
    first.close()
    assert render_contexts.idle_count() == 1

    # Taken up and given back on another thread, as a chat session's rig thread does.
    reused: list[np.ndarray] = []
    idle_while_open: list[int] = []
    second = World.from_layout(make_layout("complex", 4))

    def on_rig_thread() -> None:
        reused.extend(images(second))
        idle_while_open.append(render_contexts.idle_count())
        second.close()

    worker = threading.Thread(target=on_rig_thread)
    worker.start()
    worker.join()
    assert idle_while_open == [0]
    assert render_contexts.idle_count() == 1

    monkeypatch.setattr(render_contexts, "pooling_enabled", lambda: False)
    fresh_world = World.from_layout(make_layout("complex", 4))
    try:
        fresh = images(fresh_world)
    finally:
        fresh_world.close()
    assert len(reused) == len(fresh) == 6
    for got, want in zip(reused, fresh, strict=True):
        np.testing.assert_array_equal(got, want)
    assert render_contexts.idle_count() == 1


def test_at_most_max_idle_contexts_are_kept() -> None:
    render_contexts.free_all()
    worlds = [World.from_layout(make_layout("simple", seed)) for seed in range(render_contexts.MAX_IDLE + 1)]
    for world in worlds:
        world.render("top", "rgb", 80, 60)
    for world in worlds:
        world.close()
    assert render_contexts.idle_count() == render_contexts.MAX_IDLE
    render_contexts.free_all()
    assert render_contexts.idle_count() == 0
