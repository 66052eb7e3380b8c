"""A persona played by a chat model (thesis App. 6.2.2).

The model's system message holds the persona (as the thesis showed it: name, type, age,
gender, occupation, description) and its BFI-10 result, and asks it to stay in the role.
Each scenario is one conversation: the goal and the acceptance scale first, then what
the chat shows (the environment, the plan and its check, the robot's answers), each
followed by the question a person is asked; the model's replies are the persona's
turns. A reply that is a plain yes (:func:`is_approval`) approves; anything else is
feedback, except a reply that starts with ``New instruction:``, which replaces the
instruction. Ratings that cannot be read are asked again, up to ``max_repairs`` times.
"""

from __future__ import annotations

import json
import re

from leracs.experiments.personas.acceptance import (
    AcceptanceError,
    AcceptanceRatings,
    Phase,
    acceptance_prompt,
    parse_acceptance_reply,
)
from leracs.experiments.personas.agent import (
    EnvironmentView,
    Experience,
    InstructionView,
    PlanView,
    Reply,
    TrialBrief,
)
from leracs.experiments.personas.bfi10 import ITEM_TEXTS
from leracs.experiments.personas.models import Persona, PersonaError
from leracs.planning.chat.base import ChatMessage, ChatModel

_YES_WORDS = frozenset(
    {"yes", "y", "yep", "yeah", "ok", "okay", "correct", "approve", "approved", "satisfied", "looks",
     "perfect", "fine", "sure", "good", "great", "right", "agreed", "confirm", "confirmed", "all"}
)
_DOUBT = re.compile(r"\b(?:but|however|not|no|wrong|missing|instead|should|except|although|change)\b|\d")


NEW_INSTRUCTION_HINT = "To start over with a different instruction, begin your answer with 'New instruction:'."
_NEW_INSTRUCTION = re.compile(r"^\W*new (?:task )?instruction\s*[:\-]\s*(.+)$", re.IGNORECASE | re.DOTALL)


def is_approval(text: str) -> bool:
    """Whether *text* approves (``Yes``, ``Looks good!``, an empty line), not corrects."""
    words = re.findall(r"[a-z']+|\d", text.lower())
    if not words:
        return True
    return words[0] in _YES_WORDS and len(words) <= 6 and not _DOUBT.search(text.lower())


def clean_instruction(text: str) -> str:
    """The instruction in a reply: without a leading label and surrounding quotes."""
    body = text.strip()
    body = re.sub(r"^(?:my\s+)?(?:task\s+)?instructions?\s*:\s*", "", body, flags=re.IGNORECASE)
    return body.strip().strip("\"'“”‘’`").strip()


def system_text(persona: Persona) -> str:
    """The persona's system message: who it is, its BFI-10 result, stay in role."""
    card = json.dumps({persona.id: persona.card()}, indent=2, ensure_ascii=False)
    lines = [f"You are the following persona:\n{card}"]
    if persona.bfi10 is not None:
        result = persona.bfi10
        bfi = {
            "mean answers (1 disagree strongly - 5 agree strongly)": {
                t: round(result.item_means[t], 2) for t in ITEM_TEXTS
            },
            "traits (1-5)": {t.value: round(v, 2) for t, v in result.traits.items()},
        }
        lines.append(f"With these BFI-10 test results:\n{json.dumps(bfi, indent=2)}")
    lines.append(
        "Stay in this role the whole time: answer as this person would, in their words, and only "
        "with what they would say."
    )
    return "\n\n".join(lines)


class ChatPersona:
    """A :class:`~leracs.experiments.personas.agent.PersonaAgent` spoken by *model*."""

    def __init__(self, persona: Persona, model: ChatModel, *, max_repairs: int = 2) -> None:
        self.persona = persona
        self.model = model
        self.max_repairs = max_repairs
        self.messages: list[ChatMessage] = []
        self.brief: TrialBrief | None = None

    @property
    def kind(self) -> str:
        return f"chat:{self.model.name}"

    # ---- conversation ----------------------------------------------------------------------
    def begin(self, brief: TrialBrief) -> None:
        self.brief = brief
        self.messages = [ChatMessage.system(system_text(self.persona))]

    def _ask(self, text: str) -> str:
        self.messages.append(ChatMessage.user(text))
        self._fit()
        reply = self.model.complete(list(self.messages)).text.strip()
        self.messages.append(ChatMessage.assistant(reply))
        return reply

    def _fit(self) -> None:
        """Drop the oldest exchanges (never the system message, the goal or the last
        question) while the conversation would not leave room for a reply."""
        budget = self.model.context_tokens - self.model.max_reply_tokens
        while sum(m.tokens for m in self.messages) > budget and len(self.messages) > 4:
            del self.messages[2:4]

    def _goal(self) -> str:
        assert self.brief is not None, "begin() first"
        goal = self.brief.goal_instruction.strip().rstrip(".")
        return goal[0].lower() + goal[1:] if goal else goal

    # ---- the protocol --------------------------------------------------------------------------
    def rate(self, phase: Phase, experience: Experience | None = None) -> AcceptanceRatings:
        if phase == "before":
            head = (
                "You are going to test a system on a robotic arm through a computer and a chat window. "
                "You check what the system shows you and write, in your own words, an instruction with the "
                f"goal that {self._goal()}. I will show you what the system shows you and then the question "
                "you need to answer."
            )
        else:
            ended = experience.outcome_text if experience is not None else ""
            head = ended or "The session ended."
        reply = self._ask(f"{head}\n\n{acceptance_prompt(phase)}")
        for attempt in range(self.max_repairs + 1):
            try:
                return parse_acceptance_reply(reply)
            except AcceptanceError as exc:
                if attempt == self.max_repairs:
                    raise AcceptanceError(f"{self.kind} ({self.persona.name}): {exc}") from None
                reply = self._ask(
                    f"I could not read your ratings: {exc}. Give all nine as 'Attribute: rating' lines, "
                    "for example 'Useful: +1'."
                )
        raise AssertionError("unreachable")  # pragma: no cover

    def review_environment(self, view: EnvironmentView) -> Reply:
        parts = []
        if view.reply:
            parts.append(f"The system answered:\n{view.reply}")
        parts.append(f"Received environment description:\n```\n{view.text}\n```")
        if view.table_text:
            parts.append(f"What you see on the table: {view.table_text}")
        parts.append(
            "Is this generated environment correct with what you can see on the table? Give your feedback "
            f"for the environment, or say yes if satisfied ({view.rounds_left} feedback rounds left)."
        )
        reply = self._ask("\n\n".join(parts))
        return Reply.approve() if is_approval(reply) else Reply.feedback(reply)

    def write_instruction(self, view: InstructionView) -> str:
        text = clean_instruction(self._ask(f"{view.prompt}\nRemember the goal: {self._goal()}."))
        for _ in range(self.max_repairs):
            if text:
                return text
            text = clean_instruction(self._ask("Please write the task instruction for the robot."))
        if not text:
            raise PersonaError(f"{self.kind} ({self.persona.name}) wrote no instruction")
        return text

    def review_plan(self, view: PlanView) -> Reply:
        question = (
            "Do you think this is correct? Provide feedback for the instructions, or say yes to approve "
            f"({view.rounds_left} feedback rounds left)."
            if view.approvable
            else "The plan cannot be run like this. Give feedback or rephrase your instruction "
            f"({view.rounds_left} feedback rounds left)."
        )
        reply = self._ask(f"Received response:\n```\n{view.text}\n```\n\n{question} {NEW_INSTRUCTION_HINT}")
        if is_approval(reply):
            return Reply.approve()
        fresh = _NEW_INSTRUCTION.match(reply)
        if fresh and fresh.group(1).strip():
            return Reply.instruction(clean_instruction(fresh.group(1)))
        return Reply.feedback(reply)
