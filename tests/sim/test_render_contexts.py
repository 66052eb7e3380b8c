"""A closed world's rendering context serves the next world with the same assets on the same
thread, and renders exactly what a fresh context renders."""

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


def keep_one_context() -> None:
    """Empty the pool, then leave one closed world's context in it."""
    render_contexts.free_all()
    first = World.from_layout(make_layout("complex", 3))
    first.render("top", "rgb", 160, 120)
    first.close()
    assert render_contexts.idle_count() == 1


def test_a_kept_context_renders_what_a_fresh_one_does(monkeypatch: pytest.MonkeyPatch) -> None:
    keep_one_context()

    second = World.from_layout(make_layout("complex", 4))
    reused = images(second)
    assert render_contexts.idle_count() == 0  # taken up by the second world on the same thread
    second.close()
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


def test_a_kept_context_is_never_handed_to_another_thread() -> None:
    """Contexts stay on the thread that made them (a rig thread keeps its own), and a
    renderer closed on a foreign thread is set aside, not pooled or freed there."""
    keep_one_context()
    second = World.from_layout(make_layout("complex", 4))
    seen: list[int] = []

    def on_rig_thread() -> None:
        second.render("top", "rgb", 160, 120)
        seen.append(render_contexts.idle_count())  # the main thread's context was not taken

    worker = threading.Thread(target=on_rig_thread)
    worker.start()
    worker.join()
    assert seen == [1]
    stranded = len(render_contexts._stranded)
    second.close()  # on the main thread: the rig thread's context is set aside
    assert render_contexts.idle_count() == 1 and len(render_contexts._stranded) == stranded + 1
    render_contexts.free_all()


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
