"""The incremental conversation: set-up turns kept, old turns trimmed, long messages refused."""

from __future__ import annotations

import pytest

from leracs.planning.chat.base import ChatMessage, ChatReply, estimate_tokens
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.planning.conversation import (
    Conversation,
    ConversationError,
    MessageTooLongError,
    TurnKind,
    ask_until_valid,
)

SETUP = ["role " * 30, "actions " * 30, "rules " * 30]


def conversation(
    context_tokens: int, replies: list[str], reply_tokens: int = 100
) -> tuple[Conversation, ScriptedChatModel]:
    model = ScriptedChatModel(replies, context_tokens=context_tokens, max_reply_tokens=reply_tokens)
    return Conversation(model, SETUP, system="system prompt"), model


def sent_kinds(model: ScriptedChatModel) -> list[str]:
    """The user texts of the last request, abbreviated to their first word."""
    return [m.content.split()[0] for m in model.requests[-1].messages if m.role.value == "user"]


def test_everything_is_sent_while_it_fits() -> None:
    conv, model = conversation(10_000, ["a1", "a2", "a3"])
    conv.ask("query one", TurnKind.QUERY)
    conv.ask("feedback one", TurnKind.FEEDBACK)
    conv.ask("feedback two", TurnKind.FEEDBACK)
    assert conv.trimmed == 0
    assert sent_kinds(model) == ["role", "actions", "rules", "query", "feedback", "feedback"]
    assert [m.content for m in model.requests[-1].messages if m.role.value == "assistant"][-2:] == ["a1", "a2"]


def test_old_feedback_is_trimmed_first_never_the_setup_nor_the_query() -> None:
    long = "x " * 300  # ~200 tokens per turn
    conv, model = conversation(0, ["r"] * 5)  # the context is sized below
    budget = conv.setup_tokens + ChatMessage.user("query " + long).tokens + 3 * ChatMessage.user("fb " + long).tokens
    model.context_tokens = budget + model.max_reply_tokens + 50
    conv.ask("query " + long, TurnKind.QUERY)
    for number in range(1, 5):
        conv.ask(f"fb{number} " + long, TurnKind.FEEDBACK)
    users = sent_kinds(model)
    assert users[:3] == ["role", "actions", "rules"]
    assert users[3] == "query"
    assert users[-1] == "fb4"
    assert "fb1" not in users  # the oldest feedback went first
    assert conv.trimmed >= 1
    total = sum(m.tokens for m in model.requests[-1].messages)
    assert total <= model.context_tokens - model.max_reply_tokens


def test_a_message_that_cannot_fit_is_refused_before_sending() -> None:
    conv, model = conversation(2000, ["never"], reply_tokens=500)
    room = conv.room_for_message_tokens()
    too_long = "word " * (room * 3)
    with pytest.raises(MessageTooLongError) as caught:
        conv.ask(too_long, TurnKind.QUERY)
    message = str(caught.value)
    assert "context of 2000 tokens" in message and "shorten the message" in message and "\n" not in message
    assert model.requests == [] and conv.turns == []
    fitting = "w" * int((room - 10) * 3)
    assert estimate_tokens(fitting) < room
    conv.ask(fitting, TurnKind.QUERY)
    assert len(model.requests) == 1


def test_setup_turns_cannot_be_asked() -> None:
    conv, _ = conversation(10_000, ["x"])
    with pytest.raises(ConversationError, match="set-up turns"):
        conv.ask("more setup", TurnKind.SETUP)


def test_ask_until_valid_repairs_then_gives_up() -> None:
    conv, _ = conversation(10_000, ["bad", "bad", "bad", "good"])

    def evaluate(reply: ChatReply) -> tuple[str | None, str | None]:
        return (reply.text, None) if reply.text == "good" else (reply.text, f"{reply.text} is wrong")

    exchange = ask_until_valid(conv, "q", TurnKind.QUERY, evaluate, lambda p: f"fix: {p}", max_repairs=2)
    assert not exchange.accepted and exchange.repairs == 2 and exchange.value == "bad"
    assert exchange.problems == ("bad is wrong",) * 3
    assert [t.kind for t in conv.turns] == [TurnKind.QUERY, TurnKind.REPAIR, TurnKind.REPAIR]
    assert conv.turns[1].user.content == "fix: bad is wrong"
    exchange = ask_until_valid(conv, "again", TurnKind.QUERY, evaluate, lambda p: f"fix: {p}", max_repairs=2)
    assert exchange.accepted and exchange.value == "good" and exchange.repairs == 0


def test_a_truncated_reply_is_sent_back_without_parsing() -> None:
    cut = ChatReply(text='{"task_cohesion": {"task_seq', finish_reason="length")
    model = ScriptedChatModel([cut, "fine"])
    conv = Conversation(model, SETUP)
    seen: list[str] = []

    def evaluate(reply: ChatReply) -> tuple[str | None, str | None]:
        seen.append(reply.text)
        return reply.text, None

    exchange = ask_until_valid(conv, "q", TurnKind.QUERY, evaluate, lambda p: f"fix: {p}", max_repairs=1)
    assert exchange.accepted and seen == ["fine"]
    assert "cut off at the token limit" in exchange.problems[0]
