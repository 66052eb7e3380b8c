"""A tolerant reader for the JSON that people and language models actually write.

Accepts, besides strict JSON: markdown code fences, prose before and after the first
top-level object, a leading ``name =`` or ``name:`` label, single-quoted strings, trailing
commas, Python's ``True``/``False``/``None``, and duplicate keys (the last one wins, and
the duplicates are reported). Nothing is ever evaluated: this is a parser.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Any, ClassVar

from leracs.errors import LeracsError


class JsonishError(LeracsError):
    """The text holds no readable JSON object; the message says where and why."""


_FENCE = re.compile(r"```[a-zA-Z0-9_-]*\s*\n?(.*?)```", re.DOTALL)


@dataclass
class ParseReport:
    """What the tolerant reader had to forgive to read a text."""

    repairs: list[str] = field(default_factory=list)
    duplicate_keys: list[str] = field(default_factory=list)


def extract_object_text(text: str) -> str:
    """Return the first balanced ``{...}`` block in *text* (fences and prose removed)."""
    fenced = _FENCE.findall(text)
    candidates = [*fenced, text] if fenced else [text]
    for candidate in candidates:
        start = candidate.find("{")
        if start < 0:
            continue
        end = _matching_brace(candidate, start)
        if end is not None:
            return candidate[start : end + 1]
    if "{" in text:
        raise JsonishError(
            "the reply's JSON object is not closed (was it truncated?): "
            f"{len(text)} characters, no matching '}}' for the first '{{'"
        )
    raise JsonishError("the reply holds no JSON object: expected a '{...}' dictionary")


def _matching_brace(text: str, start: int) -> int | None:
    depth = 0
    quote: str | None = None
    i = start
    while i < len(text):
        ch = text[i]
        if quote:
            if ch == "\\":
                i += 2
                continue
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch if _opens_string(text, i) else None
        elif ch in "{[":
            depth += 1
        elif ch in "}]":
            depth -= 1
            if depth == 0:
                return i
        i += 1
    return None


def _opens_string(text: str, i: int) -> bool:
    """A single quote inside a word (``it's``) is an apostrophe, not a string."""
    if text[i] == '"':
        return True
    before = text[i - 1] if i > 0 else " "
    return not before.isalnum()


def loads(text: str, report: ParseReport | None = None) -> Any:
    """Parse the first JSON object in *text*, forgiving the quirks listed above."""
    report = report if report is not None else ParseReport()
    body = extract_object_text(text)
    try:
        return json.loads(body, object_pairs_hook=lambda pairs: _pairs(pairs, report))
    except json.JSONDecodeError:
        report.repairs.append("non-standard JSON (quotes, commas or literals) was repaired")
    try:
        return _Reader(body, report).read_document()
    except JsonishError:
        if '\\\\"' not in body:
            raise
    # Text copied out of a Python string literal escapes its quotes twice (\\").
    report.repairs.append("doubly escaped quotes were unescaped once")
    return _Reader(body.replace('\\\\"', '\\"'), report).read_document()


def _pairs(pairs: list[tuple[str, Any]], report: ParseReport) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            report.duplicate_keys.append(key)
        out[key] = value
    return out


class _Reader:
    """Recursive-descent reader for relaxed JSON."""

    _LITERALS: ClassVar[dict[str, Any]] = {
        "true": True,
        "false": False,
        "null": None,
        "True": True,
        "False": False,
        "None": None,
    }

    def __init__(self, text: str, report: ParseReport) -> None:
        self.text = text
        self.pos = 0
        self.report = report

    def fail(self, what: str) -> JsonishError:
        line = self.text.count("\n", 0, self.pos) + 1
        snippet = self.text[self.pos : self.pos + 30].replace("\n", " ")
        return JsonishError(f"unreadable JSON at line {line}: {what} (near {snippet!r})")

    def skip(self) -> None:
        while self.pos < len(self.text) and self.text[self.pos] in " \t\r\n":
            self.pos += 1

    def peek(self) -> str:
        self.skip()
        return self.text[self.pos] if self.pos < len(self.text) else ""

    def read_document(self) -> Any:
        value = self.read_value()
        if self.peek():
            raise self.fail("text after the end of the object")
        return value

    def read_value(self) -> Any:
        ch = self.peek()
        if ch == "{":
            return self.read_object()
        if ch == "[":
            return self.read_array()
        if ch in "\"'":
            return self.read_string()
        return self.read_bare()

    def read_object(self) -> dict[str, Any]:
        self.pos += 1
        pairs: list[tuple[str, Any]] = []
        while True:
            ch = self.peek()
            if ch == "}":
                self.pos += 1
                return _pairs(pairs, self.report)
            if not ch:
                raise self.fail("object not closed")
            key = self.read_string() if ch in "\"'" else str(self.read_bare())
            if self.peek() != ":":
                raise self.fail("expected ':' after a key")
            self.pos += 1
            pairs.append((key, self.read_value()))
            ch = self.peek()
            if ch == ",":
                self.pos += 1
            elif ch != "}":
                raise self.fail("expected ',' or '}' in an object")

    def read_array(self) -> list[Any]:
        self.pos += 1
        items: list[Any] = []
        while True:
            ch = self.peek()
            if ch == "]":
                self.pos += 1
                return items
            if not ch:
                raise self.fail("list not closed")
            items.append(self.read_value())
            ch = self.peek()
            if ch == ",":
                self.pos += 1
            elif ch != "]":
                raise self.fail("expected ',' or ']' in a list")

    def read_string(self) -> str:
        quote = self.text[self.pos]
        self.pos += 1
        out: list[str] = []
        escapes = {"n": "\n", "t": "\t", "r": "\r", "b": "\b", "f": "\f", "/": "/"}
        while self.pos < len(self.text):
            ch = self.text[self.pos]
            if ch == "\\" and self.pos + 1 < len(self.text):
                nxt = self.text[self.pos + 1]
                if nxt == "u" and re.fullmatch(r"[0-9a-fA-F]{4}", self.text[self.pos + 2 : self.pos + 6]):
                    out.append(chr(int(self.text[self.pos + 2 : self.pos + 6], 16)))
                    self.pos += 6
                    continue
                out.append(escapes.get(nxt, nxt))
                self.pos += 2
                continue
            if ch == quote:
                self.pos += 1
                return "".join(out)
            out.append(ch)
            self.pos += 1
        raise self.fail("string not closed")

    def read_bare(self) -> Any:
        match = re.compile(r"[A-Za-z0-9_+\-.<>()]+").match(self.text, self.pos)
        if not match:
            raise self.fail("expected a value")
        word = match.group(0)
        self.pos = match.end()
        if word in self._LITERALS:
            return self._LITERALS[word]
        try:
            return json.loads(word)
        except json.JSONDecodeError:
            return word
