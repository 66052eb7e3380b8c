"""A scripted chat model: replays prepared replies in order, for tests and demos.

It records every request (the messages and the reply format) so a test can check what
would have been sent, and it can raise a prepared :class:`ChatError` in place of a reply
(a timeout, a server error). A script file is JSON: a list whose items are reply texts or
``{"text": ..., "finish_reason": "length"}`` objects.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from leracs.errors import read_json_file
from leracs.planning.chat.base import ChatError, ChatMessage, ChatModelBase, ChatReply, FormatUsed, ReplyFormat


@dataclass(frozen=True)
class ScriptedRequest:
    """What one call of :meth:`ScriptedChatModel.complete` was given."""

    messages: tuple[ChatMessage, ...]
    reply_format: ReplyFormat | None


ScriptItem = str | ChatReply | ChatError


class ScriptedChatModel(ChatModelBase):
    """Gives the scripted replies one per call; raises :class:`ChatError` when they run out."""

    def __init__(
        self,
        replies: Iterable[ScriptItem],
        *,
        name: str = "scripted",
        context_tokens: int = 32768,
        max_reply_tokens: int = 4096,
    ) -> None:
        super().__init__(name, context_tokens=context_tokens, max_reply_tokens=max_reply_tokens)
        self._script: deque[ScriptItem] = deque(replies)
        self._given = len(self._script)
        self.requests: list[ScriptedRequest] = []

    @classmethod
    def from_file(cls, path: Path, **options: int) -> ScriptedChatModel:
        """Read a script: a JSON list of reply texts or {"text", "finish_reason"} objects."""
        items = read_json_file(path, "chat script", ChatError)
        if not isinstance(items, list):
            raise ChatError(f"chat script {path} must be a JSON list of replies")
        replies: list[ScriptItem] = []
        for number, item in enumerate(items, start=1):
            if isinstance(item, str):
                replies.append(item)
            elif isinstance(item, dict) and isinstance(item.get("text"), str):
                replies.append(ChatReply(text=item["text"], finish_reason=str(item.get("finish_reason", "stop"))))
            else:
                raise ChatError(
                    f'chat script {path}, reply {number}: expected a text or {{"text": ..., "finish_reason": ...}}'
                )
        return cls(replies, name=f"scripted:{Path(path).name}", **options)

    @property
    def remaining(self) -> int:
        return len(self._script)

    def complete(self, messages: list[ChatMessage], *, reply_format: ReplyFormat | None = None) -> ChatReply:
        self.requests.append(ScriptedRequest(tuple(messages), reply_format))
        if not self._script:
            raise ChatError(f"{self.name} has no reply left (it was given {self._given})")
        item = self._script.popleft()
        if isinstance(item, ChatError):
            raise item
        if isinstance(item, ChatReply):
            return item
        used = FormatUsed.TEXT if reply_format is None or reply_format.kind == "text" else FormatUsed.JSON_SCHEMA
        return ChatReply(text=item, format_used=used, model=self.name)
