"""``lighting``: the room's lights, not the model's: their number, direction, intensity
and colour drawn per trial, with shadows and glare (:mod:`leracs.sim.appearance`, the
same randomisation the perception benchmarks use)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from leracs.experiments.conditions.base import Condition
from leracs.experiments.conditions.sensor import appearance_module

if TYPE_CHECKING:
    from leracs.sim.world import World


class Lighting(Condition):
    name = "lighting"
    summary = "number, direction, intensity and colour of lights; shadows and glare"

    def world(self, world: World) -> None:
        appearance = appearance_module()
        lights = appearance.random_lighting(world, self.rng.getrandbits(32))  # type: ignore[attr-defined]
        self.applied = {"lights": getattr(lights, "describe", lambda: str(lights))()}
