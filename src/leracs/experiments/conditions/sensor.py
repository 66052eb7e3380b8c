"""``sensor``: the frames a real RGB-D camera gives: image noise, blur, JPEG compression,
exposure and white-balance shifts, uneven light; depth noise and holes.

The camera model is :mod:`leracs.sim.appearance`'s (``sample_sensor``, ``apply_sensor``),
shared with ``bench/perception.py``; one sensor is drawn per trial and every frame
perception sees (snapshots and ``all_update()``) passes through it with fresh noise.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from leracs.experiments.conditions.base import Condition
from leracs.sim.appearance import apply_sensor, sample_sensor

if TYPE_CHECKING:
    from leracs.perception.camera import Frame


class Sensor(Condition):
    name = "sensor"
    summary = "image noise, blur, JPEG, exposure and white balance; depth noise and holes"

    def __init__(self, seed: int) -> None:
        super().__init__(seed)
        self.sensor = sample_sensor(np.random.default_rng(self.rng.getrandbits(32)))
        self.applied = self.sensor.model_dump()
        self._frames = 0

    def frame(self, frame: Frame) -> Frame:
        rng = np.random.default_rng([self.seed, self._frames])
        self._frames += 1
        rgb, depth = apply_sensor(frame.rgb, frame.depth, self.sensor, rng)
        return replace(frame, rgb=rgb, depth=depth)
