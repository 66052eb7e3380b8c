"""References by place, size and order: "the cube on the left", "the one closest to me",
"the case furthest from you", "the block next to the red case", "the biggest one", "the
second cube from the left".

Viewpoint: the user stands behind the robot's base and looks the way the robot looks, so
directions are the robot base frame's (the frame of the push directions): left is the
robot's left (+y), right is -y, far / away / "furthest from you" is +x, near / "closest
to me" / "closest to you" is the smallest x. "My left" and "your left" are the same side.

:func:`read_before` reads a word in front of the head noun ("the leftmost cube", "the
biggest block"), :func:`read_after` a phrase behind it ("on your left", "closest to me",
"next to the red case", "from the left"); each gives :class:`Qualifier` s. :func:`rank`
orders the candidates of a noun phrase by its qualifiers, using the marker map's positions
and object sizes, and keeps every candidate within a tolerance of the best one: one left
is the object meant, several are a tie the planner asks about. This module reads tokens and
numbers only; :mod:`.references` words the question and the reply.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from leracs.planning.forward import size_of
from leracs.planning.symbolic import lexicon
from leracs.robot.markers import MarkerMap

if TYPE_CHECKING:
    from leracs.planning.symbolic.lexicon import Token
    from leracs.planning.symbolic.references import NounPhrase

#: Two objects whose positions along the compared axis (or distances to the anchor) differ
#: by less than this are a tie (m). A person judging by eye calls two objects side by side
#: when their centres are closer than about a cube's width (4.5 cm) along that axis; 3 cm
#: is two thirds of it, and the marker map's position error (< 1 mm after back-projection,
#: DESIGN.md section 4) is small against it. Chosen before the corpus lines were run.
POSITION_TIE_M = 0.03
#: Two sizes within this fraction of the larger are a tie (the layouts' objects come in
#: equal pairs; a cube and a rectangle differ by a factor of two in height and volume).
SIZE_TIE = 0.1

#: Words in front of a head noun: what they compare and whether the largest value wins.
BEFORE: dict[str, tuple[str, bool]] = lexicon.measure_map("spatial.BEFORE")
#: Measures that compare sizes, not places.
SIZES: tuple[str, ...] = lexicon.word_tuple("spatial.SIZES")
#: Ordinals, completed by "from the left", "from me"; -1 counts from the other end.
ORDINALS: dict[str, int] = lexicon.number_map("spatial.ORDINALS")
_NEAR: frozenset[str] = lexicon.word_set("spatial._NEAR")
_POSTURES: frozenset[str] = lexicon.word_set("spatial.POSTURES")
_FAR: frozenset[str] = lexicon.word_set("spatial._FAR")
#: Words for the user or the robot: both stand behind the robot's base.
_VIEWER: frozenset[str] = lexicon.word_set("spatial._VIEWER")
_SIDES: dict[str, bool] = lexicon.flag_map("spatial._SIDES")
_RELATIVE: tuple[tuple[str, ...], ...] = lexicon.phrase_tuple("spatial._RELATIVE")
_PLACING_VERBS: frozenset[str] = lexicon.word_set("spatial._PLACING_VERBS")
#: Words that start a destination: after them, "next to X" / "on the left" belong to the noun before.
_DESTINATION_WORDS: frozenset[str] = lexicon.word_set("spatial._DESTINATION_WORDS")


#: How a reply names the chosen object's place ("y most": "on your left").
_SAID: dict[str, str] = lexicon.word_map("spatial.SAID")
#: Measures against an anchor (those whose reply names it): the nearest of all ("distance"),
#: of those behind it ("behind"), of those in front of it ("front").
_ANCHORED = frozenset(key.split()[0] for key, words in _SAID.items() if "{anchor}" in words)


@dataclass
class Qualifier:
    """One comparison a noun phrase asks for: along *measure*, the *rank*-th from the
    largest value (*most*) or the smallest; "distance" compares with *anchor*'s objects."""

    measure: str  # y (left), x (away from the viewer), volume, height, top, length, distance
    most: bool
    rank: int = 1
    anchor: NounPhrase | None = None
    anchor_ids: list[str] | None = None
    #: The second object of "between the red cube and the green rectangle".
    anchor2: NounPhrase | None = None

    @property
    def tolerance(self) -> float:
        return POSITION_TIE_M if self.measure in ("x", "y", "top", *_ANCHORED) else SIZE_TIE

    def said(self, anchor_words: str = "") -> str:
        """Where the chosen object is, as the reply puts it ("on your left")."""
        extreme = "most" if self.most else "least"
        words = _SAID[f"{self.measure} {extreme}"].replace("{anchor}", anchor_words)
        if self.rank == 1:
            return words
        place = "first" if self.rank == -1 else {2: "second", 3: "third"}.get(self.rank, f"number {self.rank}")
        side = {"y": "from the left" if self.most else "from the right"}.get(self.measure, "from your side")
        return f"{place} {side}"


def read_before(word: str, following: str, noun_like: Callable[[str], bool]) -> Qualifier | None:
    """The qualifier a word in front of the head noun gives ("leftmost", "biggest"), if
    the next word continues the noun phrase."""
    if word not in BEFORE or not (noun_like(following) or following in BEFORE):
        return None
    measure, most = BEFORE[word]
    return Qualifier(measure, most)


def _placing_object(tokens: list[Token], start: int) -> bool:
    """Whether the noun phrase at *start* is the object of a placing verb ("put the cube
    ..."), so that a place phrase after it may be the destination instead."""
    after = ""
    for tok in reversed(tokens[:start]):
        if tok.text in _DESTINATION_WORDS or tok.text in ("of", "from", "with"):
            return False
        if tok.text in _PLACING_VERBS:
            return after != "open"  # "slide open the drawer on the right": it opens, it places nothing
        after = tok.text
    return False


def read_after(
    tokens: list[Token],
    start: int,
    end: int,
    parse_np: Callable[[list[Token], int], tuple[NounPhrase | None, int]],
    pending_rank: int | None = None,
) -> tuple[list[Qualifier], int]:
    """Qualifiers behind a noun phrase that spans ``tokens[start:end]``, and the index
    after them. A side ("on the left") or a neighbour ("next to the red case") after the
    object of a placing verb counts only when a destination still follows it ("put the
    cube on the left into the red case"); otherwise it is the destination itself."""
    texts = [t.text for t in tokens]

    def at(k: int) -> str:
        return texts[k] if 0 <= k < len(texts) else ""

    i = end
    for lead in _RELATIVE:
        if tuple(texts[i : i + len(lead)]) == lead:
            i += len(lead)
            if at(i) in _POSTURES:
                i += 1  # "the block that is sitting on the right"
            break
    w = at(i)
    if pending_rank is not None and w == "from":
        if at(i + 1) in ("the", "your", "my") and at(i + 2) in _SIDES:
            return [Qualifier("y", _SIDES[at(i + 2)], pending_rank)], i + 3
        if at(i + 1) in _VIEWER:
            return [Qualifier("x", False, pending_rank)], i + 2
        return [], end
    if w in _NEAR | _FAR and (w != "next" or at(i + 1) == "to"):
        most = w in _FAR
        k = i + 1
        if at(k) == "away":
            k += 1
            most = True
        if at(k) in ("to", "from"):
            k += 1
        if at(k) in _VIEWER or (at(k) == "the" and at(k + 1) in _VIEWER):
            return [Qualifier("x", most)], k + (1 if at(k) in _VIEWER else 2)
        if at(k) == "the" and at(k + 1) in _SIDES:
            return [Qualifier("y", _SIDES[at(k + 1)])], k + 2
        if at(k - 1) in ("to", "from") or w in ("near", "nearest", "closest"):
            anchor, j = parse_np(tokens, k)
            if anchor is not None and (w not in ("next", "near") or _settled(tokens, start, j)):
                return [Qualifier("distance", most, anchor=anchor)], j
            return [], end
        if k > i + 1 and at(k - 1) == "away":
            return [Qualifier("x", True)], k  # "the cube furthest away"
        return [], end
    if w in ("left", "right") and at(i + 1) == "of" and i == end:  # "the one (just) left of the blue cube"
        anchor, j = parse_np(tokens, i + 2)
        if anchor is not None and _settled(tokens, start, j):
            return [Qualifier(f"{w}of", False, anchor=anchor)], j
        return [], end
    if w == "between":  # "the block between the red cube and the green rectangle"
        first, j = parse_np(tokens, i + 1)
        second, after = parse_np(tokens, j + 1) if at(j) == "and" else (None, j)
        if first is not None and second is not None and _settled(tokens, start, after):
            return [Qualifier("between", False, anchor=first, anchor2=second)], after
        return [], end
    if w in ("beside", "by", "behind") or (w == "in" and at(i + 1) == "front" and at(i + 2) == "of"):
        measure = {"beside": "distance", "by": "distance", "behind": "behind"}.get(w, "front")
        anchor, j = parse_np(tokens, i + (1 if w != "in" else 3))
        if w == "by" and (anchor is None or anchor.kind in (None, "thing") or anchor.pronoun is not None):
            return [], end  # "the one by the red box", not "sort them by colour" or "by pushing"
        acted = any(t.text in lexicon.VERBS for t in tokens[:start])  # "give me the cube behind it"
        as_place = w in ("beside", "by") or acted or any(t.text in _DESTINATION_WORDS for t in tokens[:start])
        if anchor is not None and as_place and _settled(tokens, start, j):  # "the case behind it", not "the cube"
            return [Qualifier(measure, False, anchor=anchor)], j
        return [], end
    back = w in ("at", "in") and at(i + 1) == "the" and at(i + 2) in ("back", "front") and at(i + 3) != "of"
    corner = back and at(i + 3) in _SIDES and at(i + 4) not in lexicon.KIND_WORDS and at(i + 4) != "of"
    if corner and (_settled(tokens, start, i + 4) or i > end):  # "the box at the back right": far, then right
        return [Qualifier("x", at(i + 2) == "back"), Qualifier("y", _SIDES[at(i + 3)])], i + 4
    back = back and at(i + 3) not in BEFORE and at(i + 3) not in lexicon.KIND_WORDS  # not "in the back right case"
    row = int(at(i + 3) == "row")  # "the last object in the front row": the near end
    if back and (_settled(tokens, start, i + 3 + row) or i > end):
        return [Qualifier("x", at(i + 2) == "back")], i + 3 + row  # "the box at the back": the far end
    if w in ("on", "at") and at(i + 1) in ("the", "your", "my", "our"):
        k = i + 2 + (at(i + 2) == "far")
        if at(k) in _SIDES and at(k + 1) != "of":
            j = k + 1
            j += at(j) == "hand"
            j += at(j) == "side"
            if texts[j : j + 3] == ["of", "the", "table"]:
                j += 3
            if _settled(tokens, start, j) or i > end:
                return [Qualifier("y", _SIDES[at(k)])], j
    return [], end


def _settled(tokens: list[Token], start: int, after: int) -> bool:
    """A place phrase ending at *after* modifies the noun phrase at *start* unless that
    phrase is a placing verb's object and no destination follows."""
    if not _placing_object(tokens, start):
        return True
    texts = [t.text for t in tokens[after:]]
    comma = int(texts[:1] == [","])
    skip = comma + side_length(texts[comma : comma + 6])  # not "next to 0, right side", "... on the front side"
    return any(w in _DESTINATION_WORDS for w in texts[skip if skip > comma else 0 :])


def side_length(texts: list[str]) -> int:
    """How many words of *texts* say a side ("right side", "on its left side", "on the
    cube's left"), or 0; the side is the word before "side" or the last one."""
    j = int(texts[0:1] in (["on"], ["to"], ["at"]))
    j += texts[j : j + 1] in (["the"], ["its"], ["their"])
    owned = texts[j - 1 : j] == ["its"]
    while texts[j : j + 1] != [] and texts[j] in lexicon.COLOUR_WORDS and texts[j + 1 : j + 2] != []:
        j += 1  # "on the red cube's left"
    if texts[j : j + 1] != [] and texts[j] in lexicon.KIND_WORDS:
        owned, j = True, j + 1  # "on the cube's left"
    if texts[j : j + 1] not in (["left"], ["right"], ["front"], ["back"]):
        return 0
    if texts[j + 1 : j + 2] == ["side"]:
        return j + 2
    return j + 1 if owned and texts[j + 1 : j + 2] in ([], [","]) else 0


def _value(q: Qualifier, info_of: Callable[[str], np.ndarray | None], marker_id: str, markers: MarkerMap) -> float:
    info = markers[marker_id]
    size = size_of(info)
    if q.measure == "x":
        return float(info.position_m[0])
    if q.measure == "y":
        return float(info.position_m[1])
    if q.measure == "top":
        return float(info.position_m[2])
    if q.measure == "volume":
        return float(size[0] * size[1] * size[2])
    if q.measure == "height":
        return float(size[2])
    if q.measure == "length":
        return float(max(size))
    here = np.asarray(info.position_m[:2], dtype=float)
    anchors = [p for p in (info_of(a) for a in q.anchor_ids or []) if p is not None]
    if q.measure == "between" and len(anchors) == 2:
        return _off_segment_m(here, anchors[0], anchors[1])
    return min(float(np.linalg.norm(here - p)) for p in anchors) if anchors else float("inf")


def _off_segment_m(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """How far *point* lies from the segment a-b (m)."""
    ab = b - a
    s = float(np.clip((point - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(point - (a + s * ab)))


def _within(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether *point* (2,) lies between a and b: its foot on the line a-b falls strictly
    inside the segment, and it is nearer that line than to either end."""
    ab = b - a
    s = float((np.asarray(point, float) - a) @ ab / max(float(ab @ ab), 1e-12))
    off = _off_segment_m(np.asarray(point, float), a, b)
    return 0.0 < s < 1.0 and off < min(float(np.linalg.norm(point - a)), float(np.linalg.norm(point - b)))


def rank(qualifiers: list[Qualifier], ids: list[str], markers: MarkerMap) -> list[str]:
    """The candidates the qualifiers leave, in order: one id is the object meant, several
    are a tie. A qualifier keeps the candidate at its rank and every one within its
    tolerance of it; the next qualifier orders those that are left."""

    def info_of(marker_id: str) -> np.ndarray | None:
        info = markers.get(marker_id)
        return None if info is None else np.asarray(info.position_m[:2], dtype=float)

    left = [m for m in ids if m in markers]
    for q in qualifiers:
        if len(left) <= 1:
            break
        if q.measure in _ANCHORED:
            left = [m for m in left if m not in (q.anchor_ids or [])] or left
        beyond = {"behind": (0, 1.0), "front": (0, -1.0), "leftof": (1, 1.0), "rightof": (1, -1.0)}  # axis, sign
        if q.measure in beyond:  # "the case behind it": further away than it, then the nearest
            axis, sign = beyond[q.measure]  # "the one left of the blue cube": on its left, then the nearest
            rows = [p[axis] for p in (info_of(a) for a in q.anchor_ids or []) if p is not None]
            left = [m for m in left if rows and sign * (markers[m].position_m[axis] - max(rows)) > POSITION_TIE_M]
            if not left:
                return []
        if q.measure == "between":
            ends = [p for p in (info_of(a) for a in q.anchor_ids or []) if p is not None]
            left = [m for m in left if len(ends) == 2 and _within(markers[m].position_m[:2], ends[0], ends[1])]
            if not left:
                return []
        values = {m: _value(q, info_of, m, markers) for m in left}
        order = sorted(left, key=lambda m: values[m], reverse=q.most)
        if q.rank == -1:
            order.reverse()
        index = min(abs(q.rank), len(order)) - 1
        chosen = values[order[index]]
        scale = 1.0 if q.tolerance == POSITION_TIE_M else max(abs(chosen), 1e-9)
        left = [m for m in order if abs(values[m] - chosen) < q.tolerance * scale]
    return left


def ordinals_carried(tokens: list[Token]) -> list[Token]:
    """ "the first cube (counting) from the left ... the second one": the later ordinal counts
    the same kind from the same side ("the second cube from the left")."""
    out = list(tokens)
    said: list[Token] | None = None
    k = -1
    while k + 2 < len(out):
        k += 1
        if out[k].text not in ORDINALS or out[k + 1].text not in lexicon.KIND_WORDS:
            continue
        j = k + 2 + (k + 2 < len(out) and out[k + 2].text in ("count", "counting"))
        after = [t.text for t in out[j : j + 3]]
        if after[:1] == ["from"] and len(after) == 3 and after[2] in _SIDES:
            if out[k + 1].text != "one":
                said = [out[k + 1], *out[j : j + 3]]
            del out[k + 2 : j]  # "counting from the left": from the left
        elif said is not None and out[k + 1].text == "one" and after[:1] != ["from"]:
            out[k + 1 : k + 2] = said
    if said is not None and len(out) > 1 and out[-1].text in ORDINALS and out[-2].text in ("the", "then"):
        out += said  # "..., then the second": of the same kind, counted from the same side
    return out
