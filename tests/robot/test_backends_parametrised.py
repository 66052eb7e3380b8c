"""The same executor and primitives, unchanged, on the simulated arm and on a Franka over its
network protocol (franky-sim on loopback): one pick-and-place with a given marker map."""

from __future__ import annotations

import importlib.util
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import pytest

from leracs.robot import ExecutionContext, Executor, Robot, StepEvent, StepStatus
from leracs.robot.markers import MarkerInfo, StaticMarkers
from leracs.scene.layout import DEFAULT_SIZE_M, Layout, ObjectKind, ObjectSpec

CUBE = DEFAULT_SIZE_M[ObjectKind.CUBE]
CASE = DEFAULT_SIZE_M[ObjectKind.CASE]
CUBE_XY = (0.50, 0.10)
CASE_XY = (0.50, -0.15)
CASE_WALL_M = 0.006
#: The given marker map: the cube's marker on its top face, the case's on its inner floor,
#: base frame (m). Both backends get exactly this map.
MARKERS = {
    "3": MarkerInfo("3", np.array([*CUBE_XY, CUBE[2]]), 0.0, ObjectKind.CUBE, CUBE),
    "2": MarkerInfo("2", np.array([*CASE_XY, CASE_WALL_M]), 0.0, ObjectKind.CASE, CASE),
}
#: The thesis's primitive sequence for "put the red cube in the red case".
STEPS = [
    "all_update()",
    "init_constraints()",
    'move_to_marker("3")',
    'grasp("open")',
    'pick("3")',
    'move_to_marker("2")',
    'place("2")',
    "move_camera_state_low()",
]
HAS_FRANKY = importlib.util.find_spec("franky") is not None


@dataclass
class Backend:
    robot: Robot
    cube_position_m: Callable[[], np.ndarray]


def _mujoco() -> Iterator[Backend]:
    from leracs.robot.mujoco_robot import MujocoRobot
    from leracs.sim import World

    def spec(name: str, kind: ObjectKind, marker: int, xy: tuple[float, float]) -> ObjectSpec:
        return ObjectSpec(
            name=name, kind=kind, colour="red", size_m=DEFAULT_SIZE_M[kind], position_m=(*xy, 0.0), marker_id=marker
        )

    cube = spec("red_cube", ObjectKind.CUBE, 3, CUBE_XY)
    layout = Layout(
        setting="backends", seed=0, configuration="test", objects=[cube, spec("red_case", ObjectKind.CASE, 2, CASE_XY)]
    )
    world = World.from_layout(layout)
    # The given map is what the simulator itself would report, to within a millimetre.
    truth = world.ground_truth_markers()
    assert all(np.linalg.norm(truth[k] - m.position_m) < 1e-3 for k, m in MARKERS.items())
    yield Backend(MujocoRobot(world), lambda: world.object_position_m(cube))
    world.close()


def _franky() -> Iterator[Backend]:
    from leracs.robot.franky_robot import FrankyConfig, FrankyRobot
    from tests.robot.franky_server import start_server

    server = start_server({"block": (*CUBE_XY, CUBE[2] / 2)})
    try:
        robot = FrankyRobot(FrankyConfig(server.address, timeout_s=20.0))
        yield Backend(robot, lambda: np.array(server.sim.data.body("block").xpos))
        robot.close()
    finally:
        server.stop()


BACKENDS = {"mujoco": _mujoco, "franky": _franky}


@pytest.fixture(
    params=[
        "mujoco",
        pytest.param("franky", marks=pytest.mark.skipif(not HAS_FRANKY, reason="franky-control is not installed")),
    ]
)
def backend(request: pytest.FixtureRequest) -> Iterator[Backend]:
    yield from BACKENDS[request.param]()


def test_thesis_pick_and_place_runs_unchanged_on_every_backend(backend: Backend) -> None:
    robot = backend.robot
    context = ExecutionContext(robot=robot, source=StaticMarkers(MARKERS))
    events: list[StepEvent] = []
    reached: list[np.ndarray] = []

    def on_event(event: StepEvent) -> None:
        events.append(event)
        if event.status is StepStatus.DONE:
            reached.append(robot.tcp_pose().position_m)

    result = Executor(context).run(STEPS, on_event=on_event)

    assert result.ok, result.failure
    assert [(e.index, e.call, e.status) for e in events] == [
        (i, step, status) for i, step in enumerate(STEPS) for status in (StepStatus.RUNNING, StepStatus.DONE)
    ]
    assert all(e.reason == "" and e.message == "" for e in events)
    # Above the cube, above the case, then the low camera state.
    hover = context.config.hover_m
    assert np.linalg.norm(reached[2] - (*CUBE_XY, CUBE[2] + hover)) < 0.01
    assert np.linalg.norm(reached[5][:2] - CASE_XY) < 0.01
    assert np.linalg.norm(reached[7] - context.config.low_camera) < 0.01
    # The cube was carried into the case (its footprint within the walls) and let go.
    assert context.held is None and not robot.gripper_state().is_grasped
    assert robot.gripper_state().width_m > 0.05
    room_m = CASE[0] / 2 - CASE_WALL_M - CUBE[0] / 2
    assert np.max(np.abs(backend.cube_position_m()[:2] - CASE_XY)) < room_m
    assert np.max(np.abs(context.markers["3"].position_m[:2] - CASE_XY)) < room_m
