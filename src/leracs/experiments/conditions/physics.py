"""``physics``: objects are not what the model says: friction +-30 %, mass +-50 %,
sizes +-10 %, and each object turned slightly (up to 8 degrees) from its layout pose.

Sizes and turns change the Layout (the world is built with them; the markers keep their
size); friction and mass change the built model. Each object draws its own factors.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from leracs.experiments.conditions.base import Condition
from leracs.sim.perturb import free_kinds, replace_objects, resized, rotated, scale_friction, scale_mass

if TYPE_CHECKING:
    from leracs.scene.layout import Layout
    from leracs.sim.world import World

FRICTION = 0.30
MASS = 0.50
SIZE = 0.10
TURN_DEG = 8.0


class Physics(Condition):
    name = "physics"
    summary = "friction +-30 %, mass +-50 %, sizes +-10 %, turned up to 8 deg"

    def layout(self, layout: Layout) -> Layout:
        objects = []
        for spec in layout.objects:
            if spec.is_asset or spec.kind not in free_kinds():
                objects.append(spec)
                continue
            size = 1.0 + self.rng.uniform(-SIZE, SIZE)
            turn = math.radians(self.rng.uniform(-TURN_DEG, TURN_DEG))
            objects.append(rotated(resized(spec, size), turn))
            self.applied.setdefault("objects", {})[spec.name] = {
                "size_scale": round(size, 4),
                "turn_deg": round(math.degrees(turn), 2),
            }
        return replace_objects(layout, objects)

    def world(self, world: World) -> None:
        for spec in world.layout.objects:
            if spec.is_asset or spec.kind not in free_kinds():
                continue
            friction = 1.0 + self.rng.uniform(-FRICTION, FRICTION)
            mass = 1.0 + self.rng.uniform(-MASS, MASS)
            scale_friction(world, spec, friction)
            scale_mass(world, spec, mass)
            entry = self.applied.setdefault("objects", {}).setdefault(spec.name, {})
            entry.update({"friction_scale": round(friction, 4), "mass_scale": round(mass, 4)})
