"""Phrases inside a clause: noun phrases ("one of the red blocks", "marker 3", "it") and
destinations ("into the blue box", "on top of it", "to where the blue cube was", "twice to
the right", "halfway to the red cube", "by colour", "each in a separate case").

Both readers take the clause's tokens and an index and give what they read and the index
after it; they never look at the Environment (see :mod:`references` for that).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from leracs.planning.symbolic.lexicon import (
    COLOUR_WORDS,
    KIND_ADJECTIVES,
    KIND_WORDS,
    Token,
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


_DETERMINERS = {"the", "this", "that", "these", "those", "my", "your", "our", "its", "their"}
_SKIP_ADJECTIVES = {
    "dummy", "entire", "whole", "small", "big", "little", "large", "same", "empty", "wooden",
    "plastic", "aruco", "coloured", "colored", "square", "cubic", "single", "fuse", "exact",
    "two", "2", "remaining", "last", "second", "first", "own", "current", "original",
    "light", "dark", "bright", "pale", "deep", "tiny", "short", "cute", "wee", "lil", "bigger",
    "smaller", "toy", "colourful", "colorful", "painted", "shiny", "nice", "lone", "only", "spare", "black",
}
_POSITION_ADJECTIVES = {"middle", "center", "centre", "central"}
#: Adjectives for the one that is not in the middle ("the outer holder").
_OUTER_ADJECTIVES = {"outer", "outermost", "outside", "edge", "end"}
#: Relative clauses that say the same ("the holder that is not in the middle").
_NOT_MIDDLE = tuple(
    (*lead, "not", *place)
    for lead in (("that", "is"), ("which", "is"), ("is",), ())
    for place in (("in", "the", "middle"), ("the", "middle", "one"), ("in", "the", "centre"), ("in", "the", "center"))
)
_PRONOUNS = {"it": "it", "itself": "it", "them": "them", "they": "them", "both": "them"}


# ---- noun phrases ----------------------------------------------------------------------
def parse_np(tokens: list[Token], start: int) -> tuple[NounPhrase | None, int]:
    """A noun phrase starting at *start*, and the index after it (None when there is none)."""
    np = NounPhrase()
    i = start
    words: list[str] = []
    content = False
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
        if w in ("everything", "all") and not content and nxt in ("", ",", "in", "into", "on", "onto", "to", "please"):
            np.quantifier, np.kind, np.plural = Mode.ALL, "thing", True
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
                np.kind = np.kind or "thing"
            elif w != "one":
                np.kind = KIND_WORDS[w]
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
            continue
        if w in _SKIP_ADJECTIVES and not (content and np.kind is not None) and (
            words or nxt in KIND_WORDS or nxt in COLOUR_WORDS
        ):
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
    np.text = " ".join(words)
    return np, i


def find_np(tokens: list[Token], start: int, stop: int | None = None) -> tuple[NounPhrase | None, int]:
    """The first noun phrase at or after *start* (skipping other words), and the index after it."""
    end = len(tokens) if stop is None else stop
    for i in range(start, end):
        np, j = parse_np(tokens, i)
        if np is not None:
            return np, j
    return None, start
