"""What a condition is: seeded hooks into one trial's world, camera and execution.

A :class:`Condition` changes the trial at fixed points, each a no-op by default:

* :meth:`~Condition.layout` — what stands on the table, before the world is built;
* :meth:`~Condition.appearance` — lights and paint of the world to build
  (:class:`leracs.sim.appearance.AppearanceConfig` fields);
* :meth:`~Condition.world` — the built world (physics, lights);
* :meth:`~Condition.attach` — the trial's simulated arm (to act during a motion);
* :meth:`~Condition.frame` — every camera frame perception sees (image, depth, calibration);
* :meth:`~Condition.before_execution` — between the user's approval and the execution
  (with the approved plan's steps);
* :meth:`~Condition.on_step` — during the execution, after each step event.

Each condition draws from its own :class:`random.Random`, seeded from the trial's seed and
the condition's name, so a trial's trouble is the same on every rerun and differs between
trials. What a condition did is written to :attr:`~Condition.applied` (the trial folder
keeps it); one that makes a goal unreachable sets :attr:`~Condition.excluded`, and one
that takes objects away lists their markers in :attr:`~Condition.taken` (the trial then
excludes it only when its goal names one of them with no alternative).
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:
    from leracs.perception.camera import Frame
    from leracs.robot.mujoco_robot import MujocoRobot
    from leracs.scene.layout import Layout
    from leracs.session.events import StepEventModel
    from leracs.sim.world import World


class Condition:
    """A named, seeded kind of real-world trouble (the base is the clean world)."""

    name: ClassVar[str] = "clean"
    summary: ClassVar[str] = "the world as modelled"

    def __init__(self, seed: int) -> None:
        self.seed = seed
        self.rng = random.Random(f"{seed}/{self.name}")
        self.applied: dict[str, Any] = {}
        #: set when the trial's goal may have become unreachable (reported apart, not in TSE)
        self.excluded = False
        #: marker ids of the objects taken off the table during the trial
        self.taken: set[str] = set()
        #: the kind of disturbance that happened ("" when none)
        self.disturbance = ""

    def layout(self, layout: Layout) -> Layout:
        return layout

    def appearance(self) -> dict[str, Any]:
        return {}

    def world(self, world: World) -> None:
        return None

    def frame(self, frame: Frame) -> Frame:
        return frame

    def attach(self, robot: MujocoRobot) -> None:
        return None

    def before_execution(self, world: World, plan_markers: list[str], steps: Sequence[str] = ()) -> None:
        return None

    def on_step(self, world: World, event: StepEventModel) -> None:
        return None


class Combined(Condition):
    """Several conditions in one world (``a+b``): each hook runs them in the given order."""

    def __init__(self, seed: int, parts: list[Condition]) -> None:
        super().__init__(seed)
        self.parts = parts

    @property
    def label(self) -> str:
        return "+".join(p.name for p in self.parts)

    def layout(self, layout: Layout) -> Layout:
        for part in self.parts:
            layout = part.layout(layout)
        return layout

    def appearance(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for part in self.parts:
            out.update(part.appearance())
        return out

    def world(self, world: World) -> None:
        for part in self.parts:
            part.world(world)

    def frame(self, frame: Frame) -> Frame:
        for part in self.parts:
            frame = part.frame(frame)
        return frame

    def attach(self, robot: MujocoRobot) -> None:
        for part in self.parts:
            part.attach(robot)

    def before_execution(self, world: World, plan_markers: list[str], steps: Sequence[str] = ()) -> None:
        for part in self.parts:
            part.before_execution(world, plan_markers, steps)

    def on_step(self, world: World, event: StepEventModel) -> None:
        for part in self.parts:
            part.on_step(world, event)

    def collect(self) -> None:
        """Gather the parts' records into this one."""
        self.applied = {p.name: p.applied for p in self.parts}
        self.excluded = any(p.excluded for p in self.parts)
        self.taken = set().union(*(p.taken for p in self.parts))
        self.disturbance = ",".join(p.disturbance for p in self.parts if p.disturbance)
