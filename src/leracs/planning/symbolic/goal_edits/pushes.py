"""Corrections of a push's direction or count: "right, not left", "not 3 times, 2 times is
enough", "twice", "to the left instead".

A sentence of only directions, counts and the words that may stand beside them
(``goal_edits.PUSH_FRAME`` in ``lexicon.json``) edits the goal's one push: a direction or
count said after "not" / "no" / "instead of" is the one being replaced, the other one is the
new value, and what the sentence leaves unsaid stays as the plan had it.
"""

from __future__ import annotations

import re

from leracs.planning.goal import Push
from leracs.planning.symbolic.goal_edits.objects import Literals
from leracs.planning.symbolic.lexicon import (
    COUNT_WORDS,
    DIRECTION_WORDS,
    HARMLESS,
    WORDS,
    normalise,
    tokenize,
    word_tuple,
)
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.robot.primitives import opposite_direction

_FRAME = WORDS["goal_edits.PUSH_FRAME"]
_NEGATING = WORDS["goal_edits.PUSH_NEGATING"]
_TIMES = WORDS["goal_edits.PUSH_TIMES"]
_JUDGING = WORDS["goal_edits.PUSH_JUDGING"]


def _said(text: str) -> tuple[list[str], list[int]] | None:
    """The directions and counts *text* says outside a negation; None when it says anything else."""
    directions: list[str] = []
    counts: list[int] = []
    negated = False
    words = [t.text for t in tokenize(normalise(text))]
    for i, word in enumerate(words):
        if word in (",", ";", "but", "."):
            negated = False
            continue
        if word in _NEGATING:
            negated = True
            continue
        if word == "right" and words[i - 1 : i] and words[i - 1] in _JUDGING:
            continue  # "twice is right but backwards": "right" judges, it points nowhere
        if word in DIRECTION_WORDS:
            if not negated:
                directions.append(DIRECTION_WORDS[word])
            continue
        number = int(word) if word.isdigit() else COUNT_WORDS.get(word)
        if number is not None and (word in ("once", "twice", "thrice") or words[i + 1 : i + 2] == ["times"]):
            if not negated:
                counts.append(number)
            continue
        if number is not None and word not in ("one",):
            return None  # a number that counts nothing ("marker 2")
        if word not in _FRAME and word not in _TIMES and word not in HARMLESS:
            return None
    return directions, counts


_MORE = re.compile(r"^(?:(?:and|then|now|ok|okay|oh)\s+)*(?:" + "|".join(word_tuple("goal_edits.PUSH_MORE")) + r")$")


_MORE_TIMES = _P["more_times"]


def _more_pushes(text: str) -> int:
    """How many more pushes *text* asks for the way the last went: 1 for "and once more",
    2 for "twice more"; when its sentences say it twice, the last counts ("and again. twice
    more actually"); 0 when *text* says something else."""
    said = [s.strip(" .!,") for s in re.split(r"[.!?;]+", normalise(text)) if s.strip(" .!,")]
    counts = []
    for sentence in said:
        sentence = re.sub(r"\s+actually$|^actually\s+", "", sentence)
        times = _MORE_TIMES.match(sentence)
        count = times and (int(times.group(1)) if times.group(1).isdigit() else COUNT_WORDS.get(times.group(1)))
        if count:
            counts.append(count)
        elif _MORE.match(sentence):
            counts.append(1)
        else:
            return 0
    return counts[-1] if counts else 0


_OPPOSITE = _P["opposite"]


def _turned(text: str, literals: Literals, pushes: list[int]) -> Literals | None:
    """ "no, the opposite way. right, like yesterday": the one push's directions reversed
    (None when *text* says more than that, or a direction that is not the reverse)."""
    said = normalise(text)
    if len(pushes) != 1 or _OPPOSITE.search(said) is None:
        return None
    rest = _said(_OPPOSITE.sub(" ", said))
    old = literals[pushes[0]]
    assert isinstance(old, Push)
    back = [opposite_direction(d) for d in old.directions]
    if rest is None or rest[1] or (rest[0] and set(rest[0]) != set(back)):
        return None
    out = list(literals)
    out[pushes[0]] = old.model_copy(update={"directions": back})
    return out


_KEPT = _P["kept_pushes"]
_MORE_THAT_WAY = _P["more_that_way"]


def _count_said(word: str | None) -> int | None:
    """The count a pattern's count group says ("2", "twice"), or None when it says none."""
    if not word:
        return None
    return int(word) if word.isdigit() else COUNT_WORDS.get(word)


def kept_pushes(text: str, literals: Literals) -> Literals | None:
    """ "just the forward bit", "no just one forward": of the pushes of one object, only those
    the way said (that many of them), or None when *text* says something else."""
    match = _KEPT.match(normalise(text).strip(" .!"))
    pushes = [lit for lit in literals if isinstance(lit, Push)]
    if match is None or not pushes or len({tuple(lit.object) for lit in pushes}) != 1:
        return None
    way = DIRECTION_WORDS[match.group("dir")]
    count = _count_said(match.group("count"))
    total = sum(len(lit.directions) for lit in pushes)
    out: Literals = []
    kept = 0
    for lit in literals:
        if not isinstance(lit, Push):
            out.append(lit)
            continue
        ways = [d for d in lit.directions if d == way][: None if count is None else max(count - kept, 0)]
        kept += len(ways)
        if ways:
            out.append(lit.model_copy(update={"directions": ways}))
    return out if 0 < kept < total else None


def push_params(text: str, literals: Literals) -> Literals | None:
    """*literals* with their one push's direction or count replaced as *text* says (see the
    module doc), or None when *text* is not such a correction or the goal has no single push.
    "and once more" pushes once more the way the push went last."""
    kept = kept_pushes(text, literals)
    if kept is not None:
        return kept
    pushes = [i for i, lit in enumerate(literals) if isinstance(lit, Push)]
    that_way = _MORE_THAT_WAY.match(normalise(text).strip(" .!"))
    if that_way is not None and len(pushes) == 1:  # "then one more time forward": added at the end
        old = literals[pushes[0]]
        assert isinstance(old, Push)
        count = _count_said(that_way.group("n")) or 1
        out = list(literals)
        out[pushes[0]] = old.model_copy(
            update={"directions": [*old.directions, *[DIRECTION_WORDS[that_way.group("dir")]] * count]}
        )
        return out
    more = _more_pushes(text)
    if len(pushes) == 1 and more:
        old = literals[pushes[0]]
        assert isinstance(old, Push)
        out = list(literals)
        out[pushes[0]] = old.model_copy(update={"directions": [*old.directions, *[old.directions[-1]] * more]})
        return out
    turned = _turned(text, literals, pushes)
    if turned is not None:
        return turned
    said = _said(text)
    if len(pushes) != 1 or said is None:
        return None
    directions, counts = said
    if len(set(directions)) > 1 or len(set(counts)) > 1 or not (directions or counts):
        return None
    old = literals[pushes[0]]
    assert isinstance(old, Push)
    if not directions and len(set(old.directions)) != 1:
        return None  # "twice" on a push of several directions: which one?
    direction = directions[0] if directions else old.directions[0]
    count = counts[0] if counts else len(old.directions)
    if count < 1:
        return None
    out = list(literals)
    out[pushes[0]] = old.model_copy(update={"directions": [direction] * count})
    return out
