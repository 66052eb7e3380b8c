"""Instructions written as code, put in words before the text is normalised: a method call
on an object ("green_rect.push(forward, 3)" -> "push green rect forward 3 times"), a call
of a verb ("stack(top=red_cube, bottom=blue_cube)" -> "stack red cube on blue cube",
"open(holder=4)"), an indexed name ("holder[0]" -> "holder 0") and a share of the way as a
keyword ("frac=0.5" -> "50%"). Names that are no verb of the lexicon are left as they are."""

from __future__ import annotations

import re

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import DIRECTION_WORDS, VERBS

#: Keyword arguments -> the word said before their value ("" for the object itself).
_KEYWORDS: dict[str, str] = lexicon.word_map("notation.KEYWORDS")
#: Keywords whose value is a share of the way ("frac=0.5").
_SHARES: frozenset[str] = lexicon.word_set("notation.SHARES")
#: Verbs of a method call -> the word before a positional argument ("fuse.insert(holder_0)").
_BEFORE_PLACE: dict[str, str] = lexicon.word_map("notation.BEFORE_PLACE")
_INDEXED = re.compile(r"\b([a-z]+)\[(\d{1,3})\]", re.IGNORECASE)
_CALL = re.compile(r"(?:\b([a-z][a-z_]*(?:\[\d{1,3}\])?)\.)?\b([a-z][a-z_]*)\(([^()]*)\)", re.IGNORECASE)


def _argument(arg: str, after_direction: bool) -> tuple[int, str]:
    """(0 for the object, 1 for the rest) and the words of one argument."""
    key, _, value = arg.partition("=") if "=" in arg else ("", "", arg)
    key, value = key.strip().lower(), value.strip().replace("_", " ")
    if key in _SHARES:
        try:
            return 1, f", {round(float(value) * 100)}%"
        except ValueError:
            return 1, value
    if not key:
        if value.isdigit() and after_direction:
            return 1, f"{value} times"  # "push(forward, 3)"
        if value.isdigit():
            return 0, f"marker {value}"  # "hand_over(0)"
        return 1 if value.lower() in DIRECTION_WORDS else 0, value
    said = _KEYWORDS.get(key)
    if said is None:
        return 1, f"{key} {value}"
    return (0, value) if not said else (1, f"{said} {value}")


def _in_words(match: re.Match[str]) -> str:
    receiver, name, args = match.group(1), match.group(2), match.group(3)
    verb, *particle = name.lower().split("_")
    if verb not in VERBS:
        return match.group(0)
    objects = [_INDEXED.sub(r"\1 \2", receiver).replace("_", " ")] if receiver else []
    rest: list[str] = []
    previous = ""
    for arg in (a for a in args.split(",") if a.strip()):
        role, words = _argument(_INDEXED.sub(r"\1_\2", arg), previous.lower() in DIRECTION_WORDS)
        if role == 0 and receiver:  # "yellow_rect.push_toward(blue_case)": where it goes
            role, words = 1, " ".join(particle or [_BEFORE_PLACE.get(verb, "")]) + " " + words
            particle = []
        (objects if role == 0 else rest).append(words)
        previous = arg.strip()
    said = " ".join([verb, *particle, " and ".join(objects), *rest])
    return f" {said.replace(' ,', ',')} "


def in_words(text: str) -> str:
    """*text* with calls written as code put in words (unchanged when there are none)."""
    if "(" not in text:
        return text
    return _CALL.sub(_in_words, text)
