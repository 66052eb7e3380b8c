"""Chat models by name: ``openai``, ``llamacpp``, ``scripted``.

Each name maps to a factory taking :class:`ChatOptions`; backends are imported only when
one is made, so choosing ``scripted`` never imports ``openai`` and a missing optional
package only matters to the backend that needs it.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from leracs.errors import UsageError
from leracs.planning.chat.base import ChatModel
from leracs.registry import Registry


@dataclass(frozen=True)
class ChatOptions:
    """What the command line (or a caller) says about the model.

    ``model`` is the model name for ``openai``, the GGUF file for ``llamacpp`` and the
    script file for ``scripted``; None falls back to LERACS_MODEL. Token sizes left None
    take the backend's defaults.
    """

    model: str | None = None
    base_url: str | None = None
    api_key: str | None = None
    timeout_s: float = 120.0
    max_retries: int = 2
    context_tokens: int | None = None
    max_reply_tokens: int | None = None

    def sizes(self) -> dict[str, int]:
        out = {}
        if self.context_tokens is not None:
            out["context_tokens"] = self.context_tokens
        if self.max_reply_tokens is not None:
            out["max_reply_tokens"] = self.max_reply_tokens
        return out


ChatFactory = Callable[[ChatOptions], ChatModel]


def _openai(options: ChatOptions) -> ChatModel:
    from leracs.planning.chat.openai_backend import OpenAIChatModel, OpenAISettings

    settings = OpenAISettings.resolve(
        model=options.model,
        base_url=options.base_url,
        api_key=options.api_key,
        timeout_s=options.timeout_s,
        max_retries=options.max_retries,
    )
    return OpenAIChatModel(settings, **options.sizes())


def _llamacpp(options: ChatOptions) -> ChatModel:
    from leracs.planning.chat.llamacpp_backend import LlamaCppChatModel

    return LlamaCppChatModel(
        options.model,
        context_tokens=options.context_tokens or 8192,
        max_reply_tokens=options.max_reply_tokens or 2048,
        timeout_s=options.timeout_s,
    )


def _scripted(options: ChatOptions) -> ChatModel:
    from leracs.planning.chat.scripted import ScriptedChatModel

    path = options.model or os.environ.get("LERACS_MODEL")
    if not path:
        raise UsageError("the scripted model needs a script: pass --model FILE.json or set LERACS_MODEL")
    return ScriptedChatModel.from_file(Path(path), **options.sizes())


#: The registered chat models; they all take :class:`ChatOptions`.
CHAT_MODELS: Registry[ChatModel] = Registry("chat model", config=ChatOptions)
CHAT_MODELS.register("openai", _openai)
CHAT_MODELS.register("llamacpp", _llamacpp)
CHAT_MODELS.register("scripted", _scripted)


def register_chat_model(name: str, factory: ChatFactory) -> None:
    """Add a backend under *name* (a name is registered once)."""
    CHAT_MODELS.register(name, factory)


def chat_model_names() -> list[str]:
    return CHAT_MODELS.names()


def make_chat_model(name: str, options: ChatOptions | None = None) -> ChatModel:
    """The chat model registered as *name*, made with *options*."""
    return CHAT_MODELS.create(name, options or ChatOptions())
