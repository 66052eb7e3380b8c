"""The ChatModel protocol: one call that turns a conversation into the model's next reply.

Messages are plain data (role, text, optional images); a backend turns them into its own
wire format (OpenAI chat completions, llama.cpp, a script). Sizes are counted in tokens
with :func:`estimate_tokens`, a deliberately pessimistic estimate (about 3 characters per
token for JSON-heavy text) so that a conversation judged to fit really fits.
"""

from __future__ import annotations

import base64
import io
import math
import re
from enum import StrEnum
from pathlib import Path
from typing import Any, Literal, Protocol, runtime_checkable

from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError

#: Characters per token assumed by :func:`estimate_tokens` (English prose is ~4, JSON ~3).
CHARS_PER_TOKEN = 3.0
#: Tokens charged for one image (a 512×512 tile at high detail costs ~765 with OpenAI).
IMAGE_TOKENS = 1000
#: Tokens charged per message for the role and separators of the chat template.
MESSAGE_OVERHEAD_TOKENS = 4


class ChatError(LeracsError):
    """A chat model could not give a reply; the message says what went wrong and where."""


class ChatTimeoutError(ChatError):
    """The model did not answer within the time limit (after the allowed retries)."""


class ChatServerError(ChatError):
    """The server answered with an error status (after the allowed retries)."""

    def __init__(self, message: str, status: int | None = None) -> None:
        super().__init__(message)
        self.status = status


class MalformedReplyError(ChatError):
    """The server's answer is not a chat completion (no JSON, no choices, no text)."""


class Role(StrEnum):
    SYSTEM = "system"
    USER = "user"
    ASSISTANT = "assistant"


class ChatImage(BaseModel):
    """An encoded image (PNG or JPEG bytes) attached to a user message."""

    model_config = ConfigDict(frozen=True)

    media_type: Literal["image/png", "image/jpeg"] = "image/png"
    data: bytes = Field(repr=False)

    @classmethod
    def from_file(cls, path: Path) -> ChatImage:
        suffix = path.suffix.lower()
        if suffix not in (".png", ".jpg", ".jpeg"):
            raise ChatError(f"image {path.name}: only .png, .jpg and .jpeg images can be sent")
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise ChatError(f"cannot read image {path}: {exc.strerror}") from None
        return cls(media_type="image/png" if suffix == ".png" else "image/jpeg", data=data)

    @classmethod
    def from_rgb(cls, rgb: Any) -> ChatImage:
        """PNG-encode an (H, W, 3) uint8 RGB array (a camera frame or an annotated snapshot)."""
        import numpy as np
        from PIL import Image

        array = np.asarray(rgb)
        if array.ndim != 3 or array.shape[2] != 3 or array.dtype != np.uint8:
            raise ChatError(f"an image must be an (H, W, 3) uint8 array, got {array.shape} {array.dtype}")
        buffer = io.BytesIO()
        Image.fromarray(array).save(buffer, format="PNG")
        return cls(media_type="image/png", data=buffer.getvalue())

    def data_url(self) -> str:
        """``data:image/png;base64,...`` as the OpenAI image_url content part wants it."""
        return f"data:{self.media_type};base64,{base64.b64encode(self.data).decode('ascii')}"


class ChatMessage(BaseModel):
    """One turn of a conversation."""

    model_config = ConfigDict(frozen=True)

    role: Role
    content: str
    images: tuple[ChatImage, ...] = ()

    @classmethod
    def system(cls, content: str) -> ChatMessage:
        return cls(role=Role.SYSTEM, content=content)

    @classmethod
    def user(cls, content: str, images: tuple[ChatImage, ...] = ()) -> ChatMessage:
        return cls(role=Role.USER, content=content, images=images)

    @classmethod
    def assistant(cls, content: str) -> ChatMessage:
        return cls(role=Role.ASSISTANT, content=content)

    @property
    def tokens(self) -> int:
        """Estimated size in tokens (text, images and per-message overhead)."""
        return estimate_tokens(self.content) + IMAGE_TOKENS * len(self.images) + MESSAGE_OVERHEAD_TOKENS


class ReplyFormat(BaseModel):
    """What the reply should be: free text, or one JSON object (optionally with a schema)."""

    model_config = ConfigDict(frozen=True)

    kind: Literal["text", "json"] = "text"
    name: str = Field(default="reply", pattern=r"^[A-Za-z0-9_-]{1,64}$")
    json_schema: dict[str, Any] | None = None

    @classmethod
    def text(cls) -> ReplyFormat:
        return cls()

    @classmethod
    def json_object(cls, name: str, json_schema: dict[str, Any] | None = None) -> ReplyFormat:
        return cls(kind="json", name=name, json_schema=json_schema)


class FormatUsed(StrEnum):
    """How the backend actually constrained the reply (servers differ in what they take)."""

    JSON_SCHEMA = "json_schema"
    JSON_OBJECT_SCHEMA = "json_object+schema"
    JSON_OBJECT = "json_object"
    TEXT = "text"


class ChatReply(BaseModel):
    """The model's reply; ``truncated`` when it stopped at the token limit."""

    model_config = ConfigDict(frozen=True)

    text: str
    finish_reason: str = "stop"
    format_used: FormatUsed = FormatUsed.TEXT
    prompt_tokens: int | None = None
    reply_tokens: int | None = None
    model: str = ""

    @property
    def truncated(self) -> bool:
        return self.finish_reason == "length"


@runtime_checkable
class ChatModel(Protocol):
    """Anything that continues a conversation.

    ``context_tokens`` is the model's context window (prompt + reply) in tokens;
    ``max_reply_tokens`` the most tokens one reply may take.
    """

    name: str
    context_tokens: int
    max_reply_tokens: int

    def complete(self, messages: list[ChatMessage], *, reply_format: ReplyFormat | None = None) -> ChatReply:
        """The next assistant message for *messages*; raises :class:`ChatError` on failure."""
        ...


class ChatModelBase:
    """What every chat model here keeps of the :class:`ChatModel` protocol: its name and
    token limits, set once for all backends."""

    def __init__(self, name: str, *, context_tokens: int, max_reply_tokens: int) -> None:
        self.name = name
        self.context_tokens = context_tokens
        self.max_reply_tokens = max_reply_tokens


def estimate_tokens(text: str) -> int:
    """A pessimistic token count of *text* (``len / CHARS_PER_TOKEN``, rounded up)."""
    return math.ceil(len(text) / CHARS_PER_TOKEN)


# ---- schemas for grammar engines ----------------------------------------------------
#: Escapes a grammar-safe pattern may use: escaped punctuation matches itself, and ``\d``
#: and ``\w`` match only digits, letters and ``_``.
_SAFE_ESCAPES = frozenset("()[]{}.*+?|^$-/,:<>=!#&~@%'dw")


def pattern_is_grammar_safe(pattern: str) -> bool:
    r"""True when *pattern* cannot match a character that JSON escapes inside strings.

    Grammar engines that build a grammar from a schema (llama.cpp's json_schema_to_gbnf,
    its server) copy pattern characters into the grammar without JSON escaping, so a
    pattern that can match a quote, a backslash or a control character makes every reply
    that follows the grammar invalid JSON. Conservative: a literal quote, ``.``, a negated
    class ``[^...]``, a class range over ``"`` or ``\``, any escape outside
    :data:`_SAFE_ESCAPES` (``\\``, ``\x22``, ``\s``, ``\S``, ...) or a control character
    counts as unsafe, and so does a pattern not anchored with ``^...$`` (llama.cpp refuses it).
    """
    if not (pattern.startswith("^") and pattern.endswith("$")):
        return False
    for char_class in re.finditer(r"\[([^\]]*)\]", pattern):
        for low, high in re.findall(r"([^\\])-([^\]])", char_class.group(1)):
            if any(low <= ch <= high for ch in '"\\'):
                return False
    i = 0
    while i < len(pattern):
        ch = pattern[i]
        if ch == "\\":
            if i + 1 >= len(pattern) or pattern[i + 1] not in _SAFE_ESCAPES:
                return False
            i += 2
            continue
        if ch in '".' or ord(ch) < 0x20 or pattern.startswith("[^", i):
            return False
        i += 1
    return True


#: Values a bounded number becomes for a grammar engine (see :func:`grammar_safe_schema`).
BOUNDED_NUMBER_STEPS = 20
_BOUNDS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")


def bounded_number_grid(schema: dict[str, Any]) -> list[float | int] | None:
    """The values a bounded ``number``/``integer`` schema may take, on a grid; None if unbounded.

    Grammar engines (llama.cpp's schema-to-grammar among them) do not enforce numeric
    bounds, so a bounded number is offered as an ``enum``: every integer of a range of at
    most :data:`BOUNDED_NUMBER_STEPS` + 1 values, or :data:`BOUNDED_NUMBER_STEPS` even
    steps of a real range (its open ends left out).
    """
    kind = schema.get("type")
    if kind not in ("number", "integer") or "enum" in schema:
        return None
    low = schema.get("minimum", schema.get("exclusiveMinimum"))
    high = schema.get("maximum", schema.get("exclusiveMaximum"))
    if not isinstance(low, int | float) or not isinstance(high, int | float) or high < low:
        return None
    if kind == "integer":
        first = int(low) + (1 if "exclusiveMinimum" in schema else 0)
        last = int(high) - (1 if "exclusiveMaximum" in schema else 0)
        return list(range(first, last + 1)) if 0 <= last - first <= BOUNDED_NUMBER_STEPS else None
    step = (high - low) / BOUNDED_NUMBER_STEPS
    grid = [round(low + i * step, 6) for i in range(BOUNDED_NUMBER_STEPS + 1)]
    if "exclusiveMinimum" in schema and "minimum" not in schema:
        grid = grid[1:]
    if "exclusiveMaximum" in schema and "maximum" not in schema:
        grid = grid[:-1]
    return grid


def grammar_safe_schema(schema: Any) -> Any:
    """A copy of *schema* that grammar engines turn into a grammar that enforces it.

    ``pattern`` keywords they mishandle are left out, and bounded numbers become an
    ``enum`` on a grid (:func:`bounded_number_grid`), since the engines ignore numeric
    bounds. The values are still checked after parsing (by the pydantic models that read them).
    """
    if isinstance(schema, list):
        return [grammar_safe_schema(item) for item in schema]
    if not isinstance(schema, dict):
        return schema
    grid = bounded_number_grid(schema)
    if grid is not None:
        kept = {key: value for key, value in schema.items() if key not in _BOUNDS and key != "type"}
        return {**kept, "enum": grid}
    out: dict[str, Any] = {}
    for key, value in schema.items():
        if key == "pattern" and isinstance(value, str) and not pattern_is_grammar_safe(value):
            continue
        # "properties" and "$defs" map names to schemas; the names themselves stay.
        out[key] = grammar_safe_schema(value)
    return out
