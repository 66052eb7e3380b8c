"""Wordings put in plain English before the text is normalised: common Spanish, Italian,
Dutch and French words of a speaker who mixes languages ("Dame el cubo azul" -> "give me the blue cube",
"geef me de blauwe kubus" -> "give me the blue cube"), texting
spellings with digits ("n2", "1st", "either 1"), a side before the noun ("the right side
holder"), "+" between words as "and", and shares of the way said in per cent
("50%" -> "halfway")."""

from __future__ import annotations

import re
from collections.abc import Iterable

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import COLOUR_WORDS, KIND_WORDS

#: Spanish words and phrases -> English (longest first, so "a la derecha" before "la"), and
#: texting spellings with digits ("n2" -> "into"), which would otherwise read as marker ids.
_LOANWORDS: dict[str, str] = (
    lexicon.word_map("rewording.SPANISH")
    | lexicon.word_map("rewording.ITALIAN")
    | lexicon.word_map("rewording.DUTCH")
    | lexicon.word_map("rewording.FRENCH")
    | lexicon.word_map("rewording.TEXTING")
    | lexicon.word_map("rewording.IDIOMS")
)
_LOAN = re.compile(
    r"(?<![\w])(" + "|".join(re.escape(w) for w in sorted(_LOANWORDS, key=len, reverse=True)) + r")(?![\w])",
    re.IGNORECASE,
)


def _spanish_for(english: Iterable[str]) -> list[str]:
    """The Spanish words of the lexicon whose English (singular) is one of *english*."""
    wanted = set(english)
    return [w for w, e in _LOANWORDS.items() if e in wanted or e[:-1] in wanted or e[:-2] in wanted]


_NOUNS = _spanish_for(KIND_WORDS)
_COLOURS = _spanish_for(COLOUR_WORDS)
#: "cubo rojo": a Spanish noun before its colour, put in the English order ("rojo cubo").
_NOUN_COLOUR = re.compile(rf"(?<![\w])({'|'.join(_NOUNS)})\s+({'|'.join(_COLOURS)})(?![\w])", re.IGNORECASE)
#: Per cent of the way -> the words the push reader knows.
_SHARES: dict[str, str] = lexicon.word_map("rewording.PER_CENT")
_PER_CENT = re.compile(r"\b(\d{1,3})\s?%")
#: "open right holder + fuse in it": a plus between words is "and".
_PLUS = re.compile(r"(?<=[a-z])\s+\+\s+(?=[a-z])", re.IGNORECASE)
#: "the right side holder": a side said before the noun, as "the right holder".
_SIDE_NOUN = re.compile(
    rf"\b(left|right)[- ]side\s+(?=(?:{'|'.join(sorted(KIND_WORDS, key=len, reverse=True))}|one)\b)", re.IGNORECASE
)


#: "same again with the blue": a colour after "the" with no noun after it, as "the blue one".
_BARE_COLOUR = re.compile(
    rf"\b(the|that|this)\s+({'|'.join(sorted(COLOUR_WORDS, key=len, reverse=True))})"
    r"(?=\s*(?:$|[,.;!?]|(?:too|then|please|instead|first|as well|also)\b))",
    re.IGNORECASE,
)


#: "then fuse in the right": a side after "in the" at the end of a clause, as "the right one".
_BARE_SIDE = re.compile(
    r"\b(in|into|inside)\s+the\s+(left|right|middle|centre|center)(?=\s*(?:$|[,.;!?]))", re.IGNORECASE
)


def in_english(text: str) -> str:
    """*text* with the Spanish, Dutch and French words of the lexicon in English and "50%" as "halfway"."""
    out = _SIDE_NOUN.sub(r"\1 ", _NOUN_COLOUR.sub(r"\2 \1", _PLUS.sub(" and ", text)))
    out = _LOAN.sub(lambda m: _LOANWORDS[m.group(1).lower()], out)
    out = _BARE_SIDE.sub(r"\1 the \2 one", _BARE_COLOUR.sub(r"\1 \2 one", out))
    return _PER_CENT.sub(lambda m: _SHARES.get(m.group(1), m.group(0)), out)
