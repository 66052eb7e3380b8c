"""Randomised appearance: seeded, valid layouts, lights and paint reach the model, the
sensor changes images the way a camera does."""

from __future__ import annotations

import numpy as np

from leracs.scene.layout import ObjectKind
from leracs.scene.settings import make_layout
from leracs.sim import World
from leracs.sim.appearance import (
    MIN_BLOCK_FOOTPRINT_M,
    SensorSpec,
    apply_sensor,
    sample_appearance,
    sample_lighting,
    scale_sizes,
)


def test_sampling_is_seeded() -> None:
    a = sample_appearance(np.random.default_rng(7))
    b = sample_appearance(np.random.default_rng(7))
    assert a == b
    assert a != sample_appearance(np.random.default_rng(8))


def test_scaled_layouts_stay_valid_and_change_sizes() -> None:
    changed = 0
    for seed in range(10):
        layout = make_layout("complex", 5000 + seed)
        scaled = scale_sizes(layout, np.random.default_rng(seed))
        assert scaled.problems() == []
        for old, new in zip(layout.objects, scaled.objects, strict=True):
            ratio = new.size_m[2] / old.size_m[2]
            assert 0.6 - 1e-6 <= ratio <= 1.4 + 1e-6
            if new.kind in (ObjectKind.CUBE, ObjectKind.RECTANGLE):
                assert min(new.size_m[:2]) >= MIN_BLOCK_FOOTPRINT_M - 1e-4
            changed += abs(ratio - 1.0) > 0.05
    assert changed >= 20


def test_lighting_and_paint_reach_the_model() -> None:
    rng = np.random.default_rng(3)
    appearance = sample_appearance(rng, sensor=False)
    assert appearance.lighting is not None and appearance.paint is not None
    world = World.from_layout(make_layout("simple", 1), appearance)
    try:
        model = world.model
        assert model.nlight == len(appearance.lighting.lights)
        red = model.material("mat_red").id
        assert np.allclose(model.mat_rgba[red], appearance.paint.rgba["red"], atol=1e-6)
        rgb = world.render("top", "rgb", 160, 120)
        assert rgb.shape == (120, 160, 3) and rgb.std() > 5
    finally:
        world.close()


def test_sensor_exposure_clips_and_depth_gets_holes() -> None:
    rng = np.random.default_rng(0)
    rgb = np.full((60, 80, 3), 128, np.uint8)
    depth = np.full((60, 80), 0.8, np.float32)
    bright = SensorSpec(exposure=8.0, depth_noise_m=0.002, depth_hole_share=0.05)
    out, noisy = apply_sensor(rgb, depth, bright, rng)
    assert (out == 255).all()
    assert noisy is not None and 0.03 < float((noisy == 0).mean()) < 0.07
    assert 0.0005 < float(noisy[noisy > 0].std()) < 0.005
    jpeg = SensorSpec(white_balance=(1.2, 1.0, 0.8), jpeg_quality=40, read_noise_dn=3.0)
    out, none = apply_sensor(rgb, None, jpeg, rng)
    assert none is None and out[..., 0].mean() > out[..., 2].mean() + 10


def test_lights_come_from_above() -> None:
    for seed in range(20):
        for light in sample_lighting(np.random.default_rng(seed)).lights:
            assert light.direction[2] < -0.4
