"""An aside that says again which object was meant, by place or colour: "Put the second
cube, the one on the right, in the first case, the one on the left" -> "put the cube on
the right in the case on the left"; "Give me a cube, the blue one" -> "give me the blue
cube". The place replaces an ordinal without a direction ("second"), which alone cannot
be ranked; a colour that differs from one said before is left alone (and asked about)."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import COLOUR_WORDS, KIND_WORDS, Token
from leracs.planning.symbolic.phrases import parse_np

_ORDINALS = frozenset(lexicon.number_map("spatial.ORDINALS"))
#: Words of the noun phrase that the aside makes definite ("a cube, the blue one": the cube).
_INDEFINITE: frozenset[str] = lexicon.word_set("refining.INDEFINITE")
#: Hedges after the aside that change nothing ("the blue one I guess").
_TAILS = lexicon.phrase_tuple("refining.TAILS")


def place_said_again(last: list[Token], aside: list[Token]) -> list[Token] | None:
    """*last* with its final noun phrase given the place or colour of *aside* ("the one on
    the right", "the blue one"), or None when *aside* is not such a part or *last* does
    not end in a noun phrase of a kind."""
    texts = [t.text for t in aside]
    for tail in _TAILS:
        if len(texts) > len(tail) and tuple(texts[-len(tail) :]) == tail:
            aside, texts = aside[: -len(tail)], texts[: -len(tail)]
    one = next((k for k, w in enumerate(texts) if w == "one" or w in KIND_WORDS), None)  # "the case on the left"
    if texts[:1] != ["the"] or one is None or not all(w in COLOUR_WORDS for w in texts[1:one]):
        return None
    said, end = parse_np(aside, 0)
    colours = aside[1:one]
    if said is None or end != len(aside) or not (said.places or colours):
        return None
    for start in range(len(last)):
        np, np_end = parse_np(last, start)
        if np is None or np.pronoun is not None or np_end != len(last) or np.kind in (None, "thing"):
            continue
        if colours and np.colours and set(np.colours) != set(said.colours):
            return None  # "the red cube, the blue one": which? (asked later)
        if texts[one] != "one" and KIND_WORDS[texts[one]] != np.kind:
            return None  # "the red cube, the case on the left": another object
        kept = [t for t in last[start:] if t.text not in _ORDINALS and t.text not in _INDEFINITE]
        head = next((k for k, t in enumerate(kept) if t.text in KIND_WORDS), len(kept))
        named = [] if np.colours else colours
        the = [] if kept[:1] and kept[0].text == "the" else [Token("the", False, "the")]
        return [*last[:start], *the, *kept[:head], *named, *kept[head:], *aside[one + 1 :]]
    return None
