"""Recovery on the simulated FR3 (MuJoCo): the three kinds of disturbance, end to end.

The session runs on the real SimRig (physics, mink IK, the top camera); the table is read
by the ground-truth interpreter so that these tests are about recovery, not perception.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from leracs.scene.layout import ObjectSpec
from leracs.session.chat import ChatSession
from leracs.session.events import StepEventModel, TurnKind
from leracs.session.machine import State
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import SimRigConfig
from leracs.session.service import ServiceConfig, SessionService
from leracs.session.sim_rig import SimRig
from leracs.sim import World
from leracs.sim.perturb import Slip

INSTRUCTION = "put the red cube in the blue case"
CUBE, CASE = "3", "1"


@pytest.fixture
def service(tmp_path: Path) -> Iterator[SessionService]:
    config = ServiceConfig(
        root=tmp_path / "out",
        rig=SimRigConfig(setting="simple", seed=3, camera="top"),
        planner="symbolic",
        interpreter="ground_truth",
        threaded=False,
        recovery=RecoveryPolicy(auto_approve=True),
    )
    svc = SessionService(config)
    yield svc
    svc.close()


def _world(service: SessionService) -> World:
    rig = service.rig
    assert isinstance(rig, SimRig)
    return rig.world


def _spec(world: World, marker_id: str) -> ObjectSpec:
    return world.layout.by_marker(int(marker_id))


def _approved(service: SessionService) -> ChatSession:
    session = service.create_session()
    session.snapshot()
    session.approve()
    session.instruction(INSTRUCTION)
    session.approve()
    assert session.machine.state is State.PLAN_APPROVED
    return session


def _inside(service: SessionService, block: str, case: str) -> bool:
    environment = _world(service).ground_truth_environment()
    block_entity, case_entity = environment.by_marker(block), environment.by_marker(case)
    assert block_entity is not None and case_entity is not None
    return str(environment.state_of(block_entity)) == f"inside_something({case_entity})"


def _free_spot(world: World, spec: ObjectSpec, distance_m: float) -> np.ndarray:
    """A point *distance_m* from *spec* on the table, at least 12 cm from every other object."""
    here = world.object_position_m(spec)
    others = [world.object_position_m(o)[:2] for o in world.layout.objects if o.marker_id != spec.marker_id]
    for angle in np.linspace(0.0, 2 * np.pi, 16, endpoint=False):
        spot = here[:2] + distance_m * np.array([np.cos(angle), np.sin(angle)])
        if 0.35 <= spot[0] <= 0.62 and abs(spot[1]) <= 0.30 and all(np.linalg.norm(spot - o) > 0.12 for o in others):
            return np.array([spot[0], spot[1], here[2]])
    raise AssertionError("no free spot on the table")


def test_an_object_moved_10_cm_after_approval(service: SessionService) -> None:
    session = _approved(service)
    world = _world(service)
    cube = _spec(world, CUBE)
    world.set_object_pose(cube, _free_spot(world, cube, 0.10))  # a person moves the cube
    outcome = session.execute()
    assert outcome.goal_reached, outcome.summary()
    assert outcome.recoveries == 1
    turns = [t for t in service.store.turns(session.id) if "recovery" in t.data]
    assert turns[0].data["recovery"]["kind"] == "moved"
    assert any(t.kind is TurnKind.PLAN for t in turns)
    assert _inside(service, CUBE, CASE)


def test_a_moved_push_target_keeps_the_spot_it_stood_on(service: SessionService) -> None:
    session = service.create_session()
    session.snapshot()
    session.approve()
    session.instruction("push the red cube to where the blue cube is")
    session.approve()
    world = _world(service)
    blue = _spec(world, "4")
    spot = world.object_position_m(blue)[:2].copy()
    world.set_object_pose(blue, _free_spot(world, blue, 0.10))  # a person moves the target
    outcome = session.execute()
    assert outcome.recoveries >= 1
    red_xy = world.object_position_m(_spec(world, CUBE))[:2]
    # The goal is the spot the blue cube stood on when the user asked (pushes land within
    # 2.5 cm per axis), not where the person put it.
    assert float(np.max(np.abs(red_xy - spot))) <= 0.035, (red_xy, spot, outcome.summary())


def _slip_during_transport(service: SessionService) -> Callable[[StepEventModel], None]:
    """Once, 60 control ticks into the move to the case, the cube leaves the fingers and lands
    on the table below the hand (:class:`leracs.sim.perturb.Slip`, the experiment's injector)."""
    rig = service.rig
    assert isinstance(rig, SimRig)
    slip = Slip(rig.world, after_ticks=60)
    rig.robot.tick_listeners.append(slip.tick)

    def arm(event: StepEventModel) -> None:
        if event.call == f'move_to_marker("{CASE}")' and event.status == "running":
            slip.arm()

    return arm


def test_a_held_object_slips_once_during_transport(service: SessionService) -> None:
    session = _approved(service)
    outcome = session.execute(_slip_during_transport(service))
    assert outcome.goal_reached, outcome.summary()
    assert outcome.recoveries == 1
    first = next(t for t in service.store.turns(session.id) if "recovery" in t.data)
    assert first.data["recovery"]["kind"] == "dropped"
    assert _inside(service, CUBE, CASE)


def test_an_object_taken_away_ends_with_a_clear_message(service: SessionService) -> None:
    session = _approved(service)
    world = _world(service)
    world.set_object_pose(_spec(world, CUBE), [1.6, 1.6, -0.72])  # on the floor, out of every view
    outcome = session.execute()
    assert not outcome.goal_reached and outcome.recoveries == 1
    assert 'marker "3", which is no longer on the table' in outcome.failure
    last = [t for t in service.store.turns(session.id) if "recovery" in t.data][-1]
    assert last.kind is TurnKind.ERROR and "the goal can no longer be reached" in last.text
    assert session.machine.state is State.AWAITING_INSTRUCTION


def test_without_recovery_the_slip_ends_the_trial(service: SessionService, tmp_path: Path) -> None:
    session = _approved(service)
    session.recovery = RecoveryPolicy(enabled=False)
    outcome = session.execute(_slip_during_transport(service))
    assert not outcome.goal_reached and outcome.recoveries == 0
    assert "dropped" in outcome.failure
    assert not _inside(service, CUBE, CASE)
