"""A command said as a heading before the steps that spell it out: "Swap the cases: red
block into the blue case, blue block into the red case." The steps are the request; the
heading only names it, so it is dropped (read alone, it may mean something else)."""

from __future__ import annotations

import re

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import VERBS

#: Words that place an object somewhere ("into", "on top of", "->").
_PLACING: frozenset[str] = lexicon.word_set("headings.PLACING")
_HEADING = re.compile(r"^\s*([a-z][a-z ']*?)\s*:\s*(?!\d)(.+)$", re.IGNORECASE | re.DOTALL)


def without_heading(text: str) -> str:
    """*text* without a command heading before a colon, when two or more placing steps follow it."""
    match = _HEADING.match(text)
    if match is None:
        return text
    heading, steps = match.group(1).lower().split(), match.group(2)
    parts = [p for p in re.split(r",|;|\band\b|\bthen\b", steps.lower()) if p.strip()]
    placing = [p for p in parts if _PLACING & set(re.findall(r"[a-z]+|->", p))]
    if heading[0] not in VERBS or len(parts) < 2 or len(placing) != len(parts):
        return text
    return steps
