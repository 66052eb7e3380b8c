"""Destinations after the object of a clause: "into the blue box", "on top of it", "to where
the blue cube was", "to the yellow rectangle's spot", "twice to the right", "halfway to the
red cube", "next to it", "by colour", "each in a separate case".

The readers take the clause's tokens and an index and give what they read and the index
after it; they never look at the Environment.
"""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.counts import count_at, directions_at, fraction_at
from leracs.planning.symbolic.lexicon import (
    DIRECTION_WORDS,
    EXCEPT_LEADS,
    KIND_WORDS,
    NEGATIONS,
    TABLE_PLACES,
    WORDS,
    Token,
)
from leracs.planning.symbolic.phrases import Dest, Destination, find_np, parse_np
from leracs.planning.symbolic.references import Mode, NounPhrase
from leracs.planning.symbolic.spatial import side_length

# ---- destinations ----------------------------------------------------------------------
PLACE_NOUNS: frozenset[str] = lexicon.word_set("destinations.PLACE_NOUNS")


def _colour_phrase(tokens: list[Token], i: int) -> int:
    """Index after "of its own colour" / "of the same colour" / "with the same colour" at *i*, or *i*."""
    j = i
    words = [t.text for t in tokens[i : i + 6]]
    if not words or words[0] not in ("of", "with", "that", "which", "in"):
        return i
    for k, w in enumerate(words):
        if w in ("colour", "color", "colours", "colors", "match", "matches"):
            return j + k + 1
    return i


_SIDE_WORDS: dict[str, str] = lexicon.word_map("destinations._SIDE_WORDS")


def beside_at(tokens: list[Token], i: int) -> tuple[Destination | None, int]:
    """A place next to an object at *i* ("next to the blue cube", "in front of it", "behind
    the red case", "to the left of the blue cube"), and the index after it."""
    texts = [t.text for t in tokens]
    n = len(texts)

    def at(k: int) -> str:
        return texts[k] if 0 <= k < n else ""

    side: str | None = None
    j: int | None = None
    w = at(i)
    if w in ("next", "close") and at(i + 1) == "to":
        j = i + 2
    elif w in WORDS["destinations._NEAR_WORDS"]:
        j = i + 1
    elif w == "behind":
        side, j = "backward", i + 1
    elif w == "in" and at(i + 1) in ("front", "back") and at(i + 2) == "of":
        side, j = _SIDE_WORDS[at(i + 1)], i + 3
    elif w in _SIDE_WORDS and at(i + 1) == "of" and w in ("left", "right"):
        side, j = w, i + 2
    elif w in ("to", "on", "at") and at(i + 1) == "the" and at(i + 2) in _SIDE_WORDS:
        k = i + 3 + (at(i + 3) in ("side", "hand"))
        if at(k) == "of":
            side, j = _SIDE_WORDS[at(i + 2)], k + 1
    if j is None:
        return None, i
    np, k = parse_np(tokens, j)
    if np is None or np.kind == "table":
        return None, i
    if side is None:
        side, k = _side_after(texts, k)
    return Destination(Dest.BESIDE, np, side=side, text=" ".join(texts[i:k])), k


def _side_after(texts: list[str], k: int) -> tuple[str | None, int]:
    """The side said after a place next to an object ("next to 0, right side", "next to the
    blue cube, on its left side"), and the index after it."""
    j = k + (texts[k : k + 1] == [","])
    length = side_length(texts[j : j + 6])
    if not length:
        return None, k
    said = texts[j + length - 1]
    return _SIDE_WORDS[texts[j + length - 2] if said == "side" else said], j + length


def _later_destination(tokens: list[Token], i: int) -> bool:
    """Whether a container or support phrase ("into the cases", "on top of it") comes at or after *i*."""
    texts = [t.text for t in tokens[i:]]
    return any(w in ("in", "into", "inside", "onto") or texts[k:k + 2] == ["on", "top"] for k, w in enumerate(texts))


#: Words that may end a clause after "in" with no object ("put the fuse in there, thanks").
_AFTER_BARE_IN = WORDS["framing._FRAGMENT_WORDS"] - {"here", "me"}


#: People the robot hands things to ("hand the fuse to the technician"): the user.
_PEOPLE: frozenset[str] = WORDS["destinations.PEOPLE"]


def _ends_clause(tokens: list[Token], j: int) -> bool:
    """Whether nothing but "there", "please" or "thanks" follows *j*."""
    return all(t.text in _AFTER_BARE_IN for t in tokens[j:])


def parse_destination(tokens: list[Token], start: int) -> tuple[Destination | None, bool, bool, int]:
    """The destination after the object: (destination, sort by colour, separate, index)."""
    sort = separate = reverse = False
    i = start
    n = len(tokens)
    dest: Destination | None = None
    while i < n:
        w = tokens[i].text
        nxt = tokens[i + 1].text if i + 1 < n else ""
        nxt2 = tokens[i + 2].text if i + 2 < n else ""
        if w in WORDS["destinations._STOP_WORDS"] or any(
            tuple(t.text for t in tokens[i : i + len(lead)]) == lead for lead in EXCEPT_LEADS
        ):
            break
        if (w == "to" and nxt in ("form", "make", "build", "create", "get")) or (w == "in" and nxt == "order"):
            break
        colour_next = nxt2 in ("colour", "color", "colours", "colors")
        if w == "by" and (nxt in ("colour", "color") or (nxt in ("their", "its", "the") and colour_next)):
            # "by colour", "by their colour"; not "by the blue case"
            sort = True
            i += 2 if nxt in ("colour", "color") else 3
            continue
        if w in ("wrong", "opposite", "reverse", "reversed") and nxt in ("way", "colour", "color", "order", "") and (
            sort or any(t.text in ("sort", "colour", "color") for t in tokens[:i])
        ):
            sort = reverse = True  # "sort them the wrong way round"
            i += 1
            continue
        if w in ("according", "based", "depending") and any(t.text in ("colour", "color") for t in tokens[i : i + 5]):
            sort = True
            i += 4
            continue
        if (
            w in WORDS["destinations._SORT_WORDS"]
            and (nxt in KIND_WORDS or nxt in ("colour", "color"))
            and count_at(tokens, i + 1)[0] is None  # not "push it right one time"
            and (i == 0 or tokens[i - 1].text not in ("back", "front", "far"))  # "the back right case": a place
        ):
            sort = True
            i += 1
            continue
        if w in ("separate", "different", "separately") or (w == "each" and nxt in ("in", "into", "a")):
            separate = True
            i += 1
            continue
        part, after_part = fraction_at(tokens, i)
        if part is not None and dest is not None and dest.kind is Dest.TOWARD and dest.fraction is None:
            dest.fraction = part  # "towards the yellow rectangle, only half the distance"
            i = after_part
            continue
        if dest is not None:
            after = _colour_phrase(tokens, i)
            if after != i:
                sort = True
                if (WORDS["destinations._CROSS_WORDS"] | {"not", "different"}) & {t.text for t in tokens[i:after]}:
                    dest.cross = True
                i = after
                continue
            i += 1
            continue
        if w in ("to", "into", "at", "onto", "in", "toward", "towards"):
            owner, k = parse_np(tokens, i + 1)
            if owner is not None and owner.pronoun is None and k < n and tokens[k].text in PLACE_NOUNS:
                owner.plural = False  # "the yellow rectangles spot": the rectangle's spot
                dest = Destination(Dest.AT_POSITION, owner, text="to the position of")
                i = k + 1
                continue
        shared = w != "between" or bool(WORDS["destinations._SHARE_VERBS"] & {t.text for t in tokens[:i]})
        if w in ("over", "across", "among", "amongst", "between") and dest is None and shared:
            np, k = parse_np(tokens, i + 1)
            if np is not None and np.kind in ("case", "fuse_holder") and (np.plural or np.quantifier is not None):
                np.quantifier = Mode.ALL  # "distribute the cubes over the two cases"
                separate = True
                dest = Destination(Dest.INSIDE, np)
                i = k
                continue
        if w == "where" and nxt in ("it", "they") and nxt2 in ("belong", "belongs", "go", "goes", "should"):
            i += 3  # "put it where it belongs, in the blue case": the place comes next
            continue
        if w == "per" and dest is None:
            np, k = parse_np(tokens, i + 1)
            if np is not None:
                np.quantifier = Mode.ALL
                separate = True
                dest = Destination(Dest.INSIDE, np)
                i = k
                continue
        ahead = [t.text for t in tokens[i + 1 : i + 4]]
        if w == "in" and "of" in ahead and ahead[: ahead.index("of")] in (["direction"], ["the", "direction"]):
            w, i = "towards", i + ahead.index("of") + 1  # "in (the) direction of the right holder"
            nxt = tokens[i + 1].text if i + 1 < n else ""
        beside, after = beside_at(tokens, i)
        if beside is not None:
            dest, i = beside, after
            continue
        if w in ("in", "into", "inside", "within") or (w == "to" and nxt in WORDS["destinations._CONTAINER_START"]):
            if nxt == "place" and nxt2 == "of":
                np, j = find_np(tokens, i + 3)
                dest = Destination(Dest.AT_POSITION, np, text="in place of")
                i = j
                continue
            if nxt in ("the", "its") and nxt2 in PLACE_NOUNS and i + 3 < n and tokens[i + 3].text == "of":
                np, j = find_np(tokens, i + 4)  # "into the place of the yellow rectangle"
                dest = Destination(Dest.AT_POSITION, np, text="in place of")
                i = j
                continue
            if nxt == "front" or nxt == "between":
                dest = Destination(Dest.TABLE_PLACE, text=" ".join(t.text for t in tokens[i:]))
                break
            j = i + 1
            cross = False
            while j < n and (
                (
                    tokens[j].text in WORDS["destinations._CROSS_WORDS"]
                    and j + 1 < n
                    and tokens[j + 1].text in WORDS["destinations._COLOUR_NOUNS"]
                )
                or (tokens[j].text == "the" and j + 1 < n and tokens[j + 1].text in WORDS["destinations._CROSS_WORDS"])
                or tokens[j].text
                in (
                    "of",
                    "each",
                    "separate",
                    "different",
                    "its",
                    "their",
                    "own",
                    "colour",
                    "color",
                    "coloured",
                    "colored",
                    "matching",
                    "corresponding",
                    "respective",
                    "same",
                )
                or (tokens[j].text in ("a", "an") and j + 1 < n and tokens[j + 1].text in ("separate", "different"))
            ):
                if tokens[j].text in ("separate", "different", "each"):
                    separate = True
                if tokens[j].text == "own" and j + 1 < n and tokens[j + 1].text in KIND_WORDS:
                    separate = True  # "each in its own case": a case each
                elif tokens[j].text in ("its", "their") and j + 1 < n and tokens[j + 1].text in KIND_WORDS:
                    sort = True
                if tokens[j].text in WORDS["destinations._CROSS_WORDS"]:
                    cross = True
                if tokens[j].text in ("colour", "color", "matching", "corresponding", "respective") or (
                    tokens[j].text == "same" and j + 1 < n and tokens[j + 1].text in WORDS["destinations._COLOUR_NOUNS"]
                ):
                    sort = True  # "in the same colour case", not "in the same case"
                j += 1
            np, k = parse_np(tokens, j)
            if np is None and not separate and j == i + 1 and w != "within" and _ends_clause(tokens, j):
                np, k = NounPhrase(text="it", pronoun="it"), n  # "open the holder and put the fuse in (there)"
            if np is None and separate:
                np = NounPhrase(text="the cases", kind="case", plural=True)
                k = j
            if np is not None:
                if separate and np.kind in ("case", "fuse_holder"):
                    np.quantifier = Mode.ALL
                dest = Destination(Dest.ON_TABLE if np.kind == "table" else Dest.INSIDE, np, cross=cross)
                if np.kind == "case" and {"separate"} & {t.text for t in tokens[i:k]}:
                    separate = True
                i = k
                continue
            i += 1
            continue
        if (
            (w == "on" and nxt == "top" and nxt2 in ("of", "from"))  # "on top from" (German English)
            or w in ("onto", "upon", "atop", "above")
            or (w == "on" and nxt not in ("top", "it"))
        ):
            j = i + 3 if w == "on" and nxt == "top" else i + 1
            np, k = parse_np(tokens, j)
            if np is not None:
                if np.kind == "table" and dest is None and _later_destination(tokens, k):
                    i = k  # "everything on the table into the cases": where the objects are now
                    continue
                if np.kind == "table":
                    places = [t.text for t in tokens[j : k + 3]]
                    place = TABLE_PLACES & set(places) - {"top"}
                    dest = Destination(Dest.TABLE_PLACE if place else Dest.ON_TABLE, np)
                else:
                    dest = Destination(Dest.ON, np)
                i = k
                continue
            i += 1
            continue
        if w == "on" and nxt == "it" and dest is None:
            np, k = parse_np(tokens, i + 1)
            dest = Destination(Dest.ON, np)
            i = k
            continue
        if w in ("where",) or (w == "to" and nxt == "where"):
            j = i + 1 if w == "where" else i + 2
            np, k = find_np(tokens, j, min(n, j + 6))
            dest = Destination(Dest.AT_POSITION, np, text="where")
            i = k if np is not None else i + 1
            continue
        place_at = (
            next((k for k in range(i + 1, min(n, i + 4)) if tokens[k].text in PLACE_NOUNS), None)
            if w in ("to", "at", "into", "onto")
            else None
        )
        if place_at is not None:
            link = place_at + 1
            while link < n and tokens[link].text in ("that", "which", "currently", "now"):
                link += 1
            np, k = (None, link)
            if link < n and tokens[link].text in ("of", "where", "as"):
                np, k = find_np(tokens, link + 1, min(n, link + 8))
            if np is None or np.kind == "table":
                dest = Destination(Dest.TABLE_PLACE, text=" ".join(t.text for t in tokens[i:]))
                break
            dest = Destination(Dest.AT_POSITION, np, text="to the position of")
            i = k
            continue
        if part is not None or (w == "part" and nxt == "of"):
            np, k = find_np(tokens, after_part if part else i + 1, min(n, after_part + 6))
            dest = Destination(Dest.TOWARD, np, fraction=part or 0.5, text="halfway to" if part in (None, 0.5) else
                               f"{part:.0%} of the way to")
            i = k if np is not None else max(i + 1, after_part)
            continue
        if w in ("towards", "toward"):
            np, k = parse_np(tokens, i + 1)
            if np is not None and np.pronoun is None and np.kind not in ("table",):
                dest = Destination(Dest.TOWARD, np, fraction=None, text="towards")
                i = k
                continue
            directions, k = directions_at(tokens, i) if dest is None else ([], i)
            if directions:  # "toward you": backward; not after "forward"
                dest = Destination(Dest.DIRECTIONS, directions=directions)
                i = k
                continue
            i += 1
            continue
        if w == "to" and (nxt in ("me", "you", "us", "my", "user") or (nxt == "the" and nxt2 in _PEOPLE)):
            negated = any(t.text in NEGATIONS for t in tokens[max(start, i - 4) : i])  # "don't give it to me"
            dest = dest if negated else Destination(Dest.TO_USER)
            i += 3 if nxt == "the" else 2
            continue
        if (w == "over" and (nxt in ("", "me", "please", "here") or (nxt == "to" and nxt2 in ("me", "us", "you")))) or (
            w == "here" and dest is None
        ):
            dest = Destination(Dest.TO_USER)
            i += 1
            continue
        if w in ("over", "above") and dest is None and nxt not in ("to", "into", "onto", "towards", "toward"):
            np, k = parse_np(tokens, i + 1)
            if np is not None and np.pronoun is None and np.kind in (None, "case", "fuse_holder") and not np.plural:
                dest = Destination(Dest.INSIDE if np.kind else Dest.UNCLEAR, np)  # "release it over marker 1"
                i = k
                continue
        if w == "over" and nxt in ("to", "into", "onto", "towards", "toward"):
            i += 1  # "shove it over to where ..."
            continue
        if (
            w in DIRECTION_WORDS
            or count_at(tokens, i)[0] is not None
            or (w == "to" and (nxt in DIRECTION_WORDS or (nxt == "the" and nxt2 in DIRECTION_WORDS)))
        ):
            if w in ("front", "back") and nxt == "of":
                dest = Destination(Dest.TABLE_PLACE, text=" ".join(t.text for t in tokens[i:]))
                break
            directions, k = directions_at(tokens, i)
            if directions and not (k < n and tokens[k].text in ("side", "of", "edge", "corner")):
                dest = Destination(Dest.DIRECTIONS, directions=directions)
                i = k
                continue
            if directions:
                dest = Destination(Dest.TABLE_PLACE, text=" ".join(t.text for t in tokens[i:]))
                break
            i += 1
            continue
        if w == "to":
            np, k = parse_np(tokens, i + 1)
            if np is not None:
                container = np.kind in ("case", "fuse_holder")  # "to the middle holder": not the middle of the table
                near = TABLE_PLACES & {t.text for t in tokens[k if container else i + 1 : k + 4]}
                if np.other:
                    near -= {"other"}
                if np.kind == "table" or near:
                    dest = Destination(Dest.TABLE_PLACE, np, text=" ".join(t.text for t in tokens[i:]))
                    break
                if np.kind in ("case", "fuse_holder"):
                    dest = Destination(Dest.INSIDE, np)
                else:
                    dest = Destination(Dest.UNCLEAR, np, text=f"to {np.text}")
                i = k
                continue
            if TABLE_PLACES & {t.text for t in tokens[i + 1 : i + 5]}:
                dest = Destination(Dest.TABLE_PLACE, text=" ".join(t.text for t in tokens[i:]))
                break
            i += 1
            continue
        glossed, k = directions_at(tokens, i) if w == "away" and nxt == "from" and dest is None else ([], i)
        if glossed:  # "push it away from your base": forward
            dest = Destination(Dest.DIRECTIONS, directions=glossed)
            i = k
            continue
        if w == "away" and (_later_destination(tokens, i + 1) or i + 1 >= n):
            # "put the cube away (in the blue case)": into a case
            if not _later_destination(tokens, i + 1):
                dest = Destination(Dest.INSIDE, NounPhrase(text="the cases", kind="case", plural=True))
            i += 1
            continue
        if w in ("away", "aside", "somewhere", "elsewhere", "around"):
            dest = Destination(Dest.TABLE_PLACE, text=" ".join(t.text for t in tokens[i:]))
            break
        i += 1
    if reverse:
        dest = dest or Destination(Dest.INSIDE, NounPhrase(text="the cases", kind="case", plural=True))
        dest.cross = True
    return dest, sort, separate, i


def shares_out(part: list[Token]) -> bool:
    """Whether a part cut off at a comma only says the objects go one to a case ("..., a
    different box each", "..., one in each (case)", "..., a separate case each")."""
    texts = [t.text for t in part]
    if "each" not in texts or not {"different", "separate", "one"} & set(texts):
        return False
    words = ("a", "one", "in", "different", "separate", "each")
    return all(w in words or KIND_WORDS.get(w) in ("case", "fuse_holder") for w in texts)  # not "each rectangle"

