"""Environment interpretation: the annotated camera image -> an Environment.

A vision-capable chat model gets the thesis's environment prompts (role, format with the
STATE LIST, an example) and then the image, with the marker ids perception detected as a
hint. Its reply is read with :meth:`leracs.scene.Environment.loads` and checked: every
object has a state, every state names a listed entity, no marker is on two objects, and
(given the detected markers) every detected marker is on an object and no object carries
an undetected one. A reply that fails goes back to the model for at most ``max_repairs``
automatic repairs; the user's feedback continues the same conversation, at most
``max_feedback_rounds`` times (4 in the thesis).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from leracs.errors import LeracsError, UsageError
from leracs.planning import prompts
from leracs.planning.chat.base import ChatImage, ChatModel, ChatReply, ReplyFormat
from leracs.planning.conversation import (
    MAX_FEEDBACK_ROUNDS,
    MAX_REPAIRS,
    Conversation,
    ConversationError,
    FeedbackLimitError,
    TurnKind,
    ask_until_valid,
)
from leracs.planning.plan import task_plan_json_schema
from leracs.scene.environment import Environment


@dataclass(frozen=True)
class EnvironmentOutcome:
    """What one interpretation (or feedback) round produced."""

    environment: Environment | None
    accepted: bool
    question: str
    repairs: int
    feedback_rounds: int
    problems: tuple[str, ...] = ()
    trimmed_turns: int = 0

    @property
    def ok(self) -> bool:
        return self.environment is not None and self.accepted


def environment_json_schema() -> dict[str, Any]:
    """The JSON schema of an Environment (the one inside the TaskPlan schema)."""
    return dict(task_plan_json_schema()["properties"]["environment_before"])


def environment_problems(environment: Environment, markers: Iterable[str] | None = None) -> list[str]:
    """Why *environment* cannot describe the table (empty when it can)."""
    out: list[str] = []
    listed = {str(e) for e in [*environment.assets, *environment.objects]}
    for obj in environment.objects:
        if str(obj) not in environment.object_states:
            out.append(f"{obj} has no state; give every object one state from the STATE LIST")
    for name, state in [*environment.asset_states.items(), *environment.object_states.items()]:
        if state.target is not None and str(state.target) not in listed:
            out.append(f"{name} is {state}, but {state.target} is not listed as an asset or object")
    carriers: dict[str, list[str]] = {}
    for obj in environment.objects:
        if obj.marker_id is not None:
            carriers.setdefault(obj.marker_id, []).append(str(obj))
    for marker_id, names in carriers.items():
        if len(names) > 1:
            out.append(f'marker "{marker_id}" is on {len(names)} objects ({", ".join(names)}); each marker is on one')
    if markers is not None:
        detected = {str(m) for m in markers}
        for marker_id in sorted(detected - set(carriers), key=_order):
            out.append(f'marker "{marker_id}" was detected in the image but no object carries it')
        for marker_id in sorted(set(carriers) - detected, key=_order):
            out.append(
                f'{carriers[marker_id][0]} carries marker "{marker_id}", which was not detected; '
                f"the detected markers are {', '.join(sorted(detected, key=_order)) or 'none'}"
            )
    return out


def _order(marker_id: str) -> tuple[int, str]:
    return (int(marker_id), "") if marker_id.isdigit() else (1 << 30, marker_id)


class Interpreter:
    """Describes the table in an image as an Environment, with a vision-capable chat model."""

    def __init__(
        self,
        model: ChatModel,
        *,
        max_repairs: int = MAX_REPAIRS,
        max_feedback_rounds: int = MAX_FEEDBACK_ROUNDS,
        structured: bool = True,
    ) -> None:
        if max_repairs < 0 or max_feedback_rounds < 0:
            raise UsageError("repairs and feedback rounds must be 0 or more")
        self.max_repairs = max_repairs
        self.max_feedback_rounds = max_feedback_rounds
        self.reply_format = ReplyFormat.json_object("environment", environment_json_schema()) if structured else None
        self.conversation = Conversation(
            model,
            prompts.interpreter_setup(),
            system=prompts.interpreter_system(),
            acknowledgement=prompts.acknowledgement(),
        )
        self.markers: frozenset[str] | None = None
        self.feedback_rounds = 0
        self._asked = False

    def interpret(
        self, image: ChatImage | Path, markers: Iterable[str] | None = None, note: str = ""
    ) -> EnvironmentOutcome:
        """Describe the table in *image*; *markers* are the ids perception detected in it."""
        picture = image if isinstance(image, ChatImage) else ChatImage.from_file(Path(image))
        self.markers = None if markers is None else frozenset(str(m) for m in markers)
        self.feedback_rounds = 0
        self._asked = True
        ids = None if self.markers is None else sorted(self.markers, key=_order)
        return self._round(prompts.interpreter_query(ids, note), TurnKind.QUERY, (picture,))

    def feedback(self, text: str) -> EnvironmentOutcome:
        """Correct the last description with the user's feedback (same conversation)."""
        if not self._asked:
            raise ConversationError("there is no environment to give feedback on; interpret an image first")
        if not text.strip():
            raise UsageError("the feedback is empty")
        if self.feedback_rounds >= self.max_feedback_rounds:
            raise FeedbackLimitError(
                f"at most {self.max_feedback_rounds} feedback rounds per environment; "
                "take a new snapshot and start again"
            )
        self.feedback_rounds += 1
        return self._round(prompts.interpreter_feedback(text), TurnKind.FEEDBACK, ())

    def _round(self, text: str, kind: TurnKind, images: tuple[ChatImage, ...]) -> EnvironmentOutcome:
        exchange = ask_until_valid(
            self.conversation,
            text,
            kind,
            self._evaluate,
            prompts.interpreter_repair,
            max_repairs=self.max_repairs,
            reply_format=self.reply_format,
            images=images,
        )
        question = ""
        if not exchange.accepted:
            last = exchange.problems[-1] if exchange.problems else "no reply"
            question = (
                f"The environment could not be read after {exchange.repairs} automatic "
                f"repair{'s' if exchange.repairs != 1 else ''}: {last}. Please correct it."
            )
        return EnvironmentOutcome(
            environment=exchange.value,
            accepted=exchange.accepted,
            question=question,
            repairs=exchange.repairs,
            feedback_rounds=self.feedback_rounds,
            problems=exchange.problems,
            trimmed_turns=exchange.trimmed_turns,
        )

    def _evaluate(self, reply: ChatReply) -> tuple[Environment | None, str | None]:
        try:
            environment = Environment.loads(reply.text)
        except LeracsError as exc:
            return None, f"it is not a readable environment dictionary: {exc}"
        problems = environment_problems(environment, self.markers)
        if problems:
            return environment, "; ".join(problems)
        return environment, None
