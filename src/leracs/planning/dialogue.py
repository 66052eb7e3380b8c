"""A repairing dialogue with a chat model: the common part of the decomposer and the
environment interpreter.

Both hold one incremental :class:`~leracs.planning.conversation.Conversation`, ask a
query, judge each reply (:meth:`RepairingDialogue._evaluate`), send the problem back for
at most ``max_repairs`` automatic repairs (:func:`~leracs.planning.conversation.ask_until_valid`)
and take at most ``max_feedback_rounds`` rounds of the user's feedback per query. What
they ask, and how a reply is judged, is theirs; each round's outcome shares
:class:`RoundOutcome`'s fields.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Generic, TypedDict, TypeVar, Unpack

from leracs.errors import UsageError
from leracs.planning import prompts
from leracs.planning.chat.base import ChatImage, ChatModel, ChatReply, ReplyFormat
from leracs.planning.conversation import (
    MAX_FEEDBACK_ROUNDS,
    MAX_REPAIRS,
    Conversation,
    ConversationError,
    Exchange,
    FeedbackLimitError,
    TurnKind,
    ask_until_valid,
)

T = TypeVar("T")


class DialogueOptions(TypedDict, total=False):
    """The knobs of a dialogue: automatic repairs per reply (default 2), feedback rounds
    per query (default 4), and whether to ask for the reply's JSON schema (default True)."""

    max_repairs: int
    max_feedback_rounds: int
    structured: bool


@dataclass(frozen=True, kw_only=True)
class RoundOutcome:
    """What every round reports: the question for the user ("" when there is none), the
    automatic repairs, the feedback rounds so far, the problems of the rejected replies and
    how many old turns were left out to fit the context."""

    question: str
    repairs: int
    feedback_rounds: int
    problems: tuple[str, ...] = ()
    trimmed_turns: int = 0


def repairs_text(repairs: int) -> str:
    """``"1 automatic repair"``, ``"2 automatic repairs"``."""
    return f"{repairs} automatic repair{'s' if repairs != 1 else ''}"


class RepairingDialogue(Generic[T]):
    """A conversation whose replies are judged (a value of type T, or a problem) and repaired.

    Subclasses give the conversation's set-up, system prompt and reply schema, name what
    feedback is on (:attr:`subject`, :attr:`per`, :attr:`start_again`), judge a reply in
    :meth:`_evaluate` and write the repair request in :meth:`_repair_prompt`.
    """

    #: What the feedback corrects, and what to do first when there is nothing yet.
    subject = "answer"
    first = "ask first"
    #: What the feedback rounds are counted per, and what to do when they run out.
    per = "query"
    start_again = "start again"

    def __init__(self, model: ChatModel, **options: Unpack[DialogueOptions]) -> None:
        max_repairs = options.get("max_repairs", MAX_REPAIRS)
        max_feedback_rounds = options.get("max_feedback_rounds", MAX_FEEDBACK_ROUNDS)
        if max_repairs < 0 or max_feedback_rounds < 0:
            raise UsageError("repairs and feedback rounds must be 0 or more")
        self.max_repairs = max_repairs
        self.max_feedback_rounds = max_feedback_rounds
        name, schema = self._schema()
        self.reply_format = ReplyFormat.json_object(name, schema) if options.get("structured", True) else None
        self.conversation = Conversation(
            model, self._setup(), system=self._system(), acknowledgement=prompts.acknowledgement()
        )
        self.feedback_rounds = 0

    # ---- what subclasses provide -----------------------------------------------------
    def _setup(self) -> list[str]:
        """The set-up turns of the conversation."""
        raise NotImplementedError

    def _system(self) -> str:
        raise NotImplementedError

    def _schema(self) -> tuple[str, dict[str, Any]]:
        """The name and JSON schema of a reply (asked for when the model is structured)."""
        raise NotImplementedError

    def _started(self) -> bool:
        """True once a query was asked (feedback needs one)."""
        raise NotImplementedError

    def _evaluate(self, reply: ChatReply) -> tuple[T | None, str | None]:
        """The reply's value (or None) and its problem (None when it is accepted)."""
        raise NotImplementedError

    def _repair_prompt(self, problem: str) -> str:
        raise NotImplementedError

    # ---- shared ---------------------------------------------------------------------
    def _count_feedback(self, text: str) -> None:
        """Refuse feedback with nothing to correct, empty, or past the limit; else count it."""
        if not self._started():
            raise ConversationError(f"there is no {self.subject} to give feedback on; {self.first}")
        if not text.strip():
            raise UsageError("the feedback is empty")
        if self.feedback_rounds >= self.max_feedback_rounds:
            raise FeedbackLimitError(
                f"at most {self.max_feedback_rounds} feedback rounds per {self.per}; {self.start_again}"
            )
        self.feedback_rounds += 1

    def _exchange(self, text: str, kind: TurnKind, images: tuple[ChatImage, ...] = ()) -> Exchange[T]:
        """Ask *text* and repair until a reply is accepted or the repairs run out."""
        return ask_until_valid(
            self.conversation,
            text,
            kind,
            self._evaluate,
            self._repair_prompt,
            max_repairs=self.max_repairs,
            reply_format=self.reply_format,
            images=images,
        )

    def _report(self, exchange: Exchange[T]) -> dict[str, Any]:
        """The :class:`RoundOutcome` fields of *exchange* other than the question."""
        return {
            "repairs": exchange.repairs,
            "feedback_rounds": self.feedback_rounds,
            "problems": exchange.problems,
            "trimmed_turns": exchange.trimmed_turns,
        }
