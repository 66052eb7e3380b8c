"""Push counts, directions and parts of the way: "twice to the right", "forward 3 times",
"10 cm left", "back toward you three times", "a quarter of the way", "half the distance".

The readers take a clause's tokens and an index and give what they read and the index
after it; they never look at the Environment.
"""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import CORRECTION_WORDS, COUNT_WORDS, DIRECTION_WORDS, KIND_WORDS, WORDS, Token

#: Denominators of the parts of the way ("quarter": 4).
FRACTIONS: dict[str, int] = lexicon.number_map("destinations.FRACTIONS")
#: Phrases after a direction that restate it ("toward you": backward), by their words.
_GLOSSES: dict[tuple[str, ...], str] = {
    tuple(phrase.split()): meant for phrase, meant in lexicon.word_map("destinations._DIRECTION_GLOSSES").items()
}
_ORDINALS = frozenset(lexicon.number_map("spatial.ORDINALS"))
#: Words after a number that make it a count of pushes ("3 times", "two steps", "one notch").
_STEPS: frozenset[str] = lexicon.word_set("counts.STEPS")
_CENTIMETRES: frozenset[str] = lexicon.word_set("counts.CENTIMETRES")
#: Words after a push count that change nothing ("..., two times please").
_POLITE_TAILS: frozenset[str] = lexicon.word_set("counts.POLITE_TAILS")


def count_at(tokens: list[Token], i: int) -> tuple[int | None, int]:
    """A push count at *i* ("twice", "3 times", "10 cm"), and the index after it."""
    if i >= len(tokens):
        return None, i
    w = tokens[i].text
    nxt = tokens[i + 1].text if i + 1 < len(tokens) else ""
    if w in ("once", "twice", "thrice"):
        return COUNT_WORDS[w], i + 1
    number: float | None = None
    if w in COUNT_WORDS:
        number = COUNT_WORDS[w]
    else:
        try:
            number = float(w)
        except ValueError:
            return None, i
    if nxt in _STEPS:
        return int(number), i + 2
    if nxt in _CENTIMETRES:
        return max(1, round(number / 5.0)), i + 2
    if nxt in ("mm", "millimeter", "millimetre"):
        return max(1, round(number / 50.0)), i + 2
    if nxt in DIRECTION_WORDS or (nxt in ("to", "the") and i + 2 < len(tokens)):
        return int(number), i + 1
    if _gloss_alone(tokens, i + 1) is not None:
        return int(number), i + 1  # "two toward your base"
    return None, i


def gloss_at(tokens: list[Token], i: int, direction: str) -> int:
    """The index after a phrase at *i* that restates *direction* ("toward you" after
    "back"), or *i*: none, or one that means another direction."""
    texts = tuple(t.text for t in tokens[i : i + 4])
    for phrase, meant in _GLOSSES.items():
        if texts[: len(phrase)] == phrase and meant == direction:
            return i + len(phrase)
    return i


def _gloss_alone(tokens: list[Token], i: int) -> tuple[str, int] | None:
    """A gloss said without a direction word before it ("towards the robot", "away from
    the base", "toward you"): its direction and the index after it."""
    for meant in set(_GLOSSES.values()):
        j = gloss_at(tokens, i, meant)
        if j > i:
            return meant, j
    return None


def _filler_before_count(tokens: list[Token], i: int) -> int:
    """The index after fillers at *i* ("um", "so") that a count follows, or *i*."""
    j = i
    while j < len(tokens) and tokens[j].text in WORDS["destinations._COUNT_FILLERS"]:
        j += 1
    return j if j > i and count_at(tokens, j)[0] is not None else i


def _more_at(tokens: list[Token], i: int, scale: float) -> tuple[int | None, int]:
    """ "five more" (in the unit said before: 5 cm), "two more times", "10 more cm": a count
    of pushes to add, and the index after it."""
    if i + 1 >= len(tokens) or tokens[i + 1].text != "more":
        return None, i
    w = tokens[i].text
    number = COUNT_WORDS.get(w) if w in COUNT_WORDS else float(w) if w.replace(".", "", 1).isdigit() else None
    if number is None:
        return None, i
    unit = tokens[i + 2].text if i + 2 < len(tokens) else ""
    if unit in _STEPS or unit in _CENTIMETRES:
        return count_at([tokens[i], tokens[i + 2]], 0)[0], i + 3
    return max(1, round(number / scale)), i + 2


def _scale_at(tokens: list[Token], i: int) -> float:
    """The centimetres one counted unit at *i* stands for (1: a push)."""
    unit = tokens[i + 1].text if i + 1 < len(tokens) else ""
    return 5.0 if unit in _CENTIMETRES else 1.0


def directions_at(tokens: list[Token], start: int) -> tuple[list[str], int]:
    """Push directions from *start*: "twice to the right", "forward 3 times", "10 cm left",
    "back toward you three times", "to right side, two times", "5 cm right, then five
    more"; a count said again ("twice so two times") counts once."""
    out: list[str] = []
    pending: int | None = None
    scale = 1.0
    counted: tuple[str, int] | None = None  # a direction said with a count, until "and" / "then"
    single: str | None = None  # the last direction said without a count
    i = start
    while i < len(tokens):
        w = tokens[i].text
        more, j = _more_at(tokens, i, scale) if out else (None, i)
        if more is not None:
            out += [out[-1]] * more
            i, single = j, None
            continue
        count, j = count_at(tokens, i)
        if count is not None:
            pending, scale = count, _scale_at(tokens, i)
            i = j
            continue
        if w in DIRECTION_WORDS:
            direction = DIRECTION_WORDS[w]
            glossed = gloss_at(tokens, i + 1, direction)
            after, j = count_at(tokens, _filler_before_count(tokens, glossed))
            if pending is None and after is not None:
                scale = _scale_at(tokens, _filler_before_count(tokens, glossed))
                again, past = count_at(tokens, _filler_before_count(tokens, j))
                glossed = past if again == after else j  # "twice so two times" is twice
            times = pending or after
            if counted is None or counted[0] != direction or times is not None:
                out += [direction] * (times or 1)  # not "left three times three times to the left" again
                counted = (direction, times) if times else None
            single = None if times else direction
            pending = None
            i = glossed
            continue
        if w in ("and", "then"):
            counted = single = None
        said = _gloss_alone(tokens, i) if i == start or tokens[i - 1].text not in DIRECTION_WORDS else None
        if said is not None:  # "15 cm towards the robot"; not "forward, toward you"
            direction, glossed = said
            out += [direction] * (pending or 1)
            single = None if pending else direction
            pending = None
            i = glossed
            continue
        if w in ("your", "my") and i + 1 < len(tokens) and tokens[i + 1].text in DIRECTION_WORDS:
            i += 1  # "20 cm to your left"
            continue
        if w in ("to", "the", "and", "then", "side", "direction", "more", "further", "again"):
            i += 1
            continue
        break
    if pending is not None and single is not None:
        out += [single] * (pending - 1)  # "to right side, two times"
    return out, i


def fraction_at(tokens: list[Token], i: int) -> tuple[float | None, int]:
    """A part of the way at *i* ("halfway", "a quarter of the way", "three quarters",
    "half the distance"), and the index after it (past "of the way", "the distance")."""
    texts = [t.text for t in tokens[i : i + 2]] + ["", ""]
    if texts[0] == "halfway":
        value, j = 0.5, i + 1
    elif texts[1] in FRACTIONS and (texts[0] in ("a", "an") or texts[0] in COUNT_WORDS or texts[0].isdigit()):
        share = int(texts[0]) if texts[0].isdigit() else COUNT_WORDS.get(texts[0], 1)
        value, j = share / FRACTIONS[texts[1]], i + 2
    elif texts[0] in FRACTIONS and texts[0] not in _ORDINALS:
        value, j = 1 / FRACTIONS[texts[0]], i + 1
    else:
        return None, i
    if value >= 1.0:
        return None, i
    while j < len(tokens) and tokens[j].text in ("of", "the", "way", "distance"):
        j += 1
    return value, j


def push_modifier(part: list[Token]) -> bool:
    """Whether a part cut off at a comma only says how far to push: "10 cm", "two times",
    "only half the distance", "a quarter of the way", "away from you", "make that once"."""
    i = 0
    while i < len(part) - 1 and (part[i].text in _TAKING_BACK or part[i].text == "that"):
        i += 1  # "... twice. make that once."
    while i < len(part) and part[i].text in WORDS["destinations._MEASURE_HEDGES"]:
        i += 1
    while len(part) > i + 1 and part[-1].text in _POLITE_TAILS:
        part = part[:-1]  # "..., two times please"
    if i >= len(part):
        return False
    ends = [count_at(part, i)[1], fraction_at(part, i)[1], _more_at(part, i, 1.0)[1]]
    ends += [gloss_at(part, i, meant) for meant in set(_GLOSSES.values())]
    return len(part) in ends


#: Words of a correction that take back the direction or count before them ("sorry, I mean").
_TAKING_BACK: frozenset[str] = lexicon.word_set("counts.TAKING_BACK")


def _push_word(tokens: list[Token], i: int) -> tuple[str | None, int]:
    """ "direction" or "count" for a push direction or count at *i*, and the index after it."""
    if i < len(tokens) and tokens[i].text in DIRECTION_WORDS:
        return "direction", i + 1
    count, end = count_at(tokens, i)
    said_alone = end == i + 1 and tokens[i].text not in ("once", "twice", "thrice")  # "2" of "2 left"
    return ("count", end) if count is not None and not said_alone else (None, i)


def corrected_pushes(tokens: list[Token]) -> list[Token]:
    """*tokens* with a push direction or count taken back in one breath dropped, and the
    words that take it back: "left, sorry, I mean right, twice" is "right, twice"; "two
    times no make that three times" is "three times". Not "left, not right"."""
    out = list(tokens)
    i = 0
    while i < len(out):
        kind, end = _push_word(out, i)
        k = end
        while kind and k < len(out) and (out[k].text == "," or out[k].text in CORRECTION_WORDS):
            k += 1
        said = {t.text for t in out[end:k]}
        if kind and said & _TAKING_BACK and "not" not in said and _push_word(out, k)[0] == kind:
            del out[i:k]
            continue
        if kind == "direction" and said & _TAKING_BACK and "not" not in said and _gloss_alone(out, k) is not None:
            start = i - 2 if [t.text for t in out[max(0, i - 2) : i]] in (["to", "the"], ["towards", "the"]) else i
            del out[start:k]  # "a bit to the back, I mean away from you": the gloss says it
            i = start
            continue
        if kind == "count" and k == end and _push_word(out, k)[0] == "count":
            del out[i:k]  # "once, um, twice": the count said again
            continue
        i += 1
    return out


_PUSH_NOUNS: frozenset[str] = lexicon.word_set("clauses._PUSH_NOUNS")
#: Words between a count and a push noun that change nothing ("two little shoves").
_PUSH_SIZES: frozenset[str] = lexicon.word_set("counts.PUSH_SIZES")


def _counted_noun(texts: list[str], i: int) -> int | None:
    """The index of a push noun counted at *i* ("three nudges", "two little shoves")."""
    if i >= len(texts) or not (texts[i] in COUNT_WORDS or texts[i].isdigit() or texts[i] in ("a", "an")):
        return None
    k = i + 1
    while k < len(texts) and texts[k] in _PUSH_SIZES:
        k += 1
    return k if k < len(texts) and texts[k] in _PUSH_NOUNS else None


def pushes_for(tokens: list[Token]) -> list[Token]:
    """ "three nudges left for the red cube, ..." -> "push the red cube 3 times left, ...":
    counted pushes said first, and the object after "for" (or before them as a topic:
    "Fuse: two nudges to the right, then one forward")."""
    texts = [t.text for t in tokens]
    topic = next((t for t in range(1, min(len(texts), 5)) if _counted_noun(texts, t) is not None), None)
    if topic is not None and (texts[topic - 1] in KIND_WORDS or texts[topic - 1] == ","):  # "Fuse: two nudges ..."
        said = tokens[: topic - (texts[topic - 1] == ",")]
        tokens = [*tokens[topic:], Token("for", False, "for"), *said]
        texts = [t.text for t in tokens]
    k = _counted_noun(texts, 0)
    if k is None or "for" not in texts[k + 1 :]:
        return tokens
    j = texts.index("for", k + 1)
    end = next((e for e in range(j + 1, len(texts)) if texts[e] in (",", "then", "and", "please")), len(texts))
    if end == j + 1:
        return tokens
    number = "1" if texts[0] in ("a", "an") else str(COUNT_WORDS.get(texts[0], texts[0]))
    said = [Token("push", False, "push"), *tokens[j + 1 : end], Token(number, False, number)]
    return [*said, Token("times", False, "times"), *tokens[k + 1 : j], *tokens[end:]]
