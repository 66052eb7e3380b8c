"""Shapes of the whole text before it is read: a command said as a heading before the
steps that spell it out ("Swap the cases: red block into the blue case, blue block into
the red case." -- the steps are the request; the heading only names it, so it is dropped),
numbered or labelled steps ("1) open holder 0 2) fuse into holder 0", "Step one: ...":
one sentence each), asides
in brackets, read as asides between commas, and a note's addressee ("Note for Sam:",
"For the night shift:", "Mark, ..."): the request is what follows."""

from __future__ import annotations

import re

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import COUNT_WORDS, VERBS

#: Words that place an object somewhere ("into", "on top of", "->").
_PLACING: frozenset[str] = lexicon.word_set("headings.PLACING")
_ITEM = re.compile(r"(?:^|(?<=\s))(\d{1,2})\)\s+(?=\S)")
#: "Step one:", "step 2 -": a label of a step, said before it.
_LABELS: frozenset[str] = lexicon.word_set("headings.STEP_LABELS")
_LABEL = re.compile(
    rf"(?:^|(?<=[\s.,;]))(?:{'|'.join(_LABELS)})\s+"
    rf"(?:\d{{1,2}}|{'|'.join(sorted(COUNT_WORDS, key=len, reverse=True))})\s*[:.)-]\s*",
    re.IGNORECASE,
)
#: Words in brackets after a space (not "inside(5, 1)", "(marker_id: 4)" or "(id 3)").
_BRACKET = re.compile(r"\s*(?<=\s)\(([^():_#\d]*)\)\s*")
#: "Note for Sam:", "Reminder for whoever's on:", "For Tom:", "Note to night crew:".
_ADDRESSEE = re.compile(
    r"^\s*(?:(?:note|reminder|memo|message)\s*(?:(?:for|to)\s+[^:.!?]{1,30})?|(?:for|to)\s+[^:.!?]{1,30}):\s*", re.I
)
#: "Mark, for the test run ...": a name said first, followed by a comma.
_NAME_FIRST = re.compile(r"^\s*(?:(?i:hi|hey|hello|dear)\s+)?([A-Z][a-z]+),\s*")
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


def numbered_steps(text: str) -> str:
    """*text* with steps numbered 1), 2), ... as sentences of their own; the
    numbers are not marker ids. Only a run that starts at 1 and counts up is a list.
    Labelled steps ("Step one: ... Step two: ...") are sentences too."""
    text = _LABEL.sub(". ", text).lstrip(". ")
    items = list(_ITEM.finditer(text))
    numbers = [int(m.group(1)) for m in items]
    if len(items) < 2 or numbers != list(range(1, len(items) + 1)):
        return text
    out, last = [], 0
    for m in items:
        out.append(text[last : m.start()].rstrip(" ,;"))
        last = m.end()
    out.append(text[last:])
    return ". ".join(part for part in out if part.strip())


def brackets_as_commas(text: str) -> str:
    """ "put the fuse in it (the dummy one, it is the only fuse)" -> "..., the dummy one, ..., ":
    what a bracket holds is an aside, read as one between commas."""
    return _BRACKET.sub(lambda m: f", {m.group(1)}, " if len(m.group(1).split()) >= 2 else m.group(0), text).strip(" ,")


def without_addressee(text: str) -> str:
    """*text* without the addressee of a note ("Note for Sam:", "Lena, ..."); a name is
    dropped only when the reader does not know it as a word."""
    out = _ADDRESSEE.sub("", text, count=1)
    name = _NAME_FIRST.match(out)
    said = name.group(1).lower() if name is not None else ""
    known = said in lexicon.KNOWN_WORDS or said in lexicon.TYPOS or lexicon.in_vocabulary(said)
    if name is not None and not known:
        out = out[name.end() :]
    return out
