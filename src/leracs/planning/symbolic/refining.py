"""An aside that says again, by place, which object was meant: "Put the second cube, the
one on the right, in the first case, the one on the left" -> "put the cube on the right
in the case on the left". The place replaces an ordinal without a direction ("second"),
which alone cannot be ranked."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import Token
from leracs.planning.symbolic.phrases import parse_np

_ORDINALS = frozenset(lexicon.number_map("spatial.ORDINALS"))


def place_said_again(last: list[Token], aside: list[Token]) -> list[Token] | None:
    """*last* with its final noun phrase given the place of *aside* ("the one on the
    right"), or None when *aside* is not such a part or *last* does not end in a noun phrase."""
    if [t.text for t in aside[:2]] not in (["the", "one"], ["the", "ones"]):
        return None
    said, end = parse_np(aside, 0)
    if said is None or not said.places or end != len(aside) or said.colours:
        return None
    for start in range(len(last)):
        np, np_end = parse_np(last, start)
        if np is not None and np.pronoun is None and np_end == len(last) and np.kind not in (None, "thing"):
            kept = [t for t in last[start:] if t.text not in _ORDINALS]
            return [*last[:start], *kept, *aside[2:]]
    return None
