"""``lighting``: the room's lights, not the model's: one to three lights of random
direction, intensity and colour temperature, ambient level, glare on the paint and, in
one trial in four, shadows; the paints shifted in hue, saturation and brightness as real
paint under real light is (:mod:`leracs.sim.appearance`'s ``sample_lighting`` and
``sample_paint``, shared with ``bench/perception.py``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from leracs.experiments.conditions.base import Condition
from leracs.sim.appearance import sample_lighting, sample_paint


class Lighting(Condition):
    name = "lighting"
    summary = "number, direction, intensity and colour of lights; shadows and glare; paint shifts"

    def appearance(self) -> dict[str, Any]:
        rng = np.random.default_rng(self.rng.getrandbits(32))
        lighting, paint = sample_lighting(rng), sample_paint(rng)
        self.applied = {"lighting": lighting.model_dump(), "paint": paint.model_dump()}
        return {"lighting": lighting, "paint": paint}
