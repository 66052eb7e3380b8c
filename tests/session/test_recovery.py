"""Recovery in a chat session on the kinematic fake rig: each kind of disturbance."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from leracs.perception.camera import Frame
from leracs.planning.symbolic import SymbolicPlanner
from leracs.session.chat import ChatSession
from leracs.session.components import Observation
from leracs.session.events import Message, StepEventModel, Turn, TurnKind
from leracs.session.machine import State
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import Rig
from leracs.session.service import ServiceConfig, SessionService
from tests.session.fakes import FakeInterpreter, FakePlanner, FakeRig

INSTRUCTION = "put the red cube in the red case"


class SeeingInterpreter(FakeInterpreter):
    """FakeInterpreter that also says which markers the camera saw (those on the table)."""

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        observation = super().observe(frame, rig)
        observation.seen = sorted(rig.robot.objects)  # type: ignore[attr-defined]
        environment = observation.environment
        objects = [o for o in environment.objects if o.marker_id in observation.seen]
        data = environment.to_thesis_dict()
        data["objects"] = [str(o) for o in objects]
        data["object_states"] = {k: v for k, v in data["object_states"].items() if k in data["objects"]}
        observation.environment = type(environment).model_validate(data)
        return observation


def _service(tmp_path: Path, policy: RecoveryPolicy, planner: object | None = None) -> SessionService:
    chosen = planner or FakePlanner()
    return SessionService(
        ServiceConfig(root=tmp_path / "out", threaded=False, planner="fake", recovery=policy),
        rig=FakeRig(),
        planner_factory=lambda name: chosen,  # type: ignore[arg-type,return-value]
        interpreter=SeeingInterpreter(),
    )


def _approved(service: SessionService, instruction: str = INSTRUCTION) -> ChatSession:
    session = service.create_session()
    session.snapshot()
    session.approve()
    session.instruction(instruction)
    session.approve()
    assert session.machine.state is State.PLAN_APPROVED
    return session


def _recovery_turns(service: SessionService, session: ChatSession) -> list[Turn]:
    return [t for t in service.store.turns(session.id) if "recovery" in t.data]


def _robot(service: SessionService):  # type: ignore[no-untyped-def]
    return service.rig.robot  # the FakeRig's FakeRobot


def _case_holds(service: SessionService, block: str, case: str) -> bool:
    objects = _robot(service).objects
    return bool(np.linalg.norm(objects[block][:2] - objects[case][:2]) < 0.06)


def test_an_object_moved_after_approval_is_noticed_and_the_chat_asks_again(tmp_path: Path) -> None:
    service = _service(tmp_path, RecoveryPolicy())  # the chat's default: ask again
    session = _approved(service)
    _robot(service).objects["3"] = _robot(service).objects["3"] + np.array([0.0, 0.09, 0.0])  # a person moves it
    heard: list[Message] = []
    service.listeners.append(heard.append)
    outcome = session.execute()
    assert not outcome.goal_reached and outcome.recoveries == 1
    assert 'marker "3" moved 9 cm' in outcome.failure
    turns = _recovery_turns(service, session)
    kinds = [t.kind for t in turns]
    assert kinds[0] is TurnKind.TEXT and "Something is not as planned" in turns[0].text
    assert TurnKind.PLAN in kinds and "Press Enter to approve" in turns[-1].text.replace("press", "Press")
    # The WebSocket listeners heard the recovery turns as they were stored.
    assert any(m.type == "turn" and m.turn is not None and "recovery" in m.turn.data for m in heard)
    # The new plan waits for the user's approval, then reaches the goal.
    assert session.machine.state is State.PLAN_REVIEW
    session.approve()
    again = session.execute()
    assert again.goal_reached and again.recoveries == 1
    assert _case_holds(service, "3", "2")


def test_with_auto_approve_the_robot_goes_on_by_itself(tmp_path: Path) -> None:
    service = _service(tmp_path, RecoveryPolicy(auto_approve=True))
    session = _approved(service)
    _robot(service).objects["3"] = _robot(service).objects["3"] + np.array([-0.06, 0.05, 0.0])
    outcome = session.execute()
    assert outcome.goal_reached and outcome.recoveries == 1
    assert "after 1 recovery" in outcome.summary()
    assert session.machine.state is State.AWAITING_INSTRUCTION
    assert _case_holds(service, "3", "2")


def test_without_recovery_the_moved_object_is_not_re_planned(tmp_path: Path) -> None:
    service = _service(tmp_path, RecoveryPolicy(enabled=False))
    session = _approved(service)
    robot = _robot(service)
    events: list[StepEventModel] = []

    def move_after_the_look(event: StepEventModel) -> None:
        # The person moves the cube after all_update() looked: the stored position is stale.
        if event.index == 1 and event.status == "done":
            robot.objects["3"] = robot.objects["3"] + np.array([0.0, 0.08, 0.0])
        events.append(event)

    outcome = session.execute(move_after_the_look)
    assert not outcome.executed and outcome.recoveries == 0
    assert "grasp_failed" in outcome.failure
    assert not _recovery_turns(service, session)


def _slip_once(service: SessionService) -> Callable[[StepEventModel], None]:
    robot = _robot(service)
    state = {"done": False}

    def slip(event: StepEventModel) -> None:
        # On the way to the case the cube slips out of the fingers and lands on the table.
        if event.call == 'move_to_marker("2")' and event.status == "running" and not state["done"]:
            state["done"] = True
            robot.held = None
            robot.objects["3"] = np.array([0.45, 0.0, 0.045])

    return slip


@pytest.mark.parametrize("planner", ["fake", "symbolic"])
def test_a_held_object_slipping_once_is_picked_up_again(tmp_path: Path, planner: str) -> None:
    chosen = SymbolicPlanner() if planner == "symbolic" else FakePlanner()
    service = _service(tmp_path, RecoveryPolicy(auto_approve=True), chosen)
    session = _approved(service)
    outcome = session.execute(_slip_once(service))
    assert outcome.goal_reached and outcome.recoveries == 1, outcome.summary()
    first = _recovery_turns(service, session)[0]
    assert first.data["recovery"]["kind"] == "dropped" and "dropped on the way" in first.text
    assert _case_holds(service, "3", "2")
    if planner == "symbolic":
        # The goal was kept, not the words: the planner was asked for the same Goal again.
        assert session.goal is not None and [lit.type for lit in session.goal.literals] == ["inside"]


@pytest.mark.parametrize("planner", ["fake", "symbolic"])
def test_an_object_taken_away_ends_with_a_clear_message(tmp_path: Path, planner: str) -> None:
    chosen = SymbolicPlanner() if planner == "symbolic" else FakePlanner()
    service = _service(tmp_path, RecoveryPolicy(auto_approve=True), chosen)
    session = _approved(service)
    del _robot(service).objects["3"]  # someone takes the red cube away
    outcome = session.execute()
    assert not outcome.goal_reached and outcome.recoveries == 1
    assert "can no longer be reached" in outcome.failure
    last = _recovery_turns(service, session)[-1]
    assert last.kind is TurnKind.ERROR and "can no longer be reached" in last.text
    assert session.machine.state is State.AWAITING_INSTRUCTION


def test_recovery_is_bounded(tmp_path: Path) -> None:
    # An interpreter that keeps seeing the cube where it no longer is: every grasp fails.
    service = SessionService(
        ServiceConfig(
            root=tmp_path / "out", threaded=False, planner="fake", recovery=RecoveryPolicy(auto_approve=True)
        ),
        rig=FakeRig(),
        planner_factory=lambda name: FakePlanner(),
        interpreter=FakeInterpreter(),
    )
    session = _approved(service)
    robot = _robot(service)
    ghost = robot.objects.pop("3")
    real_markers = service.rig.markers_now  # type: ignore[attr-defined]

    def stale() -> dict:  # type: ignore[type-arg]
        markers = real_markers()
        from tests.session.fakes import _marker

        markers["3"] = _marker("3", ghost)
        return markers

    service.rig.markers_now = stale  # type: ignore[attr-defined]
    outcome = session.execute()
    assert not outcome.goal_reached and outcome.recoveries == 2
    assert "the most allowed" in outcome.failure
    assert sum(1 for t in _recovery_turns(service, session) if t.kind is TurnKind.PLAN) == 2


def test_the_policy_is_validated() -> None:
    with pytest.raises(ValueError):
        RecoveryPolicy(max_recoveries=-1)
    with pytest.raises(ValueError):
        RecoveryPolicy.model_validate({"enabled": True, "retries": 3})
    assert RecoveryPolicy().max_recoveries == 2 and not RecoveryPolicy().auto_approve


def test_a_placement_the_last_look_does_not_confirm_is_recovered(tmp_path: Path) -> None:
    service = _service(tmp_path, RecoveryPolicy(auto_approve=True), SymbolicPlanner())
    session = _approved(service)
    robot = _robot(service)
    bounced = {"done": False}

    def bounce(event: StepEventModel) -> None:
        # The cube is released over the case but tips out onto the table beside it.
        if event.call == 'place("2")' and event.status == "done" and not bounced["done"]:
            bounced["done"] = True
            robot.objects["3"] = np.array([0.45, 0.25, 0.045])

    outcome = session.execute(bounce)
    assert outcome.goal_reached and outcome.recoveries == 1, outcome.summary()
    first = _recovery_turns(service, session)[0]
    assert first.data["recovery"]["kind"] == "placement"
    assert "does not confirm the plan" in first.text and "red_cube" in first.text
    assert _case_holds(service, "3", "2")


def test_the_look_after_a_hand_over_keeps_the_object_the_gripper_still_holds() -> None:
    from leracs.scene.entities import StateKind
    from leracs.scene.environment import Environment
    from leracs.session.recovery import with_held
    from tests.robot.fakes import marker

    held_out = Environment.model_validate(
        {
            "assets": ["<table>"],
            "asset_states": {},
            "objects": ['<red_cube(marker_id:"3")>', '<red_case(marker_id:"2")>'],
            "object_states": {
                '<red_cube(marker_id:"3")>': "inside_hand()",
                '<red_case(marker_id:"2")>': "on_something(<table>)",
            },
        }
    )
    seen = Environment.model_validate(
        {
            "assets": ["<table>"],
            "asset_states": {},
            "objects": ['<red_case(marker_id:"2")>'],
            "object_states": {'<red_case(marker_id:"2")>': "on_something(<table>)"},
        }
    )
    stored = {"3": marker("3", 0.4, 0.1, 0.045), "2": marker("2", 0.6, 0.15, 0.006, kind="case")}
    look = Observation(seen, {"2": stored["2"]}, {}, "wrist", "test", seen=["2"])
    merged = with_held(look, "3", held_out, stored)
    assert merged.environment.differences(held_out) == [] and merged.seen == ["2", "3"]
    cube = merged.environment.by_marker("3")
    assert cube is not None and merged.environment.state_of(cube).kind is StateKind.INSIDE_HAND  # type: ignore[union-attr]
    assert "3" in merged.markers
    assert with_held(look, None, held_out, stored) is look, "an empty hand adds nothing"


def test_a_plan_made_again_while_holding_starts_with_the_object_in_hand(tmp_path: Path) -> None:
    service = _service(tmp_path, RecoveryPolicy(auto_approve=True), SymbolicPlanner())
    session = _approved(service)
    robot = _robot(service)
    move_to = robot.move_to
    state = {"failed": False}

    def stuck_once(pose, **options):  # type: ignore[no-untyped-def]
        # The first line toward the case cannot be followed (an IK limit), the cube in hand.
        if robot.held == "3" and not state["failed"]:
            state["failed"] = True
            from leracs.robot.base import UnreachableError

            raise UnreachableError("the arm cannot follow the line")
        return move_to(pose, **options)

    robot.move_to = stuck_once
    outcome = session.execute()
    assert state["failed"] and outcome.recoveries == 1
    assert outcome.goal_reached, outcome.summary()  # the new plan places the held cube, not "hand empty"
    assert _case_holds(service, "3", "2")
