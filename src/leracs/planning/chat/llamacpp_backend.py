"""An in-process llama.cpp backend (optional: needs ``llama-cpp-python``).

The GGUF model file comes from the argument or LERACS_MODEL. Structured output is a
grammar built here from the reply's JSON schema (made grammar-safe first, see
:func:`~leracs.planning.chat.base.grammar_safe_schema`) and handed to llama.cpp as
``grammar=``: every chat format's handler passes it on, while ``response_format`` is
only read by some handlers and silently falls back to "any JSON" when the schema cannot
be converted. A schema that cannot be turned into a grammar is a :class:`ChatError`.

The reply is streamed so that ``timeout_s`` is honoured between tokens: past it the
generation stops and :class:`ChatTimeoutError` is raised (reading the prompt before the
first token cannot be interrupted). The package is imported only when a model is made,
so LERACS works without it. It has no binary wheel; DESIGN.md §4 gives the build flags
that work on CPUs without AMX:
``CMAKE_ARGS="-DGGML_NATIVE=OFF -DGGML_AVX2=ON" pip install llama-cpp-python``.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import logging
import os
import re
import time
import weakref
from pathlib import Path
from types import ModuleType
from typing import Any

from leracs.errors import UsageError
from leracs.planning.chat.base import (
    ChatError,
    ChatMessage,
    ChatModelBase,
    ChatReply,
    ChatTimeoutError,
    FormatUsed,
    MalformedReplyError,
    ReplyFormat,
    grammar_safe_schema,
)

logger = logging.getLogger(__name__)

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


class LlamaCppChatModel(ChatModelBase):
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
        timeout_s: float = 120.0,
    ) -> None:
        if timeout_s <= 0:
            raise UsageError(f"timeout must be positive seconds, got {timeout_s}")
        path_text = str(model_path) if model_path else os.environ.get("LERACS_MODEL", "")
        if not path_text:
            raise UsageError("no GGUF model file: pass --model PATH or set LERACS_MODEL")
        path = Path(path_text).expanduser()
        if not path.is_file():
            raise UsageError(f"GGUF model file {path} does not exist; pass --model PATH to a .gguf file")
        llama_cpp = import_llama_cpp()
        super().__init__(f"llamacpp:{path.name}", context_tokens=context_tokens, max_reply_tokens=max_reply_tokens)
        self.path = path
        self.temperature = temperature
        self.timeout_s = timeout_s
        self._llama_cpp = llama_cpp
        #: Grammars already built, by the schema's JSON text (building one takes ~10-100 ms).
        self._grammars: dict[str, Any] = {}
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
        # Free the model while the interpreter is whole: llama.cpp's own __del__ at exit
        # runs after its module globals are gone and prints a traceback.
        self._finalizer = weakref.finalize(self, _close_llama, self._llm)

    def close(self) -> None:
        """Free the model now (also done when this object goes or the interpreter exits)."""
        self._finalizer()

    def complete(self, messages: list[ChatMessage], *, reply_format: ReplyFormat | None = None) -> ChatReply:
        if any(m.images for m in messages):
            raise ChatError(
                f"{self.name} has no vision model for images; use the openai backend with a vision-capable server"
            )
        wire = [{"role": m.role.value, "content": m.content} for m in messages]
        kwargs: dict[str, Any] = {}
        used = FormatUsed.TEXT
        if reply_format is not None and reply_format.kind == "json":
            kwargs["grammar"] = self.grammar(reply_format.json_schema)
            used = FormatUsed.JSON_SCHEMA if reply_format.json_schema is not None else FormatUsed.JSON_OBJECT
        deadline = time.monotonic() + self.timeout_s
        pieces: list[str] = []
        finish_reason = "stop"
        try:
            stream = self._llm.create_chat_completion(
                messages=wire, max_tokens=self.max_reply_tokens, temperature=self.temperature, stream=True, **kwargs
            )
            for chunk in stream:
                choice = _first_choice(chunk, self.name)
                piece = (choice.get("delta") or {}).get("content")
                if isinstance(piece, str):
                    pieces.append(piece)
                if choice.get("finish_reason"):
                    finish_reason = str(choice["finish_reason"])
                if time.monotonic() > deadline:
                    stream.close()
                    raise ChatTimeoutError(
                        f"{self.name} did not finish its reply within {self.timeout_s:g} s "
                        f"({len(pieces)} tokens so far); raise --timeout or use a smaller model"
                    )
        except (ValueError, RuntimeError) as exc:
            raise ChatError(f"{self.name} failed: {exc}") from None
        return ChatReply(
            text="".join(pieces),
            finish_reason=finish_reason,
            format_used=used,
            reply_tokens=len(pieces),
            model=self.name,
        )

    def grammar(self, json_schema: dict[str, Any] | None) -> Any:
        """The llama.cpp grammar for replies that follow *json_schema* (any JSON object when None)."""
        llama_grammar = self._llama_cpp.llama_grammar
        if json_schema is None:
            key = ""
            build = lambda: llama_grammar.LlamaGrammar.from_string(llama_grammar.JSON_GBNF, verbose=False)  # noqa: E731
        else:
            key = json.dumps(grammar_safe_schema(json_schema), sort_keys=True)
            build = lambda: llama_grammar.LlamaGrammar.from_string(  # noqa: E731
                strict_string_chars(llama_grammar.json_schema_to_gbnf(key)), verbose=False
            )
        if key not in self._grammars:
            try:
                self._grammars[key] = build()
            except Exception as exc:  # the converter raises bare Exception/AssertionError/ValueError
                raise ChatError(f"{self.name}: the reply schema cannot be turned into a grammar: {exc}") from None
            logger.debug("built a grammar for a %d-character schema", len(key))
        return self._grammars[key]


#: The string character rule of llama-cpp-python's schema converter (0.3.x): it lets raw
#: control characters (a newline) into strings, which JSON forbids, and real replies hold them.
_LOOSE_CHAR_RULE = re.compile(r'^char ::= \[\^"\\\\\]', re.MULTILINE)
_STRICT_CHAR_CLASS = r'[^"\\\x7F\x00-\x1F]'


def strict_string_chars(gbnf: str) -> str:
    """*gbnf* with string characters limited to what JSON allows unescaped (as llama.cpp's own converter does)."""
    return _LOOSE_CHAR_RULE.sub(lambda _: f"char ::= {_STRICT_CHAR_CLASS}", gbnf)


def _close_llama(llm: Any) -> None:
    with contextlib.suppress(Exception):
        llm.close()


def _first_choice(chunk: Any, name: str) -> dict[str, Any]:
    try:
        choice = chunk["choices"][0]
    except (KeyError, IndexError, TypeError):
        raise MalformedReplyError(f"{name} streamed a chunk without a choice") from None
    if not isinstance(choice, dict):
        raise MalformedReplyError(f"{name} streamed a choice that is not an object")
    return choice
