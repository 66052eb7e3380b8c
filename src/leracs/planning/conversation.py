"""The incremental conversation of the thesis (Sec. 2.1.1, Fig. 6b).

A conversation opens with a system prompt and set-up turns (role, action list,
environment rules, output format, examples), each answered with "Understood. Waiting
for next input." — sent as real turns of a multi-turn chat. Then come the dynamic turns:
the query (environment + instruction), the user's feedback on the last answer, and the
automatic repair requests of the decomposer. Each request sends the whole conversation.

When the conversation outgrows the model's context (``context_tokens`` minus the room
kept for the reply), the oldest dynamic turns are left out, newest first kept, with the
latest query turn kept as long as it fits; the set-up turns are never left out. A user
message that cannot fit even then is refused before anything is sent
(:class:`MessageTooLongError`), instead of letting the model cut its JSON short.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Generic, TypeVar

from leracs.errors import LeracsError
from leracs.planning.chat.base import ChatImage, ChatMessage, ChatModel, ChatReply, ReplyFormat

#: Feedback rounds per instruction or environment, as in the thesis (Sec. 2.2.2).
MAX_FEEDBACK_ROUNDS = 4
#: Automatic repairs after a reply that cannot be read or fails its check.
MAX_REPAIRS = 2


class ConversationError(LeracsError):
    """The conversation cannot go on as asked."""


class FeedbackLimitError(ConversationError):
    """More feedback rounds than allowed for one instruction or environment."""


class MessageTooLongError(ConversationError):
    """A user message too long for the model's context; nothing was sent."""


class TurnKind(StrEnum):
    SETUP = "setup"
    QUERY = "query"
    FEEDBACK = "feedback"
    REPAIR = "repair"


@dataclass(frozen=True)
class Turn:
    """One exchange: the user's message and the assistant's answer."""

    kind: TurnKind
    user: ChatMessage
    reply: ChatMessage

    @property
    def tokens(self) -> int:
        return self.user.tokens + self.reply.tokens


class Conversation:
    """A multi-turn conversation with a chat model; set-up turns first, never trimmed."""

    def __init__(
        self,
        model: ChatModel,
        setup: list[str],
        *,
        system: str | None = None,
        acknowledgement: str = "Understood. Waiting for next input.",
    ) -> None:
        self.model = model
        self.system = ChatMessage.system(system) if system else None
        self.setup = [
            Turn(TurnKind.SETUP, ChatMessage.user(text), ChatMessage.assistant(acknowledgement)) for text in setup
        ]
        self.turns: list[Turn] = []
        #: Dynamic turns left out of the last request to fit the context.
        self.trimmed = 0

    # ---- sizes ----------------------------------------------------------------------
    @property
    def setup_tokens(self) -> int:
        """Tokens of the system prompt and the set-up turns (sent with every request)."""
        return (self.system.tokens if self.system else 0) + sum(t.tokens for t in self.setup)

    @property
    def prompt_budget_tokens(self) -> int:
        """Tokens a request may take: the context minus the room kept for the reply."""
        return self.model.context_tokens - self.model.max_reply_tokens

    def room_for_message_tokens(self) -> int:
        """The largest user message (tokens) that can still be sent, with all history trimmed."""
        return self.prompt_budget_tokens - self.setup_tokens

    # ---- building a request ---------------------------------------------------------
    def messages_for(self, user: ChatMessage) -> list[ChatMessage]:
        """The messages a request with *user* as the next turn sends, trimmed to fit.

        Sets :attr:`trimmed`. Raises :class:`MessageTooLongError` when *user* does not
        fit even with every dynamic turn left out.
        """
        room = self.room_for_message_tokens()
        if user.tokens > room:
            raise MessageTooLongError(
                f"the message is about {user.tokens} tokens but at most {max(room, 0)} fit: "
                f"{self.model.name} has a context of {self.model.context_tokens} tokens, "
                f"the set-up prompts take {self.setup_tokens} and {self.model.max_reply_tokens} "
                "are kept for the reply; shorten the message"
            )
        kept = self._fit(room - user.tokens)
        self.trimmed = len(self.turns) - len(kept)
        out: list[ChatMessage] = [self.system] if self.system else []
        for turn in [*self.setup, *(self.turns[i] for i in kept)]:
            out += [turn.user, turn.reply]
        out.append(user)
        return out

    def _fit(self, budget: int) -> list[int]:
        """Indices of the dynamic turns to keep, in order, within *budget* tokens."""
        queries = [i for i, t in enumerate(self.turns) if t.kind is TurnKind.QUERY]
        order: list[int] = []
        if queries:
            last_query = queries[-1]
            newer = range(len(self.turns) - 1, last_query, -1)
            # The latest query holds the environment and the instruction: keep it first,
            # then the newest turns after it, then older history.
            order = [last_query, *newer, *range(last_query - 1, -1, -1)]
        else:
            order = list(range(len(self.turns) - 1, -1, -1))
        kept: list[int] = []
        for index in order:
            cost = self.turns[index].tokens
            if cost > budget:
                break
            budget -= cost
            kept.append(index)
        return sorted(kept)

    # ---- talking ----------------------------------------------------------------------
    def ask(
        self,
        text: str,
        kind: TurnKind,
        *,
        reply_format: ReplyFormat | None = None,
        images: tuple[ChatImage, ...] = (),
    ) -> ChatReply:
        """Send *text* (with *images*) as the next turn and record the answer."""
        if kind is TurnKind.SETUP:
            raise ConversationError("set-up turns are given when the conversation is made")
        user = ChatMessage.user(text, images)
        reply = self.model.complete(self.messages_for(user), reply_format=reply_format)
        self.turns.append(Turn(kind, user, ChatMessage.assistant(reply.text)))
        return reply

    def transcript(self) -> str:
        """The whole conversation as text (set-up, then every dynamic turn), for golden files."""
        blocks = []
        if self.system:
            blocks.append(f"[system]\n{self.system.content}")
        for turn in [*self.setup, *self.turns]:
            images = f"\n[{len(turn.user.images)} image(s)]" if turn.user.images else ""
            blocks.append(f"[user:{turn.kind.value}]\n{turn.user.content}{images}")
            blocks.append(f"[assistant]\n{turn.reply.content}")
        return "\n\n".join(blocks) + "\n"


T = TypeVar("T")


@dataclass(frozen=True)
class Exchange(Generic[T]):
    """The result of :func:`ask_until_valid`.

    ``value`` is the last reply's value (accepted or not), ``problems`` what was wrong
    with each rejected reply, in order; ``accepted`` is False when the repairs ran out.
    """

    value: T | None
    accepted: bool
    problems: tuple[str, ...]
    repairs: int
    trimmed_turns: int


def ask_until_valid(
    conversation: Conversation,
    text: str,
    kind: TurnKind,
    evaluate: Callable[[ChatReply], tuple[T | None, str | None]],
    repair_prompt: Callable[[str], str],
    *,
    max_repairs: int,
    reply_format: ReplyFormat | None = None,
    images: tuple[ChatImage, ...] = (),
) -> Exchange[T]:
    """Ask, judge the reply with *evaluate* (value, problem or None), and send the problem
    back with *repair_prompt* up to *max_repairs* times until a reply is accepted."""
    reply = conversation.ask(text, kind, reply_format=reply_format, images=images)
    trimmed = conversation.trimmed
    problems: list[str] = []
    repairs = 0
    while True:
        value: T | None = None
        problem: str | None = None
        if reply.truncated:
            problem = (
                f"it was cut off at the token limit after {len(reply.text)} characters, so the "
                "dictionary is incomplete; keep the texts short and return the whole dictionary"
            )
        else:
            value, problem = evaluate(reply)
        if problem is None:
            return Exchange(value, True, tuple(problems), repairs, trimmed)
        problems.append(problem)
        if repairs >= max_repairs:
            return Exchange(value, False, tuple(problems), repairs, trimmed)
        repairs += 1
        reply = conversation.ask(repair_prompt(problem), TurnKind.REPAIR, reply_format=reply_format)
        trimmed = max(trimmed, conversation.trimmed)
