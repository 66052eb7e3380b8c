"""A persona played by a chat model: its system message, what it is shown, how its replies are read."""

from __future__ import annotations

import pytest

from leracs.experiments.personas.agent import EnvironmentView, PlanView, TrialBrief
from leracs.experiments.personas.bfi10 import ITEM_TEXTS, Bfi10Administration, Bfi10Result
from leracs.experiments.personas.chat_persona import ChatPersona, clean_instruction, is_approval, system_text
from leracs.experiments.personas.models import Persona
from leracs.planning.chat.base import Role
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.scene.environment import table_environment
from leracs.scene.settings import make_layout
from tests.experiments.personas.conftest import THESIS_RATINGS_REPLY


@pytest.mark.parametrize("text", ["Yes", "yes.", "", "  ", "Yes, that's correct!", "Looks good to me", "OK"])
def test_approvals(text: str) -> None:
    assert is_approval(text)


@pytest.mark.parametrize(
    "text",
    ["No", "Yes, but the red cube is in the blue case", "The blue case is missing", "yes marker 3 is wrong",
     "Please put the cube in the box instead"],
)
def test_not_approvals(text: str) -> None:
    assert not is_approval(text)


def test_instruction_cleaning() -> None:
    assert clean_instruction('Instruction: "Hand me the red cube."') == "Hand me the red cube."
    assert clean_instruction("“Please stack them.”") == "Please stack them."


def _persona(expert: Persona) -> Persona:
    sitting = Bfi10Administration(questions_order=list(ITEM_TEXTS), response=[4] * 10)
    return expert.with_bfi10(Bfi10Result(administrations=[sitting]))


def test_system_message_holds_the_persona_and_its_bfi10(expert: Persona) -> None:
    text = system_text(_persona(expert))
    assert '"type": "Technician Expert"' in text and expert.name in text
    assert '"conscientiousness": 3.0' in text and "Stay in this role" in text
    assert "BFI-10" not in system_text(expert)


def test_a_conversation(expert: Persona) -> None:
    model = ScriptedChatModel([
        "not ratings", THESIS_RATINGS_REPLY, "Yes", "Hand me the red cube (marker_id: 3).",
        "New instruction: Hand me the blue cube.", "The red cube should be handed over, not the blue one.",
    ])
    agent = ChatPersona(_persona(expert), model)
    agent.begin(TrialBrief("simple", 1, "The robot needs to hand you one of the blocks."))
    assert agent.kind == "chat:scripted"
    ratings = agent.rate("before")
    assert ratings.usefulness == pytest.approx(1.8)
    assert "could not read your ratings" in model.requests[1].messages[-1].content
    environment = table_environment([s.entity for s in make_layout("simple", 0).objects])
    view = EnvironmentView(text=environment.dumps(), environment=environment, truth=environment,
                           table_text="the red cube (marker 3) is on the table.")
    assert agent.review_environment(view).action == "approve"
    shown = model.requests[-1].messages[-1].content
    assert "Received environment description" in shown and "the red cube (marker 3) is on the table." in shown
    from leracs.experiments.personas.agent import InstructionView

    text = agent.write_instruction(InstructionView(TrialBrief("simple", 1, "x"), environment, "", environment, "",
                                                   "Environment approved. Enter task instructions."))
    assert text == "Hand me the red cube (marker_id: 3)."
    plan_view = PlanView(text="Plan: ...", plan=None, approvable=True, question="", error="", verdict=None,
                         instruction=text, environment=environment)
    fresh = agent.review_plan(plan_view)
    assert (fresh.action, fresh.text) == ("instruction", "Hand me the blue cube.")
    feedback = agent.review_plan(plan_view)
    assert feedback.action == "feedback" and "not the blue one" in feedback.text
    roles = [m.role for m in model.requests[-1].messages]
    assert roles[0] is Role.SYSTEM and roles[1:] == [Role.USER, Role.ASSISTANT] * ((len(roles) - 2) // 2) + [Role.USER]


def test_long_conversations_are_cut_from_the_oldest_exchange(expert: Persona) -> None:
    model = ScriptedChatModel(["Yes"] * 6, context_tokens=1200, max_reply_tokens=200)
    agent = ChatPersona(expert, model)
    agent.begin(TrialBrief("simple", 1, "The robot needs to hand you one of the blocks."))
    environment = table_environment([s.entity for s in make_layout("simple", 0).objects])
    view = EnvironmentView(text=environment.dumps(), environment=environment, truth=None, table_text="")
    for _ in range(6):
        agent.review_environment(view)
    sent = model.requests[-1].messages
    assert sum(m.tokens for m in sent) <= 1000
    assert sent[0].role is Role.SYSTEM and sent[-1].role is Role.USER
