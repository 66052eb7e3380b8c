"""Phrases inside a clause: noun phrases ("one of the red blocks", "marker 3", "it") and
destinations ("into the blue box", "on top of it", "to where the blue cube was", "twice to
the right", "halfway to the red cube", "by colour", "each in a separate case").

Both readers take the clause's tokens and an index and give what they read and the index
after it; they never look at the Environment (see :mod:`references` for that).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from leracs.planning.symbolic import lexicon, spatial
from leracs.planning.symbolic.counts import count_at
from leracs.planning.symbolic.lexicon import (
    COLOUR_WORDS,
    COUNT_WORDS,
    EXCEPT_LEADS,
    KIND_ADJECTIVES,
    KIND_WORDS,
    RELATIVE_LEADS,
    Token,
    in_vocabulary,
)
from leracs.planning.symbolic.references import Mode, NounPhrase


class Dest(StrEnum):
    INSIDE = "inside"
    ON = "on"
    ON_TABLE = "on_table"
    AT_POSITION = "at_position"
    TOWARD = "toward"
    DIRECTIONS = "directions"
    TO_USER = "to_user"
    TABLE_PLACE = "table_place"
    BESIDE = "beside"
    UNCLEAR = "unclear"


@dataclass
class Destination:
    kind: Dest
    np: NounPhrase | None = None
    directions: list[str] = field(default_factory=list)
    fraction: float | None = None
    text: str = ""
    side: str | None = None  # BESIDE: forward, backward, left, right (robot base frame) or any
    cross: bool = False  # sorting into a case of another colour ("each in the case of the other colour")


_DETERMINERS: frozenset[str] = lexicon.word_set("phrases._DETERMINERS")
_SKIP_ADJECTIVES: frozenset[str] = lexicon.word_set("phrases._SKIP_ADJECTIVES")
_POSITION_ADJECTIVES: frozenset[str] = lexicon.word_set("phrases._POSITION_ADJECTIVES")
#: Shape words that make a generic head a cube ("the chunky red one", "the square ones").
_CUBE_SHAPES: frozenset[str] = lexicon.word_set("phrases.CUBE_SHAPES")
#: Adjectives for the one that is not in the middle ("the outer holder").
_OUTER_ADJECTIVES: frozenset[str] = lexicon.word_set("phrases._OUTER_ADJECTIVES")
#: Relative clauses that say the same ("the holder that is not in the middle").
_NOT_MIDDLE: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("phrases._NOT_MIDDLE")
_PRONOUNS: dict[str, str] = lexicon.word_map("phrases._PRONOUNS")


# ---- noun phrases ----------------------------------------------------------------------
def parse_np(tokens: list[Token], start: int) -> tuple[NounPhrase | None, int]:
    """A noun phrase starting at *start*, and the index after it (None when there is none),
    with what follows its head: a colour said in a relative clause ("the cube that isn't
    red", "the bar which is green") and the objects it leaves out ("except the red one")."""
    np, i = _parse_np(tokens, start)
    if np is None or np.pronoun is not None:
        return np, i
    texts = [t.text for t in tokens]
    k = next((i + len(lead) for lead in RELATIVE_LEADS if tuple(texts[i : i + len(lead)]) == lead), None)
    if k is not None:
        negated = texts[k : k + 1] == ["not"]
        colour = texts[k + negated] if k + negated < len(texts) else ""
        after = texts[k + negated + 1] if k + negated + 1 < len(texts) else ""
        counted = after == "one" and count_at(tokens, k + negated + 1)[0] is not None  # "... yellow one step forward"
        if colour in COLOUR_WORDS and (after not in KIND_WORDS or counted):
            (np.not_colours if negated else np.colours).append(COLOUR_WORDS[colour])
            np.text = " ".join([np.text, *(t.surface for t in tokens[i : k + negated + 1])])
            i = k + negated + 1
    if np.plural or np.quantifier is not None:
        i = exclusion(tokens, i, np)  # only a set, or any one of it, can leave something out
    return np, i


def exclusion(tokens: list[Token], i: int, np: NounPhrase) -> int:
    """Read "except (for) X", "but not X", "other than X", "apart from X" at *i* into
    ``np.excluded``; the index after it (*i* when there is none)."""
    texts = [t.text for t in tokens]
    lead = next((len(w) for w in EXCEPT_LEADS if tuple(texts[i : i + len(w)]) == w), 0)
    if not lead and texts[i : i + 1] == ["but"] and np.kind == "thing" and np.quantifier is not None:
        lead = 1  # "everything but the yellow rectangle", "anything but a cube"
    if not lead:
        return i
    other, j = parse_np(tokens, i + lead)
    if other is None or other.pronoun is not None:
        return i
    np.excluded.append(other)
    while texts[j : j + 1] in (["and"], ["or"], [","]) and (more := parse_np(tokens, j + 1))[0] is not None:
        extra, j = more
        assert extra is not None
        np.excluded.append(extra)  # "except the red one and the blue one"
    np.text = " ".join([np.text, *(t.surface for t in tokens[i:j])])
    return j


def _parse_np(tokens: list[Token], start: int) -> tuple[NounPhrase | None, int]:
    np = NounPhrase()
    i = start
    words: list[str] = []
    content = False
    rank: int | None = None  # "the second cube from the left"
    shape: str | None = None  # a kind adjective before a colour ("long yellow piece")
    n = len(tokens)
    while i < n:
        tok = tokens[i]
        w = tok.text
        nxt = tokens[i + 1].text if i + 1 < n else ""
        if w in _PRONOUNS and not content and np.quantifier is None:
            if w == "both" and nxt and (nxt in KIND_WORDS or nxt in COLOUR_WORDS or nxt in ("the", "of")):
                np.quantifier = Mode.ALL
                words.append(tok.surface)
                i += 1
                continue
            np.pronoun = _PRONOUNS[w]
            np.text = tok.surface
            return np, i + 1
        if w == "one" and nxt == "of":
            np.quantifier = Mode.ANY
            words += ["one", "of"]
            i += 2
            continue
        if w in ("everything", "all") and not content and nxt in ("", ",", "in", "into", "on", "onto", "to", "please",
                                                                 "except", "but", "apart", "excluding"):
            np.quantifier, np.kind, np.plural = Mode.ALL, "thing", True
            np.text = tok.surface
            return np, i + 1
        if (w == "something" or (w == "anything" and nxt in ("but", "except", "apart", "excluding"))) and not content:
            np.quantifier, np.kind = Mode.ANY, "thing"  # "something", "anything but a cube": any one (of the rest)
            np.text = tok.surface
            return np, i + 1
        if w == "at" and nxt == "least" and not content:
            i += 2  # "at least one block"
            continue
        if w in ("any", "either", "another", "a", "an", "some", "whichever", "whatever") and not content:
            np.quantifier = Mode.ANY
            np.other = np.other or w == "another"
            words.append(tok.surface)
            i += 2 if nxt == "of" else 1
            continue
        if w in ("all", "every", "each") and not content:
            np.quantifier = Mode.ALL
            words.append(tok.surface)
            i += 2 if nxt == "of" else 1
            continue
        if w in _DETERMINERS and not content:
            words.append(tok.surface)
            i += 1
            continue
        if w == "other" and nxt == "than":
            break  # "any cube other than the red one": an exception (see exclusion)
        if w == "other":
            np.other = True
            words.append(tok.surface)
            i += 1
            if not content and words[:1] == ["the"] and not (
                nxt in KIND_WORDS or nxt in COLOUR_WORDS or nxt in _SKIP_ADJECTIVES or nxt in KIND_ADJECTIVES
            ):
                np.kind, content = "thing", True  # "on top of the other": the other one
                break
            continue
        place = spatial.read_before(w, nxt, _noun_like) if not content else None
        if place is not None:
            np.places.append(place)  # "the leftmost cube", "the biggest block"
            words.append(tok.surface)
            i += 1
            continue
        if w in spatial.ORDINALS and not content and _noun_like(nxt):
            rank = spatial.ORDINALS[w]
            words.append(tok.surface)
            i += 1
            continue  # "the third object from the left"
        if w in COLOUR_WORDS and np.kind is not None and np.kind != "thing":
            break  # "a tower red block": a new noun phrase starts
        if w in COLOUR_WORDS:
            np.colours.append(COLOUR_WORDS[w])
            words.append(tok.surface)
            content = True
            i += 1
            if nxt in ("and", "or") and i + 1 < n and tokens[i + 1].text in COLOUR_WORDS:
                # "the red and blue block": both of them; "the red or blue block": either
                if np.quantifier is None:
                    np.quantifier = Mode.ALL if nxt == "and" else Mode.ANY
                i += 1
            continue
        third = tokens[i + 2].text if i + 2 < n else ""
        if w in KIND_ADJECTIVES and nxt in COLOUR_WORDS and third in KIND_WORDS and not content:
            shape = KIND_ADJECTIVES[w]  # "the long yellow piece": a rectangle; "the long yellow bar"
            words.append(tok.surface)
            i += 1
            continue
        cube_head = nxt in COLOUR_WORDS or nxt in _SKIP_ADJECTIVES or KIND_WORDS.get(nxt) in ("thing", "cube")
        if w in _CUBE_SHAPES and cube_head and np.kind is None:
            shape = "cube"  # "the short chunky red one", "the square ones", "the stubby blue block"
            words.append(tok.surface)
            i += 1
            continue
        if w in KIND_ADJECTIVES and nxt in KIND_WORDS:
            np.kind = KIND_ADJECTIVES[w]
            words += [tok.surface, tokens[i + 1].surface]
            np.plural = tokens[i + 1].plural
            content = True
            i += 2
            continue
        if w in _OUTER_ADJECTIVES and (nxt in KIND_WORDS or nxt in _SKIP_ADJECTIVES) and nxt not in ("one",):
            np.adjectives.add("outer")  # "the outer holder"
            words.append(tok.surface)
            i += 1
            continue
        if w in _POSITION_ADJECTIVES and (nxt in KIND_WORDS or nxt in _SKIP_ADJECTIVES):
            np.adjectives.add("middle")
            words.append(tok.surface)
            i += 1
            continue
        if w in _POSITION_ADJECTIVES and not content and nxt not in KIND_WORDS and nxt not in _SKIP_ADJECTIVES:
            np.adjectives.add("middle")  # "the fuse in the middle": the one in the middle
            words.append(tok.surface)
            content = True
            i += 1
            break
        if w == "one" and not words and nxt != "of":
            if nxt in KIND_WORDS or nxt in COLOUR_WORDS or nxt in _SKIP_ADJECTIVES or nxt in KIND_ADJECTIVES:
                np.quantifier = Mode.ANY  # "one block"
                words.append(tok.surface)
                i += 1
                continue
            np.pronoun = "one"  # "hand me one"
            np.text = tok.surface
            return np, i + 1
        if w in KIND_WORDS and tok.surface.endswith("ed") and content:
            break  # "the cubes stacked": a participle, not "the cube stack"
        if w in KIND_WORDS:
            if w == "one" and (content or np.quantifier is not None or words):
                np.kind = np.kind or shape or "thing"
                np.plural = np.plural or tok.plural
            elif w != "one":
                np.kind = shape if shape and KIND_WORDS[w] == "thing" else KIND_WORDS[w]
                np.plural = tok.plural
            else:
                break
            words.append(tok.surface)
            content = True
            i += 1
            continue
        if tok.marker is not None:
            np.marker = tok.marker
            words.append(f"marker {tok.marker}")
            content = True
            i += 1
            if nxt in COUNT_WORDS or nxt.isdigit():
                break  # "push marker 4 two times forward": a count after the id
            continue
        if w in _SKIP_ADJECTIVES and not (content and np.kind is not None) and (
            words or nxt in KIND_WORDS or nxt in COLOUR_WORDS
        ):
            words.append(tok.surface)
            i += 1
            continue
        unknown_modifier = words and not content and w.isalpha() and not in_vocabulary(w)
        if unknown_modifier and (nxt in KIND_WORDS or nxt in COLOUR_WORDS):
            np.unknown.append(tok.surface)  # "the crimson cube": a word that may matter
            words.append(tok.surface)
            i += 1
            continue
        break
    if not content:
        return None, start
    np.bare = not words or (words[0] not in _DETERMINERS and np.quantifier is None and not np.other)
    if np.kind == "fuse_holder" and [t.text for t in tokens[i:i + 3]] in (
        ["in", "the", "middle"], ["in", "the", "centre"], ["in", "the", "center"]
    ):
        np.adjectives.add("middle")  # "the holder in the middle"
        words += ["in", "the", "middle"]
        i += 3
    elif np.kind is not None and not np.colours and np.marker is None:
        after = [t.text for t in tokens[i:i + 7]]
        for clause in _NOT_MIDDLE:
            if after[: len(clause)] == list(clause):
                np.adjectives.add("outer")  # "the holder that is not in the middle"
                words += list(clause)
                i += len(clause)
                break
    if np.kind is not None:
        places, j = spatial.read_after(tokens, start, i, parse_np, rank)
        while places:  # "the box at the back on the right": each qualifier in turn
            np.places += places
            words += [t.surface for t in tokens[i:j]]
            i = j
            places, j = spatial.read_after(tokens, start, i, parse_np)
    np.text = " ".join(words)
    return np, i


def _noun_like(word: str) -> bool:
    return word in KIND_WORDS or word in COLOUR_WORDS or word in _SKIP_ADJECTIVES or word in KIND_ADJECTIVES


def find_np(tokens: list[Token], start: int, stop: int | None = None) -> tuple[NounPhrase | None, int]:
    """The first noun phrase at or after *start* (skipping other words), and the index after it."""
    end = len(tokens) if stop is None else stop
    for i in range(start, end):
        np, j = parse_np(tokens, i)
        if np is not None:
            return np, j
    return None, start


_AFFIRMATIONS: frozenset[str] = lexicon.word_set("phrases.AFFIRMATIONS")


def restated_np(tokens: list[Token], start: int) -> tuple[NounPhrase | None, int]:
    """A noun phrase at *start*, and the one right after it when it says the same again
    ("the red case the red one", "the middle one the middle holder"): the one that names a kind."""
    np, end = parse_np(tokens, start)
    skip = end + (end < len(tokens) and tokens[end].text in _AFFIRMATIONS)  # "the blue case yeah the blue case"
    again, after = parse_np(tokens, skip) if np is not None and skip < len(tokens) else (None, end)
    if np is None or again is None or np.pronoun is not None or again.pronoun is not None:
        return np, end
    vague = {None, "thing"}
    same_kind = np.kind == again.kind or np.kind in vague or again.kind in vague
    if not same_kind or set(np.colours) != set(again.colours) or (np.places and again.places != np.places):
        return np, end
    if np.adjectives and again.adjectives and np.adjectives != again.adjectives:
        return np, end
    return (again if np.kind in vague else np), after
