"""A push said with where it stops: "push the green rectangle right until it is up against
the blue cube" is the green rectangle pushed next to the blue cube, on the side it comes
from (its left)."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import DIRECTION_WORDS, Token
from leracs.planning.symbolic.phrases import parse_np

_UNTIL: frozenset[str] = lexicon.word_set("until.UNTIL")
#: Words between "until" and the contact ("it is right up", "it just").
_BETWEEN: frozenset[str] = lexicon.word_set("until.BETWEEN")
_CONTACT: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("until.CONTACT")
#: The side of the object stopped at that a push in a direction arrives on, in side words.
_ARRIVES_ON: dict[str, str] = lexicon.word_map("until.ARRIVES_ON")


def _tok(word: str) -> Token:
    return Token(word, False, word)


def until_contact(tokens: list[Token]) -> list[Token]:
    """*tokens* with "<direction> until it touches Y" as "next to Y on its <side> side"."""
    texts = [t.text for t in tokens]
    for i in range(1, len(texts)):
        if texts[i] not in _UNTIL or DIRECTION_WORDS.get(texts[i - 1]) not in _ARRIVES_ON:
            continue
        if texts[i - 3 : i - 1] in (["on", "the"], ["on", "your"], ["on", "my"], ["at", "the"]):
            continue  # "the block on the left until ...": a place, not the push's direction
        j = i + 1
        while j < len(texts) and texts[j] in _BETWEEN:
            j += 1
        contact = next((c for c in _CONTACT if tuple(texts[j : j + len(c)]) == c), None)
        if contact is None:
            continue
        np, end = parse_np(tokens, j + len(contact))
        if np is None:
            continue
        side = _ARRIVES_ON[DIRECTION_WORDS[texts[i - 1]]]
        said = [_tok(w) for w in ("next", "to")]
        after = [_tok(w) for w in ("on", "its", side, "side")]
        return [*tokens[: i - 1], *said, *tokens[j + len(contact) : end], *after, *until_contact(tokens[end:])]
    return tokens
