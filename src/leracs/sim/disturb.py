"""Scripted disturbances of a simulated table for recovery tests and benches: a free spot
to move an object to, and a held object that slips out of the hand a number of control
ticks after it is started (m, base frame).

The validation experiment's ``disturbance`` condition has its own, seeded, version in
:mod:`leracs.experiments.conditions`; this one is for scripts that choose the moment.
"""

from __future__ import annotations

import numpy as np

from leracs.scene.layout import ObjectSpec
from leracs.sim.world import World

#: The part of the table a free spot must lie on (x range, |y| limit), and its gap to others (m).
TABLE_X_M = (0.35, 0.62)
TABLE_HALF_Y_M = 0.30
CLEARANCE_M = 0.12


def free_spot(world: World, spec: ObjectSpec, distance_m: float, *, directions: int = 24) -> np.ndarray:
    """A point *distance_m* from *spec* on the table, at least 12 cm from every other
    object; the first of *directions* evenly spaced directions that has one."""
    here = world.object_position_m(spec)
    others = [world.object_position_m(o)[:2] for o in world.layout.objects if o.marker_id != spec.marker_id]
    for angle in np.linspace(0.0, 2 * np.pi, directions, endpoint=False):
        spot = here[:2] + distance_m * np.array([np.cos(angle), np.sin(angle)])
        on_table = TABLE_X_M[0] <= spot[0] <= TABLE_X_M[1] and abs(spot[1]) <= TABLE_HALF_Y_M
        if on_table and all(np.linalg.norm(spot - o) > CLEARANCE_M for o in others):
            return np.array([spot[0], spot[1], here[2]])
    raise RuntimeError("no free spot on the table")


class DelayedSlip:
    """Once :meth:`start` is called, *ticks* control ticks later *spec* leaves the hand and
    lands (upright) at *landing_m*; it slips at most once. Installs itself on ``world.step``."""

    def __init__(self, world: World, spec: ObjectSpec, landing_m: np.ndarray) -> None:
        self.world, self.spec, self.landing_m = world, spec, landing_m
        self.ticks_left = -1  # -1: not started; 0: slipped
        self._step = world.step
        world.step = self._stepping  # type: ignore[method-assign]

    @property
    def started(self) -> bool:
        return self.ticks_left != -1

    def start(self, ticks: int) -> None:
        """Count *ticks* control ticks from now (a second call does nothing)."""
        if not self.started:
            self.ticks_left = ticks

    def _stepping(self, n: int = 1) -> None:
        self._step(n)
        if self.ticks_left > 0:
            self.ticks_left -= 1
            if self.ticks_left == 0:
                self.world.set_object_pose(self.spec, self.landing_m, [1.0, 0.0, 0.0, 0.0])
