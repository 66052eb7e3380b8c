"""The kind of each persona turn on a plan, and the plan tries: in the trial record, the row,
the CSV, the report, and the profile persona's short moves (the validation experiment's
classification of :mod:`leracs.experiments.human_feedback`)."""

from __future__ import annotations

import random
from collections.abc import Iterator
from pathlib import Path

import pytest

from leracs.experiments.human_feedback import SHORT_KINDS, Outcome
from leracs.experiments.personas.agent import PlanView, Reply, TrialBrief
from leracs.experiments.personas.driver import MAX_ROUNDS, feedback_kind, run_trial
from leracs.experiments.personas.models import Persona, PersonaCategory
from leracs.experiments.personas.profiles import ProfilePersona, profile_personas
from leracs.experiments.personas.report import persona_report_markdown
from leracs.experiments.personas.rows import (
    ROW_COLUMNS,
    feedback_kind_counts,
    has_current_columns,
    read_rows,
    row_from_record,
    write_rows,
)
from leracs.experiments.scenarios import Verdict, scenario
from leracs.scene.entities import State
from leracs.scene.environment import Environment, table_environment
from leracs.scene.settings import make_layout
from leracs.session.service import SessionService
from tests.experiments.personas.test_driver import BAD, GOOD, ScriptAgent
from tests.session.conftest import fake_service


@pytest.fixture
def service(tmp_path: Path) -> Iterator[SessionService]:
    svc = fake_service(tmp_path / "out")
    yield svc
    svc.close()


def _trial(service: SessionService, agent: ScriptAgent):  # type: ignore[no-untyped-def]
    session = service.create_session(title="persona feedback kinds")
    return run_trial(session, agent, scenario("simple", 7), seed=3)


def test_reply_kinds() -> None:
    assert feedback_kind(Reply.approve()) == "approve"
    assert feedback_kind(Reply.feedback("  ")) == "approve"  # nothing said on a plan approves it
    assert feedback_kind(Reply.feedback("no, into the blue case", "destination")) == "destination"
    assert feedback_kind(Reply.feedback("what a nice plan")) == "other"
    assert feedback_kind(Reply.instruction(GOOD)) == "restate"
    assert feedback_kind(Reply.instruction("the blue one", "answer")) == "answer"


def test_the_first_plan_approved_is_one_try_and_one_approval(service: SessionService, expert: Persona) -> None:
    record = _trial(service, ScriptAgent(expert, [], GOOD, []))
    assert record.feedback_kinds == ["approve"] and record.plan_tries == 1 and record.task_ok
    row = row_from_record(record, planner="rule", interpreter="fake")
    assert (row.feedback_kinds, row.plan_tries, row.first_plan) == ("approve", 1, True)


def test_each_turn_on_a_plan_is_recorded_in_order(service: SessionService, expert: Persona, tmp_path: Path) -> None:
    replies = [Reply.feedback(BAD, "destination"), Reply.feedback("what a nice plan"), Reply.instruction(GOOD)]
    record = _trial(service, ScriptAgent(expert, [], GOOD, replies))
    assert record.feedback_kinds == ["destination", "other", "restate", "approve"]
    assert record.plan_tries == 4 == 1 + record.task_rounds and record.tries == 4
    assert record.task_ok  # the approved plan is the restated one's

    row = row_from_record(record, planner="rule", interpreter="fake")
    assert row.feedback_kinds == "destination,other,restate,approve" and not row.first_plan
    path = write_rows(tmp_path / "rows.csv", [row])
    back = read_rows(path)
    assert back == [row] and back[0].kinds == ["destination", "other", "restate", "approve"]
    assert feedback_kind_counts(back) == {"approve": 1, "destination": 1, "other": 1, "restate": 1}


def test_refused_approvals_and_rounds_run_out(service: SessionService, expert: Persona) -> None:
    unclear = [Reply.approve()] + [Reply.instruction("do a little dance")] * 6
    record = _trial(service, ScriptAgent(expert, [], "do a little dance", unclear))
    # the refused approval and MAX_ROUNDS - 1 restatements were given; the last reply found no round left
    assert record.feedback_kinds == ["approve"] + ["restate"] * (MAX_ROUNDS - 1)
    assert record.plan_tries == 1 + MAX_ROUNDS and not record.plan_approved


def _env() -> Environment:
    return table_environment([s.entity for s in make_layout("simple", 0).objects])


class Always(random.Random):
    """Every draw says yes (random() = 0) and picks the first choice."""

    def random(self) -> float:
        return 0.0


def test_the_profile_persona_gives_the_kind_of_its_short_move() -> None:
    persona = next(p for p in profile_personas(5) if p.category is PersonaCategory.AVERAGE)
    agent = ProfilePersona(persona)
    goal = scenario("simple", 7)
    agent.begin(TrialBrief("simple", 7, goal.goal_instruction))
    agent.rng = Always()
    truth = _env()
    blue_cube = next(o for o in truth.objects if o.name == "blue_cube")
    red_case = next(o for o in truth.objects if o.name == "red_case")
    wrong = Outcome(truth.with_states({blue_cube: State.inside(red_case)}))

    def view(round_: int) -> PlanView:
        return PlanView(
            text="", plan=None, approvable=True, question="", error="",
            verdict=Verdict(ok=False, reason="the blue cube is not inside the blue case"),
            instruction=GOOD, environment=truth, round=round_, rounds_left=MAX_ROUNDS - round_,
            goal=goal.goal, truth=truth, outcome=wrong,
        )

    replies = [agent.review_plan(view(n)) for n in range(3)]
    assert [r.action for r in replies] == ["feedback", "feedback", "instruction"]
    assert [r.kind for r in replies[:2]] == ["destination", "destination"] and replies[2].kind == "restate"
    assert all(r.kind in SHORT_KINDS for r in replies[:2])
    assert "blue case" in replies[0].text


def test_the_report_shows_the_turns_by_kind(tmp_path: Path) -> None:
    from tests.experiments.personas.test_rows_report import row

    rows = [
        row("0001", "child", 1, 1, 1, plan_tries=1, feedback_kinds="approve"),
        row("0001", "child", 2, 1, 1, plan_tries=2, feedback_kinds="answer,approve"),
        row("0002", "saboteur", 1, 1, 0, plan_tries=3, feedback_kinds="destination,restate,approve"),
    ]
    text = persona_report_markdown(rows)
    section = text.split("Turns on the plans by kind", 1)[1]
    header = next(line for line in section.splitlines() if line.startswith("| Persona type"))
    cells = [c.strip() for c in header.strip("|").split("|")]
    assert cells == ["Persona type", "Plan tries", "First plan right", "answer", "approve", "destination", "restate"]
    child = next(line for line in section.splitlines() if line.startswith("| Cognitively Limited"))
    assert [c.strip() for c in child.strip("|").split("|")][3:] == ["1", "2", "0", "0"]


def test_a_results_file_of_older_columns_is_recognised(tmp_path: Path) -> None:
    path = tmp_path / "old.csv"
    old = [c for c in ROW_COLUMNS if c not in ("plan_tries", "feedback_kinds")]
    path.write_text(",".join(old) + "\n")
    assert not has_current_columns(path)
    write_rows(path, read_rows(path))
    assert has_current_columns(path)
