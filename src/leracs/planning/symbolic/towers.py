"""Towers described by order: "yellow at the bottom, red on top", "a tower of three: the
yellow rectangle, then the red cube, then the blue cube on top", "stack A, B and C in that
order from the bottom", "a tower with the blue block as the top", "make a tower: red block
on top of yellow rectangle".

:func:`read_tower` reads a whole sentence that speaks of a tower (a tower word, or objects
marked as bottom / middle / top) and gives its objects from the bottom up, or the top
object and the rest when a plural ("the two blocks") leaves the order below it open.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import KIND_WORDS, VERBS, Token
from leracs.planning.symbolic.phrases import parse_np
from leracs.planning.symbolic.references import NounPhrase

_TOWER_WORDS: frozenset[str] = lexicon.word_set("towers._TOWER_WORDS")
_BOTTOM: frozenset[str] = lexicon.word_set("towers._BOTTOM")
_TOP: frozenset[str] = lexicon.word_set("towers._TOP")
_ABOVE: frozenset[str] = lexicon.word_set("towers._ABOVE")
_LEADS: frozenset[str] = lexicon.word_set("towers.STOREY_LEADS")
_INTENSIFIERS: frozenset[str] = lexicon.word_set("towers.INTENSIFIERS")


@dataclass
class TowerReading:
    """Objects from the bottom up (*chain*), or a *top* object over the *rest*."""

    chain: list[NounPhrase] = field(default_factory=list)
    top: NounPhrase | None = None
    rest: list[NounPhrase] = field(default_factory=list)


def _label(texts: list[str], start: int, end: int) -> str | None:
    """bottom / middle / top from the words right after a noun phrase ("at the bottom")."""
    window = [w for w in texts[end:end + 5] if w not in _INTENSIFIERS][:4]  # "on the very top"
    before = texts[max(0, start - 3):start]
    for k, w in enumerate(window):
        if w in ("bottom", "top", "middle", "centre", "center", "base") and k + 1 < len(window) and (
            window[k + 1] in KIND_WORDS or window[k + 1] in ("fuse",)
        ):
            return None  # "in the middle holder": an adjective, not a storey
    if window[:1] and window[0] in ("below", "beneath", "underneath", "under", "lowest") and (
        len(window) < 2 or (window[1] not in ("the", "it", "a") and window[1] not in KIND_WORDS)
    ):
        return "bottom"
    if window[:1] and window[0] in ("above", "uppermost", "highest") and (
        len(window) < 2 or (window[1] not in ("the", "it", "a") and window[1] not in KIND_WORDS)
    ):
        return "top"
    if window[:1] and window[0] in ("first", "lowest", "bottommost"):
        return "bottom"  # "green bar first, yellow bar next, red cube last"
    if window[:1] and window[0] in ("last", "topmost"):
        return "top"
    if window[:1] and window[0] in ("from", "to") and "bottom" in window and "top" in window:
        return None  # "from bottom to top": the order, not a storey
    if (window[:1] and window[0] in _LEADS) or window[:1] == ["the"]:
        words = set(window[:4])
        if "middle" in words or "centre" in words or "center" in words:
            return "middle"
        if words & _BOTTOM and not (window[:2] == ["on", "top"] and "of" in window):
            return "bottom"
        if "top" in words and "of" not in window[window.index("top"):window.index("top") + 2]:
            return "top"
    if before[-2:] in (["at", "the"], ["on", "the"]) and before[-1:] == ["the"]:
        return None
    if texts[max(0, start - 2):start] in (["then"], ["and", "then"]) or texts[start - 1:start] == ["then"]:
        return None
    return None


def read_tower(tokens: list[Token]) -> TowerReading | None:
    """The tower a sentence describes by order, or None when it does not describe one."""
    texts = [t.text for t in tokens]
    words = set(texts)
    if any(VERBS.get(w) in ("push", "open", "swap") for w in texts):
        return None  # "push the blue cube back, then stack the red cube on it": steps, not a tower
    phrases: list[tuple[NounPhrase, str | None, int]] = []
    pairs: list[tuple[int, int]] = []  # (upper, lower) by phrase index
    i = 0
    while i < len(tokens):
        if texts[i] in _TOWER_WORDS or (texts[i] in ("a", "the", "one") and texts[i + 1:i + 2] and texts[i + 1] in
                                         _TOWER_WORDS):
            i += 1
            continue
        np, j = parse_np(tokens, i)
        if np is None or np.pronoun is not None or np.kind in ("tower", "table") or (
            np.kind is None and not np.colours and np.marker is None
        ):  # "in the middle": a storey, not an object
            i += 1
            continue
        label = _label(texts, i, j)
        same = next((k for k, (p, _, _) in enumerate(phrases) if _same(p, np)), None)
        if same is None:
            phrases.append((np, label, i))
            index = len(phrases) - 1
        else:
            index = same
            if label is not None:
                phrases[same] = (phrases[same][0], label, phrases[same][2])
        # "X on top of Y" / "X onto Y": a pair
        k = j
        if k < len(texts) and texts[k] in _ABOVE:
            k2 = k + 3 if texts[k:k + 3] == ["on", "top", "of"] else k + 1
            below, after = parse_np(tokens, k2)
            if below is not None and below.pronoun is None and below.kind not in ("table", "tower") and (
                k2 > k + 1 or texts[k] != "over"
            ):
                lower = next((m for m, (p, _, _) in enumerate(phrases) if _same(p, below)), None)
                if lower is None:
                    phrases.append((below, None, k2))
                    lower = len(phrases) - 1
                pairs.append((index, lower))
                i = after
                continue
        i = j
    labels = sum(label is not None for _, label, _ in phrases)
    on_it = any(texts[k] in _ABOVE | {"of"} and texts[k + 1] in ("it", "them") for k in range(len(texts) - 1))
    if on_it and labels < 2:
        return None  # "... and put the blue block on top of it": the clauses say it in order
    labelled = labels > 0
    ordered = (bool({"order", "then"} & words) or {"bottom", "top"} <= words) and bool(_TOWER_WORDS & words)
    if not (_TOWER_WORDS & words) and labels < 2:
        return None
    if len(phrases) < 2 or not (labelled or ordered or (pairs and _TOWER_WORDS & words)):
        return None
    if any(p.plural or p.quantifier is not None for p, _, _ in phrases):
        tops = [p for p, label, _ in phrases if label == "top"]
        rest = [p for p, label, _ in phrases if label != "top"]
        if len(tops) == 1 and rest:
            return TowerReading(top=tops[0], rest=rest)
        return None
    if pairs and not labelled:
        return _from_pairs([p for p, _, _ in phrases], pairs)
    from_top = "top" in texts and texts[texts.index("top") - 1:texts.index("top")] in (["from"], ["the"]) and (
        "bottom" not in texts or texts.index("top") < texts.index("bottom")
    )
    names = [p for p, label, _ in phrases if label is None]
    if from_top:
        names.reverse()
    chain = (
        [p for p, label, _ in phrases if label == "bottom"]
        + names
        + [p for p, label, _ in phrases if label == "middle"]
        + [p for p, label, _ in phrases if label == "top"]
    )
    return TowerReading(chain=chain)


def _from_pairs(phrases: list[NounPhrase], pairs: list[tuple[int, int]]) -> TowerReading | None:
    below = {upper: lower for upper, lower in pairs}
    bottoms = [k for k in range(len(phrases)) if k not in below]
    if len(bottoms) != 1:
        return None
    chain = [bottoms[0]]
    above = {lower: upper for upper, lower in pairs}
    while chain[-1] in above and len(chain) <= len(phrases):
        chain.append(above[chain[-1]])
    if len(chain) != len(phrases):
        return None
    return TowerReading(chain=[phrases[k] for k in chain])


def _same(a: NounPhrase, b: NounPhrase) -> bool:
    if a.marker is not None or b.marker is not None:
        return a.marker == b.marker
    kinds = {a.kind, b.kind} - {None, "thing"}
    return a.colours == b.colours and bool(a.colours) and len(kinds) <= 1
