"""``disturbance``: the table changes while the approved plan runs.

The plan was made on the reviewed snapshot and starts with a look (``all_update()``);
the trouble comes after that look, so the marker positions the executor stored are
stale. One of three things happens per trial, drawn by the trial's seed:

* ``moved`` — a person slides an object the plan is about to handle by 5-15 cm (within
  the part of the table the layouts use, clear of the others), just as the arm sets off toward it: the first
  ``move_to_marker`` or ``push`` of that object after the plan's first look;
* ``slip`` — the first object the arm picks leaves the fingers once during transport,
  20-60 control ticks into the motion after the pick, and lands upright on the table
  below the hand (or on the nearest clear spot). A plan that picks nothing (a push) gets
  ``moved`` instead;
* ``taken`` — at the same moment as ``moved`` a person takes that object away
  (:attr:`~leracs.experiments.conditions.base.Condition.taken`). A goal with an
  alternative ("one of the blocks") is still reachable through another object; only a
  trial whose goal names the taken object with no alternative is reported apart and not
  counted in TSE (decided by the trial, from the approved plan's goal).

The object is drawn among those the plan picks or pushes that stand on the table when the
plan is approved. Every change is written to :attr:`applied`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from leracs.experiments.conditions.base import Condition
from leracs.scene.layout import ObjectSpec
from leracs.sim.perturb import Slip, free_spot, shift_object, take_away

if TYPE_CHECKING:
    from leracs.robot.mujoco_robot import MujocoRobot
    from leracs.session.events import StepEventModel
    from leracs.sim.world import World

KINDS = ("moved", "slip", "taken")
WEIGHTS = (0.4, 0.4, 0.2)
SHIFT_M = (0.05, 0.15)
#: Control ticks (10 ms) into the transport after which a held object slips.
SLIP_TICKS = (20, 60)
#: Clearance (m) kept from other objects, beyond the two footprint radii.
CLEAR_M = 0.01
#: Where a person puts a moved object: the part of the table the settings' layouts use
#: (object centres at x 0.355-0.665 m, |y| <= 0.28 m, 0.377-0.695 m from the arm's base,
#: over 300 seeds per setting). Footprint bounds x0, x1, y0, y1 (m); reach of the centre (m).
AREA_M = (0.33, 0.69, -0.30, 0.30)
REACH_M = (0.37, 0.70)
_FIRST_MARKER = re.compile(r'^\s*(\w+)\(\s*"([^"]+)"')


def _handled(steps: Sequence[str]) -> list[str]:
    """Marker ids the plan picks or pushes, in order."""
    out: list[str] = []
    for step in steps:
        match = _FIRST_MARKER.match(step)
        if match and match.group(1) in ("pick", "push") and match.group(2) not in out:
            out.append(match.group(2))
    return out


def _on_table(world: World, spec: ObjectSpec) -> bool:
    """Standing on the table by itself: not stacked, held, inside a case or under another."""
    here = world.object_position_m(spec)
    if here[2] > 0.5 * spec.size_m[2] + 0.01:
        return False
    for other in world.layout.objects:
        if other == spec or other.is_asset:
            continue
        there = world.object_position_m(other)
        if there[2] > here[2] + 0.01 and float(np.linalg.norm(there[:2] - here[:2])) < spec.footprint_radius_m:
            return False
    return True


class Disturbance(Condition):
    name = "disturbance"
    summary = "during the execution an object is moved 5-15 cm or taken away, or a held object slips once"

    def __init__(self, seed: int, kind: str | None = None) -> None:
        super().__init__(seed)
        self.kind = kind or self.rng.choices(KINDS, WEIGHTS)[0]
        self._target: str | None = None
        self._looked = False
        self._done = False
        self._slip: Slip | None = None
        self._picked = False

    def attach(self, robot: MujocoRobot) -> None:
        self._robot = robot

    def before_execution(self, world: World, plan_markers: list[str], steps: Sequence[str] = ()) -> None:
        handled = _handled(steps) if steps else list(dict.fromkeys(plan_markers))
        by_marker = {str(s.marker_id): s for s in world.layout.objects if s.marker_id is not None}
        picks = any(s.lstrip().startswith("pick(") for s in steps)
        if self.kind == "slip" and not picks:
            self.kind = "moved"
        candidates = [
            m for m in handled if m in by_marker and not by_marker[m].is_asset and _on_table(world, by_marker[m])
        ]
        if self.kind == "slip":
            self._slip = Slip(world, self.rng.randint(*SLIP_TICKS))
            robot = getattr(self, "_robot", None)
            if robot is not None:
                robot.tick_listeners.append(self._slip_tick)
        elif candidates:
            self._target = self.rng.choice(candidates)
        if not steps and self._target is not None:  # no plan to wait on: act now
            self._strike(world)

    def on_step(self, world: World, event: StepEventModel) -> None:
        if self._done:
            return
        if event.call.startswith("all_update") and event.status == "done":
            self._looked = True
        elif self._slip is not None:
            if event.call.startswith("pick") and event.status == "done":
                self._picked = True
            elif self._picked and event.status == "running":
                self._slip.arm()
        elif self._target is not None and self._looked and event.status == "running":
            match = _FIRST_MARKER.match(event.call)
            if match and match.group(1) in ("move_to_marker", "push") and match.group(2) == self._target:
                self._strike(world)

    def _slip_tick(self) -> None:
        slip = self._slip
        if slip is None or self._done:
            return
        slip.tick()
        if slip.slipped is not None:
            spec, landed = slip.slipped
            self._done = True
            self.disturbance = "slip"
            self.applied = {
                "kind": "slip",
                "object": spec.name,
                "after_ticks": slip.after_ticks,
                "landed_m": [round(float(v), 3) for v in landed[:2]],
            }

    def _strike(self, world: World) -> None:
        assert self._target is not None
        spec = world.layout.by_marker(int(self._target))
        self._done = True
        if self.kind == "taken":
            take_away(world, spec)
            self.disturbance = "taken"
            self.taken.add(str(spec.marker_id))
            self.applied = {"kind": "taken", "object": spec.name}
            return
        here = world.object_position_m(spec)
        for _ in range(64):
            distance = self.rng.uniform(*SHIFT_M)
            angle = self.rng.uniform(-math.pi, math.pi)
            target = here[:2] + distance * np.array([math.cos(angle), math.sin(angle)])
            spot = free_spot(world, spec, target, gap_m=CLEAR_M, max_m=0.0, area_m=AREA_M, reach_m=REACH_M)
            if spot is None:
                continue
            shift = spot - here[:2]
            after = shift_object(world, spec, float(shift[0]), float(shift[1]))
            self.disturbance = "moved"
            self.applied = {
                "kind": "moved",
                "object": spec.name,
                "distance_m": round(float(np.linalg.norm(after[:2] - here[:2])), 3),
                "to_m": [round(float(v), 3) for v in after[:2]],
            }
            return
        self.applied = {"kind": "moved", "object": spec.name, "skipped": "no clear spot 5-15 cm away"}
