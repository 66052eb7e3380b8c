"""Fakes for session tests: a kinematic rig, an interpreter reading its state, a rule planner."""

from __future__ import annotations

import re
import threading
import time

import numpy as np

from leracs.perception.camera import Frame
from leracs.planning.plan import TaskPlan, plan_from_dict
from leracs.robot.base import Pose
from leracs.robot.dryrun import dry_run
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment, table_environment
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind
from leracs.session.components import Observation
from leracs.session.rig import Rig
from tests.robot.fakes import FakeRobot

OBJECTS = {
    "3": ("red_cube", ObjectKind.CUBE, (0.40, 0.10, 0.045)),
    "4": ("blue_cube", ObjectKind.CUBE, (0.40, -0.10, 0.045)),
    "2": ("red_case", ObjectKind.CASE, (0.60, 0.15, 0.006)),
    "1": ("blue_case", ObjectKind.CASE, (0.60, -0.15, 0.006)),
}


def _marker(key: str, position: np.ndarray) -> MarkerInfo:
    _, kind, _ = OBJECTS[key]
    return MarkerInfo(key, np.asarray(position, float), 0.0, kind, DEFAULT_SIZE_M[kind])


class SlowFakeRobot(FakeRobot):
    """FakeRobot that takes *move_s* per motion (to keep an execution running in tests)."""

    def __init__(self, objects: MarkerMap, move_s: float = 0.0) -> None:
        super().__init__(objects)
        self.move_s = move_s
        self.homes = 0

    def move_to(self, pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        if self.move_s:
            time.sleep(self.move_s)
        super().move_to(pose, approach=approach, speed=speed)

    def home(self) -> None:
        self.homes += 1
        super().home()


class FakeRig:
    """A rig without physics: the FakeRobot teleports and carries what it grasps."""

    name = "fake"
    world = None  # no simulated world to judge

    def __init__(self, move_s: float = 0.0) -> None:
        markers = {k: _marker(k, np.array(p)) for k, (_, _, p) in OBJECTS.items()}
        self._robot = SlowFakeRobot(markers, move_s=move_s)
        self._camera = "top"
        self.frames = 0
        self.threads: set[int] = set()
        self.closed = False

    @property
    def robot(self) -> SlowFakeRobot:
        return self._robot

    @property
    def cameras(self) -> tuple[str, ...]:
        return ("top", "wrist")

    @property
    def camera(self) -> str:
        return self._camera

    def set_camera(self, name: str) -> None:
        from leracs.errors import UsageError

        if name not in self.cameras:
            raise UsageError(f"unknown camera {name!r}; choose one of: top, wrist")
        self._camera = name

    def frame(self) -> Frame:
        self.frames += 1
        self.threads.add(threading.get_ident())
        rgb = np.zeros((48, 64, 3), np.uint8)
        rgb[..., 0] = 40 * self.frames % 255
        return Frame(rgb=rgb, K=np.array([[50.0, 0, 32], [0, 50.0, 24], [0, 0, 1]]), camera=self._camera)

    def survey(self) -> list[Frame]:
        return []

    def live_frame(self) -> np.ndarray:
        self.threads.add(threading.get_ident())
        return np.full((48, 64, 3), 128, np.uint8)

    def markers_now(self) -> MarkerMap:
        return {k: _marker(k, p) for k, p in self._robot.objects.items()}

    def marker_source(self) -> FakeRig:
        return self

    def markers(self) -> MarkerMap:
        return self.markers_now()

    def ground_truth(self) -> Environment:
        objects = {k: Entity(name=OBJECTS[k][0], marker_id=k) for k in OBJECTS}
        states: dict[Entity, State] = {}
        for key, position in self._robot.objects.items():
            if OBJECTS[key][1] is ObjectKind.CASE:
                continue
            if self._robot.held == key:
                states[objects[key]] = State.held()
                continue
            for case_key, case_position in self._robot.objects.items():
                if OBJECTS[case_key][1] is ObjectKind.CASE and np.linalg.norm(position[:2] - case_position[:2]) < 0.06:
                    states[objects[key]] = State.inside(objects[case_key])
        return table_environment(list(objects.values()), states)

    def ground_truth_markers(self) -> MarkerMap:
        return self.markers_now()

    def reinitialise(self) -> None:
        self._robot.open_gripper()  # as the real rigs do
        self._robot.home()

    def describe(self) -> str:
        return "fake rig"

    def close(self) -> None:
        self.closed = True


class FakeInterpreter:
    """Reads the FakeRig's state; the annotated image is the frame itself."""

    name = "fake"

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        environment = rig.ground_truth()
        markers = rig.ground_truth_markers()
        assert environment is not None and markers is not None
        return Observation(environment, markers, {"rgb": frame.rgb, "annotated": frame.rgb}, frame.camera, self.name)

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        return frame.rgb[::-1].copy()


def _pick_place(block: str, case: str, names: dict[str, str]) -> list[tuple[str, str]]:
    return [
        (f'move_to_marker("{block}")', f"move the end-effector to the {names[block]}."),
        ('grasp("open")', "open the gripper."),
        (f'pick("{block}")', f"pick the {names[block]}."),
        (f'move_to_marker("{case}")', f"move the end-effector to the {names[case]}."),
        (f'place("{case}")', f"place the {names[block]} in the {names[case]}."),
    ]


class FakePlanner:
    """'put the <colour> cube in the <colour> case' (several joined by 'and'); 'sort' = both;
    anything else gives a question."""

    name = "fake"

    def __init__(self) -> None:
        self.calls: list[str] = []

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        self.calls.append(instruction)
        by_name = {o.name.replace("_", " "): o.marker_id for o in environment.objects if o.marker_id}
        names = {v: k.replace("_", " ") for k, v in by_name.items() if v}
        pairs = re.findall(r"(\w+) cube in the (\w+) case", instruction.lower())
        if "sort" in instruction.lower():
            pairs = [("red", "red"), ("blue", "blue")]
        steps = [
            ("all_update()", "update the marker and world positions."),
            ("init_constraints()", "initialize constraints."),
        ]
        question = ""
        for block, case in pairs:
            b, c = by_name.get(f"{block} cube"), by_name.get(f"{case} case")
            if b is None or c is None:
                question = f"I cannot find the {block} cube or the {case} case."
                break
            steps += _pick_place(b, c, names)
        if not pairs:
            question = f"I do not understand {instruction!r}; say e.g. 'put the red cube in the red case'."
        if question:
            steps = []
        else:
            steps.append(("move_camera_state_low()", "move the end-effector to the low camera position."))
        calls = REGISTRY.parse_all([s for s, _ in steps])
        after = dry_run(calls, environment, REGISTRY).environment_after or environment
        return plan_from_dict(
            {
                "task_cohesion": {
                    "task_sequence": [s for s, _ in steps],
                    "step_instructions": [w for _, w in steps],
                    "object_name": [str(o) for o in environment.objects],
                },
                "environment_before": environment.to_thesis_dict(),
                "environment_after": after.to_thesis_dict(),
                "instruction_summary": instruction,
                "question": question,
            }
        )


class BadPlanner(FakePlanner):
    """Invents a primitive: the checker must refuse the plan."""

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        good = super().plan("put the red cube in the red case", environment, markers)
        data = good.to_thesis_dict()
        data["task_cohesion"]["task_sequence"][2] = 'crush("3")'
        return plan_from_dict(data)


class CrashingPlanner(FakePlanner):
    """A planner with a bug: the session reports it and goes on."""

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        raise ValueError("index out of range")
