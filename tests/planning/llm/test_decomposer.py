"""The decomposer: parse, check, automatic repairs, questions, feedback rounds."""

from __future__ import annotations

import pytest

from leracs.errors import UsageError
from leracs.planning.chat.base import ChatReply, ChatTimeoutError
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.planning.check import PlanCheckError
from leracs.planning.conversation import ConversationError, FeedbackLimitError, MessageTooLongError, TurnKind
from leracs.planning.llm.decomposer import Decomposer, LLMPlanner, asks_user
from leracs.planning.plan import parse_task_plan
from leracs.robot.markers import MarkerInfo
from tests.planning.conftest import recorded, setting_environment

COMPLEX = setting_environment("complex")
MARKERS = COMPLEX.marker_ids()
GOOD = recorded("sort_by_colour.txt")
CRUSH = recorded("sort_with_crush.txt")
QUESTION = recorded("question.txt")
INSTRUCTION = "Sort the blocks in the cases by color"


def test_a_good_reply_gives_a_checked_plan_with_the_predicted_environment() -> None:
    model = ScriptedChatModel([GOOD])
    outcome = Decomposer(model).decompose(INSTRUCTION, COMPLEX, MARKERS)
    assert outcome.ok and outcome.repairs == 0 and outcome.question == ""
    plan = outcome.checked_plan
    assert plan.task_cohesion.task_sequence[:2] == ["all_update()", "init_constraints()"]
    # The reply wrote on_something(<case>); the session uses the checker's inside_something.
    assert (
        str(plan.environment_after.state_of('<blue_cube(marker_id:"4")>'))
        == 'inside_something(<blue_case(marker_id:"1")>)'
    )
    assert model.requests[0].reply_format is not None and model.requests[0].reply_format.json_schema is not None


def test_an_invented_primitive_goes_back_to_the_model_with_the_checker_s_message() -> None:
    model = ScriptedChatModel([CRUSH, GOOD])
    outcome = Decomposer(model).decompose("Crush the red cube, then sort the blocks", COMPLEX, MARKERS)
    assert outcome.ok and outcome.repairs == 1
    repair = model.requests[1].messages[-1].content
    assert repair.startswith("Your last reply cannot be used: the plan fails the check")
    assert 'step 5 crush("3"): unknown primitive crush(); the known ones are all_update()' in repair


def test_an_unreadable_reply_is_repaired() -> None:
    model = ScriptedChatModel(["Sure! I will sort them for you.", GOOD])
    outcome = Decomposer(model).decompose(INSTRUCTION, COMPLEX)
    assert outcome.ok and outcome.repairs == 1
    assert "not a readable plan dictionary" in outcome.problems[0]


def test_a_truncated_reply_is_repaired() -> None:
    model = ScriptedChatModel([ChatReply(text=GOOD[: len(GOOD) // 2], finish_reason="length"), GOOD])
    outcome = Decomposer(model).decompose(INSTRUCTION, COMPLEX)
    assert outcome.ok and "cut off at the token limit" in outcome.problems[0]


def test_when_repairs_run_out_the_user_is_asked_and_no_plan_is_handed_out() -> None:
    model = ScriptedChatModel([CRUSH, CRUSH, CRUSH])
    outcome = Decomposer(model, max_repairs=2).decompose(INSTRUCTION, COMPLEX)
    assert not outcome.ok and outcome.repairs == 2 and len(outcome.problems) == 3
    assert outcome.question.startswith("No plan passed the check after 2 automatic repairs: ")
    assert "crush()" in outcome.question and "\n" not in outcome.question
    assert outcome.plan is not None and outcome.check is not None and not outcome.check.ok
    with pytest.raises(PlanCheckError):
        _ = outcome.checked_plan


def test_the_model_s_question_reaches_the_user_without_repairs() -> None:
    model = ScriptedChatModel([QUESTION])
    outcome = Decomposer(model).decompose("Do a backflip", COMPLEX)
    assert not outcome.ok and outcome.repairs == 0
    assert outcome.question.startswith("I cannot do a backflip")


@pytest.mark.parametrize(("question", "asks"), [("", False), ("None", False), ("n/a.", False), ("Which cube?", True)])
def test_empty_looking_questions_do_not_count(question: str, asks: bool) -> None:
    plan = parse_task_plan(GOOD).model_copy(update={"question": question})
    assert asks_user(plan) is asks


def test_feedback_continues_the_same_conversation_at_most_four_times() -> None:
    model = ScriptedChatModel([GOOD] * 6)
    decomposer = Decomposer(model)
    decomposer.decompose(INSTRUCTION, COMPLEX)
    for round_number in range(1, 5):
        outcome = decomposer.feedback("put the blue cube first")
        assert outcome.feedback_rounds == round_number
    sent = model.requests[-1].messages
    assert sum("put the blue cube first" in m.content for m in sent) == 4  # all rounds are in context
    assert INSTRUCTION in sent[11].content  # the query turn is still there
    assert [t.kind for t in decomposer.conversation.turns] == [TurnKind.QUERY, *[TurnKind.FEEDBACK] * 4]
    with pytest.raises(FeedbackLimitError, match="at most 4 feedback rounds"):
        decomposer.feedback("one more")
    decomposer.decompose("a new instruction", COMPLEX)  # a new instruction resets the count
    assert decomposer.feedback_rounds == 0


def test_feedback_needs_a_plan_first_and_text() -> None:
    decomposer = Decomposer(ScriptedChatModel([GOOD]))
    with pytest.raises(ConversationError, match="give an instruction first"):
        decomposer.feedback("more")
    with pytest.raises(UsageError, match="instruction is empty"):
        decomposer.decompose("  ", COMPLEX)
    decomposer.decompose(INSTRUCTION, COMPLEX)
    with pytest.raises(UsageError, match="feedback is empty"):
        decomposer.feedback(" ")


def test_chat_errors_reach_the_caller() -> None:
    model = ScriptedChatModel([ChatTimeoutError("no reply from the server within 1 s")])
    with pytest.raises(ChatTimeoutError):
        Decomposer(model).decompose(INSTRUCTION, COMPLEX)


def test_unstructured_mode_sends_no_schema() -> None:
    model = ScriptedChatModel([GOOD])
    Decomposer(model, structured=False).decompose(INSTRUCTION, COMPLEX)
    assert model.requests[0].reply_format is None


# ---- the LLM planner (registry protocol, session's revise) ------------------------------
def markers_of(ids: list[str]) -> dict[str, MarkerInfo]:
    import numpy as np

    return {m: MarkerInfo(m, np.zeros(3)) for m in ids}


def test_llm_planner_returns_checked_plans_and_revises_in_the_same_conversation() -> None:
    model = ScriptedChatModel([GOOD, GOOD])
    planner = LLMPlanner(model)
    plan = planner.plan(INSTRUCTION, COMPLEX, markers_of(MARKERS))
    assert not plan.asks_user
    assert (
        str(plan.environment_after.state_of('<red_cube(marker_id:"3")>'))
        == 'inside_something(<red_case(marker_id:"2")>)'
    )
    revised = planner.revise("slower please", plan, COMPLEX, markers_of(MARKERS))
    assert revised.task_cohesion.task_sequence == plan.task_cohesion.task_sequence
    assert len(model.requests[1].messages) == len(model.requests[0].messages) + 2


def test_llm_planner_puts_the_question_on_a_failing_plan() -> None:
    planner = LLMPlanner(ScriptedChatModel([CRUSH, CRUSH]), max_repairs=1)
    plan = planner.plan(INSTRUCTION, COMPLEX, markers_of(MARKERS))
    assert plan.asks_user and "crush()" in plan.question
    assert planner.last_outcome is not None and not planner.last_outcome.ok
    planner = LLMPlanner(ScriptedChatModel(["no idea", "still no idea"]), max_repairs=1)
    plan = planner.plan(INSTRUCTION, COMPLEX)
    assert plan.asks_user and plan.task_cohesion.task_sequence == []
    assert plan.environment_after == COMPLEX


def test_a_too_long_instruction_is_refused_before_anything_is_sent() -> None:
    model = ScriptedChatModel([GOOD], context_tokens=9000, max_reply_tokens=2000)
    decomposer = Decomposer(model)
    room = decomposer.conversation.room_for_message_tokens()
    assert 0 < room < 9000 - 2000
    with pytest.raises(MessageTooLongError, match="shorten the message"):
        decomposer.decompose("please be very careful " * 2000, COMPLEX)
    assert model.requests == []
    assert decomposer.decompose(INSTRUCTION, COMPLEX).ok
