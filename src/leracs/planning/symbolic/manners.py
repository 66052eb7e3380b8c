"""Requests whose last words change what is asked, or nothing: "push X so it is touching Y"
(next to Y), "just hold it for me" (holding only, not handing over), times that change
nothing ("at the earliest", "for a while", "when you're done"), and reasons before ", so"."""

from __future__ import annotations

from collections.abc import Callable

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import VERBS, Token


def touching(tokens: list[Token]) -> list[Token]:
    """ "push X so it is touching Y" / "until it touches Y" as "push X next to Y"."""
    texts = [t.text for t in tokens]
    for k in range(1, len(texts) - 2):
        j = k + 1 + (texts[k + 1 : k + 2] == ["that"])
        j += texts[j : j + 1] in (["it"], ["they"])
        j += texts[j : j + 1] in (["is"], ["are"])
        if texts[k] in ("so", "until") and texts[j : j + 1] in (["touching"], ["touches"], ["touch"]):
            return [*tokens[:k], Token("next", False, "next"), Token("to", False, "to"), *tokens[j + 1 :]]
    return tokens


#: Words before "hold" that limit the request to holding ("just hold it for me").
_ONLY_HOLD: frozenset[str] = lexicon.word_set("manners.ONLY_HOLD")


def only_holding(tokens: list[Token]) -> list[Token]:
    """ "just hold it for me": holding only, so without the "for me" that hands it over."""
    texts = [t.text for t in tokens]
    for k in range(len(texts) - 1):
        if texts[k] in _ONLY_HOLD and texts[k + 1] == "hold":
            for j in range(k + 2, min(len(texts) - 1, k + 8)):
                if texts[j] in ("and", ",", "then"):
                    break
                if texts[j : j + 2] in (["for", "me"], ["for", "us"]):
                    return [*tokens[:j], *tokens[j + 2 :]]
    return tokens


#: Times said with a request that change nothing about it ("at the earliest").
_TIMES: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("manners.TIMES")


def without_times(tokens: list[Token]) -> list[Token]:
    """*tokens* without the times of :data:`_TIMES` after the first word ("place it ... at the
    earliest"); one that starts the sentence ("When you're done, ...") is read elsewhere."""
    texts = [t.text for t in tokens]
    for k in range(1, len(texts)):
        for time in _TIMES:
            if tuple(texts[k : k + len(time)]) == time:
                return without_times([*tokens[:k], *tokens[k + len(time) :]])
    return tokens


def reasons_as_remarks(tokens: list[Token], asks: Callable[[list[Token]], bool]) -> list[Token]:
    """ "the red case is for rejects, and the red cube failed inspection, so the red cube goes
    there": the parts before ", so" give reasons (remarks, read as "because ..."; their
    objects stay for "there" and "it") when the part after it asks for something (*asks*)."""
    texts = [t.text for t in tokens]
    k = next((k for k in range(2, len(texts) - 1) if texts[k - 1] == "," and texts[k] == "so"), None)
    if k is None or texts[k + 1] in ("that", "it", "they") or texts[0] in VERBS or not asks(tokens[k + 1 :]):
        return tokens
    because = Token("because", False, "because")
    out = [because]
    for token in tokens[: k - 1]:
        out.append(token)
        if token.text in (",", "and"):
            out.append(because)
    return [*out, Token(",", False, ","), *tokens[k + 1 :]]
