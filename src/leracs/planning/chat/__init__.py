"""Chat models: the protocol, an OpenAI-compatible backend, llama.cpp, a scripted model."""

from leracs.planning.chat.base import (
    ChatError,
    ChatImage,
    ChatMessage,
    ChatModel,
    ChatReply,
    ChatServerError,
    ChatTimeoutError,
    FormatUsed,
    MalformedReplyError,
    ReplyFormat,
    Role,
    estimate_tokens,
)
from leracs.planning.chat.registry import ChatOptions, chat_model_names, make_chat_model
from leracs.planning.chat.scripted import ScriptedChatModel

__all__ = [
    "ChatError",
    "ChatImage",
    "ChatMessage",
    "ChatModel",
    "ChatOptions",
    "ChatReply",
    "ChatServerError",
    "ChatTimeoutError",
    "FormatUsed",
    "MalformedReplyError",
    "ReplyFormat",
    "Role",
    "ScriptedChatModel",
    "chat_model_names",
    "estimate_tokens",
    "make_chat_model",
]
