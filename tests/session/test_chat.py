import json
from pathlib import Path

import pytest

from leracs.errors import UsageError
from leracs.session.events import Role, TurnKind
from leracs.session.machine import SessionStateError, State
from leracs.session.service import SessionService
from leracs.session.store import Store
from tests.session.conftest import fake_service
from tests.session.fakes import BadPlanner, CrashingPlanner


def _ready(service: SessionService, instruction: str = "put the red cube in the red case"):  # type: ignore[no-untyped-def]
    session = service.create_session()
    session.snapshot()
    session.approve()
    session.instruction(instruction)
    return session


def test_a_whole_conversation_reaches_the_goal_and_is_stored(service: SessionService) -> None:
    session = service.create_session()
    turns = session.snapshot()
    assert [t.kind for t in turns] == [TurnKind.IMAGE, TurnKind.ENVIRONMENT, TurnKind.TEXT]
    assert "Feedback for environment" in turns[-1].text
    assert (service.store.session_dir(session.id) / turns[0].data["images"]["annotated"]).is_file()
    session.approve()
    assert session.machine.state is State.AWAITING_INSTRUCTION
    turns = session.instruction("put the red cube in the red case")
    plan_turn = next(t for t in turns if t.kind is TurnKind.PLAN)
    assert 'pick("3")' in plan_turn.text and "pick the red cube." in plan_turn.text
    assert plan_turn.data["check"]["ok"] is True
    turns = session.approve()
    saved = service.store.session_dir(session.id) / "0.json"
    assert saved.is_file() and json.loads(saved.read_text())["task_cohesion"]["task_sequence"][4] == 'pick("3")'
    steps = []
    outcome = session.execute(steps.append)
    assert outcome.goal_reached and outcome.completed == outcome.total == 8
    assert [s.status for s in steps].count("done") == 8
    assert session.machine.state is State.AWAITING_INSTRUCTION
    assert session.environment is not None
    assert (
        str(session.environment.state_of('<red_cube(marker_id:"3")>')) == 'inside_something(<red_case(marker_id:"2")>)'
    )
    stored = service.store.counts(session.id)
    assert stored["events"] == 16 and stored["plans"] == 1 and stored["checks"] == 1
    assert stored["environments"] == 2 and stored["images"] == 4
    kinds = [t.kind for t in service.store.turns(session.id)]
    assert kinds.count(TurnKind.OUTCOME) == 1
    assert service.store.session(session.id).title == "put the red cube in the red case"


def test_the_outcome_names_where_the_observation_differs(service: SessionService) -> None:
    session = _ready(service)
    session.approve()
    # Someone takes the blue cube away... into the red case, behind the robot's back.
    service.rig.robot.objects["4"] = service.rig.robot.objects["2"].copy()  # type: ignore[attr-defined]
    outcome = session.execute()
    assert outcome.executed and not outcome.goal_reached
    assert any("blue_cube" in d for d in outcome.differences)
    assert "differs" in outcome.summary()


def test_environment_feedback_revises_and_counts_rounds(service: SessionService) -> None:
    session = service.create_session()
    session.snapshot()
    turns = session.feedback("the red cube is marker 4")
    assert turns[0].role is Role.USER and turns[0].kind is TurnKind.FEEDBACK
    assert session.environment is not None and session.environment.by_marker("4").name == "red_cube"  # type: ignore[union-attr]
    assert "3 feedback rounds left" in turns[1].text
    turns = session.feedback("paint it pink")
    assert turns[1].kind is TurnKind.ERROR and session.machine.environment_rounds == 1
    for _ in range(3):
        session.feedback("the red cube is marker 3")
    with pytest.raises(SessionStateError, match="no feedback rounds left"):
        session.feedback("the red cube is marker 4")
    session.feedback("")  # an empty line approves
    assert session.machine.state is State.AWAITING_INSTRUCTION


def test_plan_feedback_replans_with_the_feedback(service: SessionService) -> None:
    session = _ready(service)
    session.feedback("and also put the blue cube in the blue case")
    planner = service.planner("fake")
    assert planner.calls[-1] == "put the red cube in the red case. and also put the blue cube in the blue case"  # type: ignore[attr-defined]
    assert session.plan is not None and 'pick("4")' in session.plan.task_cohesion.task_sequence
    assert session.machine.plan_rounds == 1


def test_a_question_or_a_failed_check_cannot_be_approved(tmp_path: Path) -> None:
    service = fake_service(tmp_path)
    session = _ready(service, "crush the red cube")
    assert any(t.kind is TurnKind.QUESTION for t in service.store.turns(session.id))
    with pytest.raises(UsageError, match="planner asks"):
        session.approve()
    bad = fake_service(tmp_path / "bad", planner=BadPlanner())
    session = _ready(bad)
    assert session.check_report is not None and not session.check_report.summary.ok
    assert "unknown primitive crush()" in session.check_report.summary.issues[0]
    with pytest.raises(UsageError, match="did not pass the check"):
        session.approve()
    with pytest.raises(SessionStateError):
        session.execute()


def test_long_and_empty_text_is_refused(service: SessionService) -> None:
    session = service.create_session()
    session.snapshot()
    session.approve()
    with pytest.raises(UsageError, match="at most 2000"):
        session.instruction("x" * 2001)
    with pytest.raises(UsageError, match="empty"):
        session.instruction("   ")


def test_a_restarted_service_resumes_the_session(tmp_path: Path) -> None:
    first = fake_service(tmp_path)
    session = _ready(first)
    before = [t.model_dump() for t in first.store.turns(session.id)]
    first.close()

    second = fake_service(tmp_path)
    resumed = second.session(session.id)
    assert resumed.machine.state is State.PLAN_REVIEW
    assert [t.model_dump() for t in second.store.turns(session.id)] == before
    assert resumed.plan is not None and resumed.markers.keys() == {"1", "2", "3", "4"}
    resumed.approve()
    assert resumed.execute().goal_reached
    assert [s.id for s in second.summaries()] == [session.id]


def test_an_execution_cut_by_a_crash_asks_for_a_new_snapshot(tmp_path: Path) -> None:
    service = fake_service(tmp_path)
    session = _ready(service)
    session.approve()
    session.start_execution()  # ... and the process dies here
    service.store.close()
    resumed = fake_service(tmp_path).session(session.id)
    assert resumed.machine.state is State.NEW
    assert "interrupted" in Store(tmp_path).turns(session.id)[-1].text
    resumed.snapshot()
    assert resumed.machine.state is State.ENVIRONMENT_REVIEW


def test_rig_work_runs_on_one_thread(tmp_path: Path) -> None:
    service = fake_service(tmp_path, threaded=True)
    session = _ready(service)
    session.approve()
    assert session.execute().goal_reached
    session.detect()
    assert len(service.rig.threads) == 1  # type: ignore[attr-defined]
    service.close()


def test_a_crashing_planner_is_reported_not_fatal(tmp_path: Path) -> None:
    service = fake_service(tmp_path, planner=CrashingPlanner())
    session = _ready(service)
    last = [t for t in service.store.turns(session.id) if t.kind is TurnKind.ERROR][-1]
    assert last.text == "No plan: the planner failed (ValueError: index out of range)"
    assert session.machine.state is State.PLAN_REVIEW and session.plan is None
    with pytest.raises(UsageError, match="no plan to approve"):
        session.approve()


def test_a_killed_session_resumes_and_corrects_the_plan_from_its_stored_goal(tmp_path: Path) -> None:
    from leracs.planning.goal import Inside, Intent
    from leracs.planning.symbolic import SymbolicPlanner
    from leracs.session.service import ServiceConfig
    from tests.session.fakes import FakeInterpreter, FakeRig

    def symbolic_service() -> SessionService:
        return SessionService(
            ServiceConfig(root=tmp_path, threaded=False, planner="symbolic"),
            rig=FakeRig(),
            planner_factory=lambda name: SymbolicPlanner(),
            interpreter=FakeInterpreter(),
        )

    first = symbolic_service()
    session = _ready(first, "Sort the blue block in the red case")
    assert session.plan is not None and session.plan.goal is not None
    assert session.plan.goal.literals == [Inside(object=["4"], container=["2"])]
    # The process dies here: nothing is closed, a new process opens the same folder.
    second = symbolic_service()
    try:
        resumed = second.session(session.id)
        assert resumed.machine.state is State.PLAN_REVIEW
        assert resumed.plan is not None and resumed.plan.intent == session.plan.intent  # read from the store
        resumed.feedback("No, the blue block should end in the blue case")
        assert resumed.plan is not None
        moves = [s for s in resumed.plan.task_cohesion.task_sequence if s.startswith(("pick", "place"))]
        assert moves == ['pick("4")', 'place("1")'] and resumed.plan.question == ""
        assert resumed.plan_id is not None
        stored = second.store.plan(resumed.id, resumed.plan_id).intent
        assert stored is not None
        assert Intent.model_validate(stored).goal.literals == [Inside(object=["4"], container=["1"])]
        resumed.approve()
        assert resumed.execute().goal_reached
    finally:
        second.close()
        first.close()
