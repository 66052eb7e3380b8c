"""Joining the parts a sentence was split into at "and" and commas: a phrase said first for
the "it" after it ("the blue one, give it to me"), a list of subjects ("the yellow rectangle
and the red block need to ..."), an object and where it goes with no verb ("red block, blue
case"), a push said after its clause ("..., 10 cm")."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.counts import push_modifier
from leracs.planning.symbolic.destinations import shares_out
from leracs.planning.symbolic.lexicon import Token
from leracs.planning.symbolic.phrases import parse_np
from leracs.planning.symbolic.references import NounPhrase
from leracs.planning.symbolic.requests import restate

CONTAINER_KINDS: frozenset[str] = lexicon.word_set("language._CONTAINER_KINDS")


def np_end(part: list[Token]) -> int:
    return parse_np(part, 0)[1]


def has_verb(part: list[Token]) -> bool:
    from leracs.planning.symbolic.requests import _is_verb

    return any(_is_verb(part, i) for i in range(len(part))) or any(
        t.text in ("should", "must", "need", "needs", "belong", "go", "end") for t in part
    )


def bare_np(part: list[Token]) -> NounPhrase | None:
    np, end = parse_np(part, 0)
    if np is None or np.pronoun is not None or end < len(part):
        return None
    return np


def join_parts(parts: list[list[Token]], joined: frozenset[int] = frozenset()) -> list[list[Token]]:
    """Join what the split at "and" / "," cut apart (*joined*: ids of the tokens right after an
    "and" or "then"): a phrase said first for the "it" after it, a list of subjects ("the yellow
    rectangle and the red block need to ..."), and "red block, blue case" (an object and
    where it goes, with no verb)."""
    out: list[list[Token]] = []
    k = 0
    while k < len(parts):
        part = parts[k]
        nxt = parts[k + 1] if k + 1 < len(parts) else None
        if nxt is not None and _wish_subjects(part, nxt):
            parts[k + 1] = [*part, Token("and", False, "and"), *nxt]  # "I'd like X and Y to end up in Z"
            k += 1
            continue
        if out and (push_modifier(part) or shares_out(part)):
            out[-1] = [*out[-1], *part]  # "push the fuse back, 10 cm"
            k += 1
            continue
        apart = nxt is not None and id(nxt[0]) not in joined  # "the blue one, give it", not "... and put it"
        topical = _topic(part, nxt) if nxt is not None and apart else None
        if topical is None and nxt is not None and apart and not out:
            topical = _topic(nxt, part)  # "open it, the middle one"
        if topical is not None:
            out.append(topical)  # "the blue one, give it to me": the phrase stands for "it"
            k += 2
            continue
        first = bare_np(part)
        if first is not None and nxt is not None and [t.text for t in nxt] in (["me"], ["to", "me"], ["for", "me"]):
            out.append([Token("give", False, "give"), Token("me", False, "me"), *part])  # "block, me"
            k += 2
            continue
        if first is not None and nxt is not None:
            second = bare_np(nxt)
            if second is not None and second.kind in CONTAINER_KINDS and first.kind not in CONTAINER_KINDS:
                out.append([*part, Token("into", False, "into"), *nxt])
                k += 2
                continue
            np_next, _ = parse_np(nxt, 0)
            if np_next is not None and np_next.pronoun is None and restate(nxt) is not nxt:
                parts[k + 1] = [*part, Token("and", False, "and"), *nxt]
                k += 1
                continue
        out.append(part)
        k += 1
    return out


def _topic(topic: list[Token], clause: list[Token]) -> list[Token] | None:
    """*clause* with its first "it" / "them" / "there" replaced by *topic*, a noun phrase with
    no verb said beside it ("the cube in front of the blue case, put it in the red case"),
    or None when *topic* is no such phrase or *clause* has no such word."""
    np, _ = parse_np(topic, 0)
    if np is None or np.pronoun is not None or has_verb(topic) or not has_verb(clause):
        return None
    if parse_np(clause, 0)[0] is not None:
        return None  # "the red cube, the blue cube ..."
    placed, end = parse_np([Token("give", False, "give"), *topic], 1)  # read as an object: "the cube behind it"
    by_place = placed is not None and bool(placed.places) and end == len(topic) + 1
    if restate(topic) is not topic and not by_place:
        return None  # "the red cube into the red case, then give it to me": a step of its own
    out: list[Token] = []
    found = False
    for i, tok in enumerate(clause):
        before = clause[i - 1].text if i else ""
        said = tok.text == ("them" if np.plural else "it") or (tok.text == "there" and before in ("in", "into"))
        out += topic if said else [tok]
        found = found or said
    return out if found else None


_WISH_WORDS: frozenset[str] = lexicon.word_set("language._WISH_WORDS")


def _wish_subjects(part: list[Token], nxt: list[Token]) -> bool:
    """ "I'd like the yellow bar" + "the green bar to end up in the red case": one wish, two subjects."""
    if not _WISH_WORDS & {t.text for t in part[:4]}:
        return False
    last = next(
        (i for i in range(len(part)) if parse_np(part, i)[0] is not None and parse_np(part, i)[1] == len(part)), None
    )
    np, end = parse_np(nxt, 0)
    return (
        last is not None
        and np is not None
        and np.pronoun is None
        and [t.text for t in nxt[end : end + 1]] == ["to"]
        and end + 1 < len(nxt)
        and nxt[end + 1].text not in ("me",)
        and parse_np(nxt, end + 1)[0] is None
    )


_MODALS: frozenset[str] = lexicon.WORDS["requests._MODALS"]


def fronted_object(part: list[Token]) -> list[Token]:
    """ "the red cube you must put in the box" -> "put the red cube in the box": an object said
    before "you" and the verb (as a German or Dutch speaker may), put after the verb."""
    np, end = parse_np(part, 0)
    if np is None or np.pronoun is not None or end >= len(part) or part[end].text != "you":
        return part
    k = end + 1
    while k < len(part) and (part[k].text in _MODALS or part[k].text in ("have", "to")):
        k += 1
    if k >= len(part) or part[k].text not in lexicon.VERBS:
        return part
    after = k + 1 + (k + 1 < len(part) and part[k + 1].text == "me")  # "you give me"
    return [*part[k:after], *part[:end], *part[after:]]
