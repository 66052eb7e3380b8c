"""An OpenAI-compatible chat backend through the official ``openai`` client.

Works with api.openai.com and with local servers that speak the same protocol
(llama-cpp-python's ``python -m llama_cpp.server``, vLLM, Ollama, LM Studio). Settings
come from the arguments or, when an argument is not given, from the environment at the
time the model is made: ``OPENAI_BASE_URL``, ``OPENAI_API_KEY``, ``LERACS_MODEL``.

Structured output is asked for in the strongest form the server takes: a JSON schema
(``response_format={"type": "json_schema", ...}``), else a JSON object constrained by the
schema (``{"type": "json_object", "schema": ...}``, which llama-cpp-python's server takes
while it answers HTTP 500 to the first form), else any JSON object, else plain text. The
first form that works is remembered for later calls of the same model. The schema is
sent without patterns that grammar engines mishandle
(:func:`~leracs.planning.chat.base.grammar_safe_schema`): llama.cpp's server and others
build a grammar from it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

from leracs.errors import UsageError
from leracs.planning.chat.base import (
    ChatError,
    ChatMessage,
    ChatModelBase,
    ChatReply,
    ChatServerError,
    ChatTimeoutError,
    FormatUsed,
    MalformedReplyError,
    ReplyFormat,
    Role,
    grammar_safe_schema,
)

if TYPE_CHECKING:
    import openai

#: HTTP statuses with which servers refuse a response_format they do not support.
_FORMAT_REFUSALS = frozenset({400, 404, 415, 422, 500, 501})
#: Placeholder key for local servers that take none (the client insists on one).
LOCAL_API_KEY = "not-needed"


@dataclass(frozen=True)
class OpenAISettings:
    """Where and how to reach the server; ``base_url`` None means api.openai.com."""

    model: str
    base_url: str | None = None
    api_key: str = LOCAL_API_KEY
    timeout_s: float = 120.0
    max_retries: int = 2

    @classmethod
    def resolve(
        cls,
        *,
        model: str | None = None,
        base_url: str | None = None,
        api_key: str | None = None,
        timeout_s: float = 120.0,
        max_retries: int = 2,
    ) -> OpenAISettings:
        """Fill what is not given from OPENAI_BASE_URL, OPENAI_API_KEY and LERACS_MODEL."""
        model = model or os.environ.get("LERACS_MODEL") or None
        base_url = base_url or os.environ.get("OPENAI_BASE_URL") or None
        api_key = api_key or os.environ.get("OPENAI_API_KEY") or None
        if not model:
            raise UsageError("no model name: pass --model NAME or set LERACS_MODEL")
        if api_key is None:
            if base_url is None:
                raise UsageError(
                    "no API key for api.openai.com: set OPENAI_API_KEY, or pass --base-url for a local server"
                )
            api_key = LOCAL_API_KEY
        if timeout_s <= 0:
            raise UsageError(f"timeout must be positive seconds, got {timeout_s}")
        if not 0 <= max_retries <= 10:
            raise UsageError(f"retries must be between 0 and 10, got {max_retries}")
        return cls(
            model=model,
            base_url=base_url,
            api_key=api_key,
            timeout_s=timeout_s,
            max_retries=max_retries,
        )

    @property
    def where(self) -> str:
        return self.base_url or "api.openai.com"


class OpenAIChatModel(ChatModelBase):
    """A :class:`~leracs.planning.chat.base.ChatModel` over the OpenAI chat-completions API."""

    def __init__(
        self,
        settings: OpenAISettings,
        *,
        context_tokens: int = 16384,
        max_reply_tokens: int = 4096,
        temperature: float | None = None,
    ) -> None:
        import openai

        super().__init__(f"openai:{settings.model}", context_tokens=context_tokens, max_reply_tokens=max_reply_tokens)
        self.settings = settings
        self.temperature = temperature
        self._openai = openai
        self._client = openai.OpenAI(
            base_url=settings.base_url,
            api_key=settings.api_key,
            timeout=settings.timeout_s,
            max_retries=settings.max_retries,
        )
        #: The structured-output form known to work (None: not probed yet).
        self._working: FormatUsed | None = None
        #: Newer OpenAI models refuse max_tokens and want max_completion_tokens.
        self._token_parameter = "max_tokens"

    # ---- the protocol ---------------------------------------------------------------
    def complete(self, messages: list[ChatMessage], *, reply_format: ReplyFormat | None = None) -> ChatReply:
        reply_format = reply_format or ReplyFormat.text()
        ladder = _ladder(reply_format)
        if self._working in ladder:
            ladder = ladder[ladder.index(self._working) :]
        wire = [to_wire(m) for m in messages]
        first_refusal: str | None = None
        position = 0
        while position < len(ladder):
            used = ladder[position]
            last = position == len(ladder) - 1
            # Until one form has worked, a refusal means "not supported": try the next
            # form at once, without retries. After that, an error is an error.
            probing = self._working is None and not last
            try:
                reply = self._call(wire, reply_format, used, retries=0 if probing else self.settings.max_retries)
            except ChatServerError as exc:
                if exc.status == 400 and "max_completion_tokens" in str(exc) and self._token_parameter == "max_tokens":
                    self._token_parameter = "max_completion_tokens"
                    continue
                if not probing or exc.status not in _FORMAT_REFUSALS:
                    if first_refusal and first_refusal != str(exc):
                        raise ChatServerError(
                            f"{exc} (with {ladder[0].value} output: {first_refusal})", exc.status
                        ) from None
                    raise
                first_refusal = first_refusal or str(exc)
                position += 1
                continue
            if reply_format.kind == "json":
                self._working = used
            return reply
        raise AssertionError("unreachable: the last rung raises or returns")  # pragma: no cover

    # ---- one request ----------------------------------------------------------------
    def _call(self, wire: list[dict[str, Any]], reply_format: ReplyFormat, used: FormatUsed, retries: int) -> ChatReply:
        oa = self._openai
        client = (
            self._client if retries == self.settings.max_retries else self._client.with_options(max_retries=retries)
        )
        extra: dict[str, Any] = {}
        kwargs: dict[str, Any] = {self._token_parameter: self.max_reply_tokens}
        if self.temperature is not None:
            kwargs["temperature"] = self.temperature
        schema = grammar_safe_schema(reply_format.json_schema)
        if used is FormatUsed.JSON_SCHEMA:
            kwargs["response_format"] = {
                "type": "json_schema",
                "json_schema": {
                    "name": reply_format.name,
                    "schema": schema,
                    "strict": False,
                },
            }
        elif used is FormatUsed.JSON_OBJECT_SCHEMA:
            extra["response_format"] = {"type": "json_object", "schema": schema}
        elif used is FormatUsed.JSON_OBJECT:
            kwargs["response_format"] = {"type": "json_object"}
        where = self.settings.where
        attempts = retries + 1
        try:
            response = client.chat.completions.create(
                model=self.settings.model,
                messages=cast(Any, wire),
                extra_body=extra or None,
                **kwargs,
            )
        except oa.APITimeoutError:
            raise ChatTimeoutError(
                f"no reply from {where} within {self.settings.timeout_s:g} s "
                f"({attempts} attempt{'s' if attempts != 1 else ''}); "
                "is the server up and the model loaded?"
            ) from None
        except oa.APIConnectionError as exc:
            raise ChatError(f"cannot reach {where}: {exc.message}; check --base-url / OPENAI_BASE_URL") from None
        except oa.APIResponseValidationError as exc:
            raise MalformedReplyError(f"{where} sent something that is not a chat completion: {exc.message}") from None
        except json.JSONDecodeError as exc:
            raise MalformedReplyError(
                f"{where} sent a reply that is not JSON ({exc.msg} at character {exc.pos})"
            ) from None
        except oa.APIStatusError as exc:
            raise ChatServerError(
                f"{where} answered HTTP {exc.status_code}: {_server_message(exc)}", exc.status_code
            ) from None
        return _reply(response, used, where)


def _ladder(reply_format: ReplyFormat) -> list[FormatUsed]:
    if reply_format.kind == "text":
        return [FormatUsed.TEXT]
    if reply_format.json_schema is None:
        return [FormatUsed.JSON_OBJECT, FormatUsed.TEXT]
    return [
        FormatUsed.JSON_SCHEMA,
        FormatUsed.JSON_OBJECT_SCHEMA,
        FormatUsed.JSON_OBJECT,
        FormatUsed.TEXT,
    ]


def to_wire(message: ChatMessage) -> dict[str, Any]:
    """The chat-completions form of a message; images become data-URL content parts."""
    if not message.images:
        return {"role": message.role.value, "content": message.content}
    if message.role is not Role.USER:
        raise ChatError(f"only user messages can carry images, not {message.role.value} messages")
    parts: list[dict[str, Any]] = [{"type": "text", "text": message.content}]
    parts += [{"type": "image_url", "image_url": {"url": image.data_url()}} for image in message.images]
    return {"role": message.role.value, "content": parts}


def _server_message(exc: openai.APIStatusError) -> str:
    body = exc.body
    if isinstance(body, dict):
        inner = body.get("error", body)
        if isinstance(inner, dict) and inner.get("message"):
            return _one_line(str(inner["message"]))
        if isinstance(inner, str):
            return _one_line(inner)
    return _one_line(exc.message)


def _one_line(text: str, limit: int = 300) -> str:
    flat = " ".join(text.split())
    return flat if len(flat) <= limit else flat[: limit - 1] + "…"


def _reply(response: Any, used: FormatUsed, where: str) -> ChatReply:
    choices = getattr(response, "choices", None)
    if isinstance(response, str) or not choices:
        raise MalformedReplyError(f"{where} sent a reply without choices; expected a chat completion")
    choice = choices[0]
    message = getattr(choice, "message", None)
    content = getattr(message, "content", None)
    if not isinstance(content, str):
        refusal = getattr(message, "refusal", None)
        if refusal:
            raise ChatError(f"the model refused: {_one_line(str(refusal))}")
        raise MalformedReplyError(f"{where} sent a choice without text content")
    usage = getattr(response, "usage", None)
    return ChatReply(
        text=content,
        finish_reason=str(getattr(choice, "finish_reason", None) or "stop"),
        format_used=used,
        prompt_tokens=getattr(usage, "prompt_tokens", None),
        reply_tokens=getattr(usage, "completion_tokens", None),
        model=str(getattr(response, "model", "") or ""),
    )
