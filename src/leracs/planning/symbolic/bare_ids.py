"""Bare numbers that name objects on the table ("push 3 forward twice", "5 into 1",
"4 halfway to 0", "give me 5").

The normaliser already reads numbers that a marker word, a kind word, an arrow or "open"
marks as ids. Here, with the table in view, any other bare number that is the marker id of
an object on the table becomes ``#N`` too, unless it is a count, a distance or a quantity:
a number before a unit or a noun ("3 times", "5 cm", "2 cubes", "1 of them"), after a word
that makes it a count ("push it 2 to the left", "by 2"), or next to another number ("2 or 3").
"""

from __future__ import annotations

import re

from leracs.planning.symbolic.lexicon import KIND_WORDS, word_tuple
from leracs.scene.environment import Environment

#: Words after which a number counts ("push it 2 left", "by 2", "another 2").
_COUNT_AFTER = word_tuple("bare_ids.COUNT_AFTER")
#: Words before which a number counts or measures ("3 times", "5 cm", "2 of them").
_UNITS = word_tuple("bare_ids.UNITS")
_NOUNS = sorted({*KIND_WORDS, *(f"{w}s" for w in KIND_WORDS), *(f"{w}es" for w in KIND_WORDS)}, key=len)
_BARE = re.compile(
    r"(?<![\w#.])(?<!\d )"
    + "".join(rf"(?<!\b{w} )" for w in _COUNT_AFTER)
    + r"(\d{1,3})(?![\w.]\d|\w)(?!\s*(?:-|or\b)\s*\d)"
    + r"(?!\s+(?:" + "|".join(reversed([*_UNITS, *_NOUNS])) + r")\b)"
)


def name_objects(text: str, environment: Environment) -> str:
    """Normalised *text* with bare numbers that are marker ids on the table as ``#N``."""
    known = set(environment.marker_ids())
    if not known or not re.search(r"\d", text):
        return text
    return _BARE.sub(lambda m: f"#{int(m.group(1))}" if str(int(m.group(1))) in known else m.group(0), text)
