"""Running task sequences through the executor on the simulated arm (test helper)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leracs.robot import ExecutionContext, ExecutionResult, Executor
from leracs.robot.markers import GroundTruthMarkers, MarkerMap, MarkerSource, StaticMarkers
from leracs.robot.mujoco_robot import MujocoRobot
from leracs.scene.environment import Environment
from leracs.scene.settings import make_layout
from leracs.sim import World

HEAD = ["all_update()", "init_constraints()"]


@dataclass
class Run:
    world: World
    robot: MujocoRobot
    context: ExecutionContext
    result: ExecutionResult

    @property
    def environment(self) -> Environment:
        return self.world.ground_truth_environment()

    def state(self, marker_id: int) -> str:
        env = self.environment
        entity = env.by_marker(marker_id)
        assert entity is not None
        return str(env.state_of(entity))

    def position(self, marker_id: int) -> np.ndarray:
        return self.world.object_position_m(self.world.layout.by_marker(marker_id))


def run_plan(setting: str, seed: int, steps: list[str], *, markers: MarkerMap | None = None, on_event=None) -> Run:  # type: ignore[no-untyped-def]
    world = World.from_layout(make_layout(setting, seed))
    robot = MujocoRobot(world)
    source: MarkerSource = GroundTruthMarkers(world) if markers is None else StaticMarkers(markers)
    context = ExecutionContext(robot=robot, source=source)
    result = Executor(context).run([*HEAD, *steps], on_event=on_event)
    return Run(world, robot, context, result)


def pick_place(block: str, target: str) -> list[str]:
    return [
        f'move_to_marker("{block}")',
        'grasp("open")',
        f'pick("{block}")',
        f'move_to_marker("{target}")',
        f'place("{target}")',
    ]
