"""Corrections of the clause before: "no, the red case", "..., I mean the yellow bar",
"in the blue no wait the red case the red one", "..., or the red one", "..., not the red one"."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.clauses import Clause, ClauseKind, classify
from leracs.planning.symbolic.destinations import parse_destination
from leracs.planning.symbolic.lexicon import CORRECTION_WORDS, Token
from leracs.planning.symbolic.phrases import Destination, parse_np, restated_np
from leracs.planning.symbolic.references import NounPhrase

_CONTAINER_KINDS: frozenset[str] = lexicon.word_set("language._CONTAINER_KINDS")
#: Parts that take back the action just before ("no, skip that one").
_RETRACTIONS = frozenset(lexicon.phrase_tuple("corrections.RETRACTIONS"))
#: Words that open a retraction when an action follows them ("no wait put it in the blue case").
_RETRACTING: frozenset[str] = lexicon.word_set("corrections.RETRACTING")


def correction(clause: Clause, tokens: list[Token]) -> tuple[Destination | None, NounPhrase | None] | None:
    """What a correction clause puts right: a new destination or a new object (None: not one)."""
    if len(tokens) > 1 and tokens[0].text in ("or", "but", "and") and tokens[1].text in CORRECTION_WORDS:
        tokens = tokens[1:]  # "..., or actually the red one"
    i = 0
    while i < len(tokens) and tokens[i].text in CORRECTION_WORDS:
        i += 1
    if tokens[:1] and tokens[0].text == "not" and i == 1:
        return None  # "..., not the red one": rules an object out, names no new one
    if i == 0 or clause.kind not in (ClauseKind.FILLER, ClauseKind.CONJUNCT, ClauseKind.ELLIPSIS, ClauseKind.UNKNOWN):
        return None
    rest = tokens[i:]
    if not rest:
        return (None, None)
    dest, _, _, _ = parse_destination(rest, 0)
    if dest is not None and dest.np is not None and rest[0].text in ("in", "into", "on", "onto", "inside", "to"):
        return (dest, None)
    np, end = restated_np(rest, 0)
    vague = np is not None and np.kind in (None, "thing") and not (np.colours or np.places or np.adjectives)
    vague = vague and np is not None and np.marker is None and not np.other  # not "the middle one"
    if np is not None and np.pronoun is None and end >= len(rest) - 2 and not vague:
        return (None, np)  # not "that's all": it names nothing new
    return None


def takes_back(words: list[Token]) -> bool:
    """Whether *words* only take back the action before ("skip that one", "forget it")."""
    return tuple(t.text for t in words) in _RETRACTIONS


def retracting_action(clause: Clause, words: list[Token]) -> Clause | None:
    """The action after a correction marker in one clause ("no wait put it in the blue
    case"): it replaces the action before (None when *clause* is not one)."""
    if clause.kind != ClauseKind.FILLER or not words or words[0].text not in _RETRACTING:
        return None
    i = 0
    while i < len(words) and words[i].text in CORRECTION_WORDS | _RETRACTING:
        i += 1
    rest = words[i:]
    action = classify(rest, " ".join(t.surface for t in rest)) if rest else None
    return action if action is not None and action.kind == ClauseKind.ACTION else None


def alternative(words: list[Token]) -> bool:
    """ "..., or the red one" after an action: another object offered instead (a choice
    or a correction; which, the words alone do not say)."""
    if not words or words[0].text != "or":
        return False
    np, end = parse_np(words, 1)
    return np is not None and np.pronoun is None and end == len(words)


def excludes_from(last: Clause, words: list[Token]) -> bool:
    """ "(but) not the blue one" after an action on any one or all of a kind: the object
    of *last* leaves that one out (True when it was read so)."""
    said = [t.text for t in words[:2]]
    lead = 2 if said == ["but", "not"] else 1 if said[:1] == ["not"] else 0
    if said[:1] in (["anything"], ["everything"]) and said[1:] in (["but"], ["except"]):
        lead = 2  # "put something in the blue case, anything but a cube"
    if not lead or not last.objects:
        return False
    target = last.objects[-1]
    if target.pronoun is not None or not (target.plural or target.quantifier is not None or target.bare):
        return False
    np, end = parse_np(words, lead)
    if np is None or np.pronoun is not None or end != len(words):
        return False
    target.excluded.append(np)
    return True


def correct(last: Clause, dest: Destination | None, np: NounPhrase | None) -> None:
    last.corrected = True
    if dest is not None:
        last.destination = dest
        return
    if np is None:
        return
    dest_np = last.destination.np if last.destination is not None else None
    if dest_np is not None and (
        np.kind in _CONTAINER_KINDS
        or (np.kind in (None, "thing") and dest_np.kind in _CONTAINER_KINDS)
        or (np.kind == dest_np.kind and np.kind not in (None, "thing"))  # the last noun of that kind
    ):
        assert last.destination is not None
        if np.kind in (None, "thing"):
            np.kind = dest_np.kind
        last.destination = Destination(last.destination.kind, np)
    elif last.objects:
        if np.kind in (None, "thing"):
            np.kind = last.objects[-1].kind
        last.objects[-1] = np


def names_again(part: list[Token]) -> bool:
    """Whether *part* is a correction marker and then one object said once or twice ("no
    sorry the middle one the middle holder"): a correction, not an object and its place."""
    i = 0
    while i < len(part) and part[i].text in CORRECTION_WORDS:
        i += 1
    np, end = restated_np(part, i) if i else (None, 0)
    return np is not None and end == len(part)
