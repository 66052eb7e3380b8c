"""``disturbance``: the table changes after the user approved the plan.

One of three things happens per trial, drawn by the trial's seed:

* ``moved`` — between approval and execution a person slides an object the plan uses by
  5-15 cm (staying on the table, clear of the others);
* ``slip`` — the first object the arm picks slips out of the hand once, during transport
  (at the first step after the pick), and lands on the table below the hand;
* ``taken`` — between approval and execution a person takes away an object the plan
  uses. The goal may then be unreachable, so such trials are reported apart and not
  counted in TSE (:attr:`~leracs.experiments.conditions.base.Condition.excluded`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from leracs.experiments.conditions.base import Condition
from leracs.scene.layout import VISIBLE_AREA_M, ObjectKind, ObjectSpec
from leracs.sim.perturb import drop_held, holds, shift_object, take_away

if TYPE_CHECKING:
    from leracs.session.events import StepEventModel
    from leracs.sim.world import World

KINDS = ("moved", "slip", "taken")
WEIGHTS = (0.4, 0.4, 0.2)
SHIFT_M = (0.05, 0.15)
#: Clearance (m) kept from other objects' centres, beyond the two footprint radii.
CLEAR_M = 0.01


def _used(world: World, plan_markers: list[str], kinds: tuple[ObjectKind, ...]) -> list[ObjectSpec]:
    by_marker = {str(s.marker_id): s for s in world.layout.objects if s.marker_id is not None}
    return [by_marker[m] for m in dict.fromkeys(plan_markers) if m in by_marker and by_marker[m].kind in kinds]


class Disturbance(Condition):
    name = "disturbance"
    summary = "an object moved 5-15 cm after approval, a held object slips once, or an object taken away"

    def __init__(self, seed: int, kind: str | None = None) -> None:
        super().__init__(seed)
        self.kind = kind or self.rng.choices(KINDS, WEIGHTS)[0]
        self._picked = False
        self._slipped = False

    def before_execution(self, world: World, plan_markers: list[str]) -> None:
        blocks = _used(world, plan_markers, (ObjectKind.CUBE, ObjectKind.RECTANGLE, ObjectKind.DUMMY_FUSE))
        if self.kind == "moved":
            self._move(world, blocks or _used(world, plan_markers, (ObjectKind.CASE,)))
        elif self.kind == "taken" and blocks:
            spec = self.rng.choice(blocks)
            take_away(world, spec)
            self.disturbance, self.excluded = "taken", True
            self.applied = {"kind": "taken", "object": spec.name}

    def _move(self, world: World, candidates: list[ObjectSpec]) -> None:
        if not candidates:
            return
        spec = self.rng.choice(candidates)
        here = world.object_position_m(spec)
        if here[2] > spec.size_m[2]:  # stacked or held: a person moves what stands on the table
            return
        others = [
            (world.object_position_m(o), o.footprint_radius_m)
            for o in world.layout.objects
            if o != spec and not o.is_asset
        ]
        x0, x1, y0, y1 = VISIBLE_AREA_M
        for _ in range(64):
            distance = self.rng.uniform(*SHIFT_M)
            angle = self.rng.uniform(-math.pi, math.pi)
            target = here[:2] + distance * np.array([math.cos(angle), math.sin(angle)])
            inside = x0 + 0.04 <= target[0] <= x1 - 0.04 and y0 + 0.04 <= target[1] <= y1 - 0.04
            reach = float(np.hypot(*target))
            clear = all(
                float(np.linalg.norm(target - p[:2])) > spec.footprint_radius_m + r + CLEAR_M
                for p, r in others
            )
            if inside and clear and 0.32 <= reach <= 0.72:
                shift = target - here[:2]
                after = shift_object(world, spec, float(shift[0]), float(shift[1]))
                self.disturbance = "moved"
                self.applied = {
                    "kind": "moved",
                    "object": spec.name,
                    "distance_m": round(distance, 3),
                    "to_m": [round(float(v), 3) for v in after[:2]],
                }
                return

    def on_step(self, world: World, event: StepEventModel) -> None:
        if self.kind != "slip" or self._slipped:
            return
        if event.call.startswith("pick") and event.status == "done":
            self._picked = True
            return
        if self._picked and event.status == "running":
            held = [s for s in world.layout.objects if not s.is_asset and holds(world, s)]
            if held:
                landed = drop_held(world, held[0])
                self._slipped = True
                self.disturbance = "slip"
                self.applied = {
                    "kind": "slip",
                    "object": held[0].name,
                    "during": event.call,
                    "landed_m": [round(float(v), 3) for v in landed[:2]],
                }
