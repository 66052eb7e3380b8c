"""An in-process llama.cpp backend (optional: needs ``llama-cpp-python``).

The GGUF model file comes from the argument or LERACS_MODEL. Structured output uses
llama.cpp's grammar-constrained JSON: ``{"type": "json_object", "schema": ...}``. The
package is imported only when a model is made, so LERACS works without it. It has no
binary wheel; DESIGN.md §4 gives the build flags that work on CPUs without AMX:
``CMAKE_ARGS="-DGGML_NATIVE=OFF -DGGML_AVX2=ON" pip install llama-cpp-python``.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from types import ModuleType
from typing import Any

from leracs.errors import UsageError
from leracs.planning.chat.base import (
    ChatError,
    ChatMessage,
    ChatReply,
    FormatUsed,
    MalformedReplyError,
    ReplyFormat,
)

INSTALL_HINT = (
    "pip install 'llama-cpp-python>=0.3' (build with CMAKE_ARGS=\"-DGGML_NATIVE=OFF -DGGML_AVX2=ON\", see DESIGN.md §4)"
)


def import_llama_cpp() -> ModuleType:
    """The ``llama_cpp`` module, or a :class:`ChatError` saying how to install it."""
    try:
        return importlib.import_module("llama_cpp")
    except ImportError:
        raise ChatError(
            f"the llamacpp backend needs llama-cpp-python, which is not installed: {INSTALL_HINT}"
        ) from None


class LlamaCppChatModel:
    """A :class:`~leracs.planning.chat.base.ChatModel` running a GGUF model in this process."""

    def __init__(
        self,
        model_path: Path | str | None = None,
        *,
        context_tokens: int = 8192,
        max_reply_tokens: int = 2048,
        chat_format: str | None = None,
        temperature: float = 0.0,
        seed: int = 0,
        n_threads: int | None = None,
    ) -> None:
        path_text = str(model_path) if model_path else os.environ.get("LERACS_MODEL", "")
        if not path_text:
            raise UsageError("no GGUF model file: pass --model PATH or set LERACS_MODEL")
        path = Path(path_text).expanduser()
        if not path.is_file():
            raise UsageError(f"GGUF model file {path} does not exist; pass --model PATH to a .gguf file")
        llama_cpp = import_llama_cpp()
        self.name = f"llamacpp:{path.name}"
        self.context_tokens = context_tokens
        self.max_reply_tokens = max_reply_tokens
        self.temperature = temperature
        try:
            self._llm = llama_cpp.Llama(
                model_path=str(path),
                n_ctx=context_tokens,
                chat_format=chat_format,
                seed=seed,
                n_threads=n_threads,
                verbose=False,
            )
        except (ValueError, RuntimeError) as exc:
            raise ChatError(f"llama.cpp cannot load {path.name}: {exc}") from None

    def complete(self, messages: list[ChatMessage], *, reply_format: ReplyFormat | None = None) -> ChatReply:
        if any(m.images for m in messages):
            raise ChatError(
                f"{self.name} has no vision model for images; use the openai backend with a vision-capable server"
            )
        wire = [{"role": m.role.value, "content": m.content} for m in messages]
        kwargs: dict[str, Any] = {}
        used = FormatUsed.TEXT
        if reply_format is not None and reply_format.kind == "json":
            kwargs["response_format"] = {"type": "json_object"}
            used = FormatUsed.JSON_OBJECT
            if reply_format.json_schema is not None:
                kwargs["response_format"]["schema"] = reply_format.json_schema
                used = FormatUsed.JSON_OBJECT_SCHEMA
        try:
            out = self._llm.create_chat_completion(
                messages=wire, max_tokens=self.max_reply_tokens, temperature=self.temperature, **kwargs
            )
        except (ValueError, RuntimeError) as exc:
            raise ChatError(f"{self.name} failed: {exc}") from None
        return _reply(out, used, self.name)


def _reply(out: Any, used: FormatUsed, name: str) -> ChatReply:
    try:
        choice = out["choices"][0]
        text = choice["message"]["content"]
    except (KeyError, IndexError, TypeError):
        raise MalformedReplyError(f"{name} returned no choice with text") from None
    if not isinstance(text, str):
        raise MalformedReplyError(f"{name} returned a choice without text")
    usage = out.get("usage") or {}
    return ChatReply(
        text=text,
        finish_reason=str(choice.get("finish_reason") or "stop"),
        format_used=used,
        prompt_tokens=usage.get("prompt_tokens"),
        reply_tokens=usage.get("completion_tokens"),
        model=name,
    )
