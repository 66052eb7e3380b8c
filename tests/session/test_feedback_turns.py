"""Feedback turns read by their discourse marker and the slot they edit, through the chat
session with the symbolic planner (the fake rig's table: red cube 3, blue cube 4, red case
2, blue case 1)."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.planning.registry import Planner, make_planner
from leracs.session.chat import ChatSession
from leracs.session.machine import State
from tests.session.conftest import fake_service


@pytest.fixture(scope="module")
def symbolic() -> Planner:
    return make_planner("symbolic")


def _session(tmp_path: Path, planner: Planner, instruction: str) -> ChatSession:
    service = fake_service(tmp_path, planner=planner)
    session = service.create_session()
    session.snapshot()
    session.approve()
    session.instruction(instruction)
    return session


def _goal(session: ChatSession) -> list[dict[str, object]]:
    assert session.plan is not None and session.plan.task_cohesion.task_sequence, "no plan to run"
    goal = session.dialogue.goal
    assert goal is not None
    return [lit.model_dump(exclude_none=True) for lit in goal.literals]


def _inside(obj: str, case: str) -> dict[str, object]:
    return {"type": "inside", "object": [obj], "container": [case]}


def _on(obj: str, support: str) -> dict[str, object]:
    return {"type": "on_top", "object": [obj], "support": [support]}


def _hand(obj: str) -> dict[str, object]:
    return {"type": "hand_over", "object": [obj]}


def test_an_unknown_verb_one_edit_from_one_verb_is_read_and_the_reply_says_so(
    tmp_path: Path, symbolic: Planner
) -> None:
    session = _session(tmp_path, symbolic, "pu the red cube in the red case.")
    assert _goal(session) == [_inside("3", "2")]
    assert session.plan is not None and 'Reading "pu" as "put"' in session.plan.instruction_summary


@pytest.mark.parametrize(
    ("feedback", "expected"),
    [
        ("hmm, actually the blue case would be better", [_inside("3", "1")]),
        ("oops, wrong case - the blue one", [_inside("3", "1")]),
        ("Please change the case to the blue one.", [_inside("3", "1")]),
        ("Could you use the blue case instead?", [_inside("3", "1")]),
        ("Actually, the blue cube goes there, not the red one.", [_inside("4", "2")]),
        ("no no, the blue cube, not the red one", [_inside("4", "2")]),
        ("plus the blue cube in the blue case", [_inside("3", "2"), _inside("4", "1")]),
        ("oh, one more thing: give me the blue cube", [_inside("3", "2"), _hand("4")]),
    ],
)
def test_a_discourse_marker_and_a_phrase_edit_one_slot_of_the_goal(
    tmp_path: Path, symbolic: Planner, feedback: str, expected: list[dict[str, object]]
) -> None:
    session = _session(tmp_path, symbolic, "Put the red cube in the red case.")
    session.feedback(feedback)
    assert _goal(session) == expected
    assert session.machine.state is State.PLAN_REVIEW


@pytest.mark.parametrize(
    "words", ["sure, do it", "that works", "perfect, go", "yeah that looks right to me, off you go"]
)
def test_an_approval_in_words_approves(tmp_path: Path, symbolic: Planner, words: str) -> None:
    session = _session(tmp_path, symbolic, "Put the red cube in the red case.")
    session.feedback(words)
    assert session.machine.state is State.PLAN_APPROVED


@pytest.mark.parametrize("words", ["not quite", "fine, but not yet", "ok so marker 4"])
def test_words_beside_a_negation_or_an_object_do_not_approve(tmp_path: Path, symbolic: Planner, words: str) -> None:
    session = _session(tmp_path, symbolic, "Put the red cube in the red case.")
    session.feedback(words)
    assert session.machine.state is not State.PLAN_APPROVED


def test_an_exception_after_any_rules_one_object_out(tmp_path: Path, symbolic: Planner) -> None:
    session = _session(tmp_path, symbolic, "Give me a block.")
    session.feedback("any of them except the red one")
    assert _goal(session) == [_hand("4")]


@pytest.mark.parametrize(
    ("feedback", "expected"),
    [
        ("sorry is wrong, the blue cube must be on the red cube", [_on("4", "3")]),
        ("on the blue cube, not the red case", [_on("3", "4")]),
    ],
)
def test_a_correction_that_restates_a_slot_replaces_it(
    tmp_path: Path, symbolic: Planner, feedback: str, expected: list[dict[str, object]]
) -> None:
    first = "Put the red cube on the blue cube." if "must" in feedback else "Put the red cube in the red case."
    session = _session(tmp_path, symbolic, first)
    session.feedback(feedback)
    assert _goal(session) == expected


def test_do_not_use_rules_one_object_out(tmp_path: Path, symbolic: Planner) -> None:
    session = _session(tmp_path, symbolic, "Give me a block.")
    session.feedback("Please do not use the red cube.")
    assert _goal(session) == [_hand("4")]


@pytest.mark.parametrize("follow_up", ["now the other cube in the same case", "now put the blue cube in there too"])
def test_a_follow_up_names_the_place_of_the_task_that_ran(tmp_path: Path, symbolic: Planner, follow_up: str) -> None:
    session = _session(tmp_path, symbolic, "Put the red cube in the red case.")
    session.approve()
    assert session.execute().goal_reached
    session.snapshot()
    session.approve()
    session.instruction(follow_up)
    assert _goal(session) == [_inside("4", "2")]
