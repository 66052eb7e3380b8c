"""The persona driver over a real ChatSession (fake rig and rule planner): turns, rounds, errors."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from leracs.errors import UsageError
from leracs.experiments.personas.acceptance import AcceptanceRatings, Phase
from leracs.experiments.personas.agent import (
    EnvironmentView,
    Experience,
    InstructionView,
    PlanView,
    Reply,
    TrialBrief,
)
from leracs.experiments.personas.driver import MAX_ROUNDS, describe_table, named_as_on_table, run_trial
from leracs.experiments.personas.models import Persona
from leracs.experiments.scenarios import scenario
from leracs.perception.camera import Frame
from leracs.scene.entities import Entity, State
from leracs.scene.environment import table_environment
from leracs.session.components import Observation
from leracs.session.events import Role, TurnKind
from leracs.session.rig import Rig
from leracs.session.service import SessionService
from tests.session.conftest import fake_service
from tests.session.fakes import FakeInterpreter

GOOD = "put the blue cube in the blue case"
BAD = "put the blue cube in the red case"


class ScriptAgent:
    """A persona that says what it is told to, and remembers what it was shown."""

    kind = "script"

    def __init__(self, persona: Persona, env: list[Reply], instruction: str, plan: list[Reply]) -> None:
        self.persona = persona
        self.env_replies = list(env)
        self.instruction = instruction
        self.plan_replies = list(plan)
        self.env_views: list[EnvironmentView] = []
        self.plan_views: list[PlanView] = []
        self.experience: Experience | None = None
        self.briefs: list[TrialBrief] = []

    def begin(self, brief: TrialBrief) -> None:
        self.briefs.append(brief)

    def rate(self, phase: Phase, experience: Experience | None = None) -> AcceptanceRatings:
        self.experience = experience
        value = 1 if phase == "before" else 2
        return AcceptanceRatings(ratings={n: value for n in range(1, 10)})

    def review_environment(self, view: EnvironmentView) -> Reply:
        self.env_views.append(view)
        return self.env_replies.pop(0) if self.env_replies else Reply.approve()

    def write_instruction(self, view: InstructionView) -> str:
        return self.instruction

    def review_plan(self, view: PlanView) -> Reply:
        self.plan_views.append(view)
        return self.plan_replies.pop(0) if self.plan_replies else Reply.approve()


class WrongInterpreter(FakeInterpreter):
    """Sees the red cube inside the blue case, wherever it is."""

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        seen = super().observe(frame, rig)
        env = seen.environment
        red, blue = (next(o for o in env.objects if o.name == n) for n in ("red_cube", "blue_case"))
        seen.environment = env.with_states({red: State.inside(blue)})
        return seen


@pytest.fixture
def service(tmp_path: Path) -> Iterator[SessionService]:
    svc = fake_service(tmp_path / "out")
    yield svc
    svc.close()


def _run(service: SessionService, agent: ScriptAgent, number: int = 7):  # type: ignore[no-untyped-def]
    session = service.create_session(title="persona test")
    return session, run_trial(session, agent, scenario("simple", number), seed=3)


def test_a_clean_trial_is_recorded_turn_by_turn(service: SessionService, expert: Persona) -> None:
    agent = ScriptAgent(expert, [], GOOD, [])
    session, record = _run(service, agent)
    assert record.environment_ok and record.task_ok and record.plan_approved
    assert (record.environment_rounds, record.task_rounds, record.tries, record.errors.total) == (0, 0, 1, 0)
    assert record.before is not None and record.before.usefulness == pytest.approx(0.6)  # (1 - 1 + 1 + 1 + 1) / 5
    assert record.after is not None and record.after.satisfaction == pytest.approx(0.0)  # (2 + 2 - 2 - 2) / 4
    assert agent.briefs == [TrialBrief("simple", 7, scenario("simple", 7).goal_instruction, "b", 3)]
    assert agent.experience is not None and agent.experience.task_ok
    view = agent.env_views[0]
    assert view.truth is not None and "the blue cube (marker 4) is on the table" in view.table_text
    assert agent.plan_views[0].approvable and agent.plan_views[0].verdict is not None
    turns = service.store.load(session.id).turns
    kinds = [(t.role, t.kind) for t in turns]
    assert (Role.USER, TurnKind.INSTRUCTION) in kinds and kinds.count((Role.USER, TurnKind.APPROVAL)) == 2
    notes = [t.text for t in turns if t.role is Role.SYSTEM]
    assert any(n.startswith(f"Persona {expert.id} {expert.name}") for n in notes)
    assert any("ratings before" in n for n in notes) and any("ratings after" in n for n in notes)


def test_contradicting_instruction_and_approving_a_plan_that_misses(service: SessionService, expert: Persona) -> None:
    _, record = _run(service, ScriptAgent(expert, [], BAD, []))
    assert record.plan_approved and not record.task_ok
    assert record.errors.instruction_contradicts == 1 and record.errors.plan_misses_goal == 1
    assert record.errors.total == 2 and "not inside" in record.verdict


def test_feedback_that_breaks_a_good_plan_then_a_new_instruction(service: SessionService, expert: Persona) -> None:
    agent = ScriptAgent(expert, [], GOOD, [Reply.feedback(BAD), Reply.instruction(GOOD)])
    _, record = _run(service, agent)
    assert record.task_ok and record.task_rounds == 2 and record.tries == 3
    assert record.errors.feedback_breaks == 1 and record.errors.total == 1
    assert [v.verdict.ok for v in agent.plan_views if v.verdict is not None] == [True, False, True]
    assert record.instructions == [GOOD, GOOD]


def test_environment_feedback_that_breaks_it(service: SessionService, expert: Persona) -> None:
    agent = ScriptAgent(expert, [Reply.feedback("there is no red case")], GOOD, [])
    _, record = _run(service, agent)
    assert not record.environment_ok and record.environment_rounds == 1
    assert record.errors.feedback_breaks == 1 and record.errors.environment_approved_wrong == 1
    assert "removed" in agent.env_views[1].reply


def test_a_wrong_environment_corrected_or_approved(tmp_path: Path, expert: Persona) -> None:
    from tests.session.fakes import FakePlanner, FakeRig

    wrong = SessionService(
        fake_service(tmp_path / "a").config,
        rig=FakeRig(),
        planner_factory=lambda name: FakePlanner(),
        interpreter=WrongInterpreter(),
    )
    try:
        fix = ScriptAgent(expert, [Reply.feedback("the red cube is on the table")], GOOD, [])
        _, fixed = _run(wrong, fix)
        assert fixed.environment_ok and fixed.errors.total == 0 and fixed.environment_rounds == 1
        _, approved = _run(wrong, ScriptAgent(expert, [], GOOD, []))
        assert not approved.environment_ok and approved.errors.environment_approved_wrong == 1
    finally:
        wrong.close()


def test_rounds_are_capped_and_refusals_count(service: SessionService, expert: Persona) -> None:
    chatty = [Reply.feedback("the red cube is on the table")] * 6
    unclear = [Reply.approve()] + [Reply.instruction("do a little dance")] * 6
    agent = ScriptAgent(expert, chatty, "do a little dance", unclear)
    session, record = _run(service, agent)
    assert record.environment_rounds == MAX_ROUNDS and record.environment_ok
    assert record.task_rounds == MAX_ROUNDS and not record.plan_approved and not record.task_ok
    assert record.tries == 1 + 2 * MAX_ROUNDS
    assert all(not v.approvable and v.verdict is None for v in agent.plan_views)
    notes = [t.text for t in service.store.load(session.id).turns if t.role is Role.SYSTEM]
    assert any(n.startswith("This plan cannot be approved") for n in notes)
    assert any("No feedback rounds left for the environment" in n for n in notes)


def test_the_session_must_be_new(service: SessionService, expert: Persona) -> None:
    session = service.create_session()
    session.snapshot()
    with pytest.raises(UsageError, match="new session"):
        run_trial(session, ScriptAgent(expert, [], GOOD, []), scenario("simple", 7))


def test_table_words_and_renaming_by_marker() -> None:
    red, blue_case = Entity(name="red_cube", marker_id="3"), Entity(name="blue_case", marker_id="1")
    truth = table_environment([red, blue_case], {red: State.inside(blue_case)})
    assert describe_table(truth) == (
        "the red cube (marker 3) is in the blue case (marker 1); the blue case (marker 1) is on the table."
    )
    confused = table_environment(
        [Entity(name="blue_cube", marker_id="3"), Entity(name="red_case", marker_id="1")],
        {Entity(name="blue_cube", marker_id="3"): State.inside(Entity(name="red_case", marker_id="1"))},
    )
    assert named_as_on_table(confused, truth).same_as(truth)
