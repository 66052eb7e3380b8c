"""Recovery through FrankyRobot over the Franka network protocol (franky-sim on loopback).

The mismatches are noticed from the gripper width alone, as on the real arm: a grasp that
closes on nothing, a held block that slips out on the way. The "camera" of this rig reads
franky-sim's MuJoCo state (where the block really is), standing in for perception.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("franky", reason="franky-control is not installed (pip install -e '.[real]')")

from leracs.perception.camera import Frame
from leracs.planning.symbolic import SymbolicPlanner
from leracs.robot.franky_robot import FrankyConfig, FrankyRobot
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment, table_environment
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind
from leracs.session.chat import ChatSession
from leracs.session.components import Observation
from leracs.session.events import StepEventModel
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import Rig
from leracs.session.service import ServiceConfig, SessionService
from tests.robot.franky_server import SimServer, start_server

BLOCK_CENTRE = (0.50, 0.10, 0.0225)
CASE_XY = (0.50, -0.15)
CUBE = Entity(name="red_cube", marker_id="3")
CASE = Entity(name="red_case", marker_id="2")


class FrankySimRig:
    """FrankyRobot plus a 'camera' that reads where franky-sim's block is."""

    name = "franky-sim"
    world = None  # judged through franky-sim's data, not a World
    cameras = ("truth",)
    camera = "truth"

    def __init__(self, server: SimServer) -> None:
        self.server = server
        self.robot = FrankyRobot(FrankyConfig(server.address, timeout_s=180.0))
        self.closed = False

    def _data(self):  # type: ignore[no-untyped-def]
        return self.server.sim.data

    def block_centre(self) -> np.ndarray:
        return np.array(self._data().body("block").xpos)

    def teleport_block(self, centre: tuple[float, float, float]) -> None:
        data = self._data()
        joint = data.joint("block_free")
        joint.qpos[:3] = centre
        joint.qpos[3:] = (1.0, 0.0, 0.0, 0.0)
        joint.qvel[:] = 0.0

    def set_camera(self, name: str) -> None:
        return None

    def frame(self) -> Frame:
        K = np.array([[50.0, 0, 32], [0, 50.0, 24], [0, 0, 1]])
        return Frame(rgb=np.zeros((48, 64, 3), np.uint8), K=K, camera="truth")

    def survey(self) -> list[Frame]:
        return []

    def live_frame(self) -> np.ndarray:
        return np.zeros((48, 64, 3), np.uint8)

    def markers(self) -> MarkerMap:
        out: MarkerMap = {
            "2": MarkerInfo("2", np.array([*CASE_XY, 0.0]), 0.0, ObjectKind.CASE, DEFAULT_SIZE_M[ObjectKind.CASE])
        }
        centre = self.block_centre()
        if abs(centre[2] - BLOCK_CENTRE[2]) < 0.01:  # seen only while it stands on the table
            top = centre + np.array([0.0, 0.0, 0.0225])
            out["3"] = MarkerInfo("3", top, 0.0, ObjectKind.CUBE, DEFAULT_SIZE_M[ObjectKind.CUBE])
        return out

    def marker_source(self) -> FrankySimRig:
        return self

    def ground_truth(self) -> Environment:
        centre = self.block_centre()
        inside = float(np.linalg.norm(centre[:2] - np.array(CASE_XY))) < 0.06 and centre[2] < 0.05
        return table_environment([CUBE, CASE], {CUBE: State.inside(CASE)} if inside else {})

    def ground_truth_markers(self) -> MarkerMap:
        return self.markers()

    def reinitialise(self) -> None:
        self.robot.home()

    def describe(self) -> str:
        return "FrankyRobot on franky-sim"

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.robot.close()


class TruthInterpreter:
    name = "truth"

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        markers = rig.ground_truth_markers()
        environment = rig.ground_truth()
        assert markers is not None and environment is not None
        images = {"rgb": frame.rgb, "annotated": frame.rgb}
        return Observation(environment, markers, images, "truth", "truth", [], sorted(markers))

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        return frame.rgb


@pytest.fixture
def rig() -> Iterator[FrankySimRig]:
    server = start_server({"block": BLOCK_CENTRE})
    made = FrankySimRig(server)
    yield made
    made.close()
    server.stop()


def _session(rig: FrankySimRig, root: Path) -> tuple[SessionService, ChatSession]:
    planner = SymbolicPlanner()
    service = SessionService(
        ServiceConfig(root=root, threaded=False, planner="symbolic", recovery=RecoveryPolicy(auto_approve=True)),
        rig=rig,  # type: ignore[arg-type]
        planner_factory=lambda name: planner,
        interpreter=TruthInterpreter(),
    )
    session = service.create_session()
    session.snapshot()
    session.approve()
    session.instruction("put the red cube in the red case")
    session.approve()
    return service, session


def _kinds(service: SessionService, session: ChatSession) -> list[str]:
    """The kind of each recovery, in order (one per recovery, however many turns it said)."""
    kinds: dict[int, str] = {}
    for turn in service.store.turns(session.id):
        info = turn.data.get("recovery", {})
        if "kind" in info:
            kinds.setdefault(int(info["number"]), str(info["kind"]))
    return [kinds[n] for n in sorted(kinds)]


def test_a_block_moved_after_the_look_is_found_by_the_gripper_width(rig: FrankySimRig, tmp_path: Path) -> None:
    service, session = _session(rig, tmp_path / "out")

    def person(event: StepEventModel) -> None:
        # After all_update() looked, someone slides the block 8 cm: the stored position is stale.
        if event.call == "all_update()" and event.status == "done" and not _kinds(service, session):
            x, y, z = BLOCK_CENTRE
            rig.teleport_block((x + 0.08, y, z))

    outcome = session.execute(person)
    assert outcome.goal_reached, outcome.summary()
    assert outcome.recoveries == 1 and _kinds(service, session) == ["grasp_failed"]
    assert np.linalg.norm(rig.block_centre()[:2] - np.array(CASE_XY)) < 0.06  # in a slot of the case
    service.close()


def _slip(rig: FrankySimRig) -> Callable[[StepEventModel], None]:
    state = {"done": False}

    def slip(event: StepEventModel) -> None:
        if event.call == 'move_to_marker("2")' and event.status == "running" and not state["done"]:
            state["done"] = True
            rig.teleport_block((0.42, 0.02, BLOCK_CENTRE[2]))  # out of the fingers, onto the table

    return slip


def test_a_block_slipping_in_transport_is_found_by_the_gripper_width(rig: FrankySimRig, tmp_path: Path) -> None:
    service, session = _session(rig, tmp_path / "out")
    outcome = session.execute(_slip(rig))
    assert outcome.goal_reached, outcome.summary()
    assert outcome.recoveries == 1 and _kinds(service, session) == ["dropped"]
    assert np.linalg.norm(rig.block_centre()[:2] - np.array(CASE_XY)) < 0.06  # in a slot of the case
    service.close()


def test_a_block_taken_out_of_reach_ends_with_a_clear_message(rig: FrankySimRig, tmp_path: Path) -> None:
    service, session = _session(rig, tmp_path / "out")

    def person(event: StepEventModel) -> None:
        # After the look, someone puts the block down far out of reach (franky-sim has no
        # table edge to drop it over): the grasp closes on nothing, the next look sees it there.
        if event.call == "all_update()" and event.status == "done" and not _kinds(service, session):
            rig.teleport_block((1.5, 1.5, BLOCK_CENTRE[2]))

    outcome = session.execute(person)
    assert not outcome.goal_reached and outcome.recoveries == 1
    assert "out of the arm's reach" in outcome.failure
    last = [t for t in service.store.turns(session.id) if "recovery" in t.data][-1]
    assert "the goal can no longer be reached" in last.text and "out of the arm's reach" in last.text
    service.close()
