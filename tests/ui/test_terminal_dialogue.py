"""The conversation in the terminal, with the symbolic planner: each row of the table of
things a new user typed (answers, corrections, confirmations and follow-ups act on the
plan being discussed)."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from leracs.planning.registry import Planner, make_planner
from leracs.session.machine import State
from leracs.session.service import SessionService
from leracs.ui.terminal import TerminalChat
from tests.session.conftest import fake_service
from tests.session.tables import table_service


@pytest.fixture(scope="module")
def symbolic() -> Planner:
    return make_planner("symbolic")


def _talk(service: SessionService, *lines: str) -> tuple[list[str], object]:
    """Run the terminal chat on *lines* (the first empty line approves the environment)."""
    out = io.StringIO()
    script = "\n".join(["", *lines]) + "\n"
    result = TerminalChat(service, input_stream=io.StringIO(script), output=out).run()
    return out.getvalue().splitlines(), result


def _plans(lines: list[str]) -> list[str]:
    return [line for line in lines if line.startswith("Robot: Plan:")]


def test_a_correction_edits_the_destination(tmp_path: Path, symbolic: Planner) -> None:
    service = fake_service(tmp_path, planner=symbolic)
    lines, result = _talk(service, "Put the red cube in the red case", "No, into the blue case", "")
    assert _plans(lines) == [
        "Robot: Plan: Put the red cube into the red case.",
        "Robot: Plan: Put the red cube into the blue case.",
    ]
    assert not any("What should I do with" in line for line in lines)
    changed = next(line for line in lines if line.startswith("Robot: Changed:"))
    assert "the blue case" in changed and "no longer" in changed
    assert result.goal_reached  # type: ignore[attr-defined]
    ends = service.rig.ground_truth().to_thesis_dict()["object_states"]
    assert ends['<red_cube(marker_id:"3")>'] == 'inside_something(<blue_case(marker_id:"1")>)'


def test_feedback_the_plan_already_meets_keeps_it(tmp_path: Path, symbolic: Planner) -> None:
    service = fake_service(tmp_path, planner=symbolic)
    lines, _ = _talk(service, "Stack the two cubes", "red on top", "q")
    assert _plans(lines) == ["Robot: Plan: Stack the red cube on the blue cube."]  # not planned again
    assert any(line.startswith("Robot: The plan already does that") and "I kept it" in line for line in lines)
    assert not any("Where should the object go" in line for line in lines)
    session = service.session(service.store.sessions()[0].id)
    assert session.machine.state is State.PLAN_REVIEW and "approve" in session.allowed()


def test_an_answer_fills_the_question_asked(tmp_path: Path, symbolic: Planner) -> None:
    service = table_service(tmp_path, "complex", symbolic)
    lines, _ = _talk(
        service, "Put both long pieces into the blue box", "I mean the yellow rectangle and the green rectangle", "q"
    )
    asked = lines.index('Robot: What does "both" refer to? Please name the object.')
    assert lines[asked + 2] == "You: I mean the yellow rectangle and the green rectangle"
    assert not any(line.startswith("Robot: I did not understand") for line in lines)
    plan = _plans(lines)[-1]
    assert "the yellow rectangle" in plan and "the green rectangle" in plan and "blue case" in plan
    session = service.session(service.store.sessions()[0].id)
    assert session.plan is not None and session.plan.goal is not None
    placed = sorted(m for lit in session.plan.goal.literals for m in lit.slots()["object"])
    assert placed == ["0", "5"]


def test_a_follow_up_refers_to_what_was_moved(tmp_path: Path, symbolic: Planner) -> None:
    service = fake_service(tmp_path, planner=symbolic)
    lines, _ = _talk(service, "Put the red cube in the blue case", "", "now give it to me", "", "q")
    assert not any('What does "it" refer to' in line for line in lines)
    assert _plans(lines)[-1] == "Robot: Plan: Hand the red cube over to you."
    assert sum(line.startswith("Robot: Goal reached") for line in lines) == 2
    ends = service.rig.ground_truth().to_thesis_dict()["object_states"]
    assert ends['<red_cube(marker_id:"3")>'] == "inside_hand()"


def test_a_question_and_a_negation_keep_the_plan_approvable(tmp_path: Path, symbolic: Planner) -> None:
    service = fake_service(tmp_path, planner=symbolic)
    lines, _ = _talk(
        service,
        "Put the red cube in the red case",
        "Why does the red cube go into the red case? Don't put it in the red case.",
        "q",
    )
    assert not any("(no steps)" in line for line in lines)
    said = next(line for line in lines if line.startswith("Robot: The plan does that because"))
    assert "Where should it go instead of the red case" in said and "the blue case (marker 1)" in said
    session = service.session(service.store.sessions()[0].id)
    assert session.plan is not None and len(session.plan.task_cohesion.task_sequence) == 8
    assert "approve" in session.allowed()
    assert session.dialogue.pending is not None and session.dialogue.pending.slot == "destination"
    # the awaited destination, answered in a few words
    session.feedback("into the blue case")
    assert session.plan is not None and session.plan.goal is not None
    assert [lit.slots() for lit in session.plan.goal.literals] == [{"object": ["3"], "container": ["1"]}]


def test_enter_on_an_open_question_says_how_to_go_on(tmp_path: Path, symbolic: Planner) -> None:
    service = fake_service(tmp_path, planner=symbolic)
    lines, _ = _talk(service, "put the cube in the red case", "", "", "the blue one", "q")
    question = next(line for line in lines if line.startswith('Robot: Which one do you mean by "the cube"'))
    after = lines[lines.index(question) + 1 :]
    enters = [i for i, line in enumerate(after) if line == "You: "]
    replies = [after[i + 1] for i in enters[:2]]
    assert len(set(replies)) == 2 and question not in replies  # never the same line again
    assert all("red cube (marker 3)" in r and "blue cube (marker 4)" in r for r in replies)
    assert "(!) the planner asks" not in "\n".join(after)
    assert _plans(lines)[-1] == "Robot: Plan: Put the blue cube into the red case."


def test_a_resumed_session_keeps_the_open_question(tmp_path: Path, symbolic: Planner) -> None:
    service = fake_service(tmp_path, planner=symbolic)
    _talk(service, "put the cube in the red case", "q")
    sid = service.store.sessions()[0].id
    service.close()
    again = fake_service(tmp_path, planner=symbolic)
    session = again.session(sid)
    assert session.dialogue.pending is not None and session.dialogue.pending.slot == "object"
    session.feedback("the red one")
    assert session.plan is not None and session.plan.goal is not None
    assert [lit.slots() for lit in session.plan.goal.literals] == [{"object": ["3"], "container": ["2"]}]


def test_feedback_that_may_mean_two_edits_asks_and_keeps_the_plan(tmp_path: Path, symbolic: Planner) -> None:
    service = fake_service(tmp_path, planner=symbolic)
    lines, _ = _talk(
        service, "Put the red cube in the red case", "no, the blue one", "the other one", "the blue case", "q"
    )
    asks = [line for line in lines if line.startswith("Robot: I kept the plan. Which do you mean:")]
    assert len(asks) == 2
    assert all(
        "the blue cube instead of the red cube" in a and "the blue case instead of the red case" in a for a in asks
    )
    assert _plans(lines) == [
        "Robot: Plan: Put the red cube into the red case.",
        "Robot: Plan: Put the red cube into the blue case.",
    ]
