"""Relative clauses said without "that": "whichever cube is closer to the red case" as
"the cube that is closer to the red case" (the noun-phrase reader reads the latter)."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import KIND_WORDS, Token

#: Words that open a free relative over a head noun ("whichever cube is ...").
_FREE: frozenset[str] = lexicon.word_set("relatives.FREE")
#: Words after "is" that pick one object by place or size ("closer", "nearest", "on").
_PICKING: frozenset[str] = lexicon.word_set("language.DEGREE_WORDS") | lexicon.word_set("spatial._NEAR")
#: Words after "whatever is" that say where the thing is ("sitting", "in front of", "behind").
_PLACED: frozenset[str] = (
    _PICKING
    | lexicon.word_set("spatial.POSTURES")
    | lexicon.word_set("spatial._DESTINATION_WORDS")
    | lexicon.word_set("relatives.PLACED")
)


def free_relatives(tokens: list[Token]) -> list[Token]:
    """ "whichever (of the) cube(s) is closer to X" -> "the cube that is closer to X";
    "whatever is sitting in front of X" -> "the thing that is sitting in front of X"; "the box
    which is also red" -> "the box which is red"."""
    texts = [t.text for t in tokens]
    for k in range(1, len(texts) - 1):
        if texts[k] == "also" and texts[k - 1] in ("is", "are") and k > 1 and texts[k - 2] in ("which", "that"):
            return free_relatives([*tokens[:k], *tokens[k + 1 :]])
    for k in range(len(texts) - 2):
        if texts[k] in _FREE and texts[k + 1] in ("is", "are") and texts[k + 2] in _PLACED:
            the, thing, that = (Token(w, False, w) for w in ("the", "thing", "that"))
            return [*tokens[:k], the, thing, that, *free_relatives(tokens[k + 1 :])]
    for k in range(len(texts) - 3):
        head = k + 1 + (texts[k + 1] == "of" and texts[k + 2] == "the") * 2
        if texts[k] not in _FREE or head + 2 > len(texts) or texts[head] not in {*KIND_WORDS, "one"}:
            continue
        if texts[head + 1] in ("is", "are") and head + 2 < len(texts) and texts[head + 2] in _PICKING:
            the, that = Token("the", False, "the"), Token("that", False, "that")
            one = Token(tokens[head].text, False, tokens[head].text)  # "whichever of the cubes": one of them
            return [*tokens[:k], the, one, that, *free_relatives(tokens[head + 1 :])]
    return tokens
