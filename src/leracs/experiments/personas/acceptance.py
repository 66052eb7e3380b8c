"""The van der Laan acceptance scale (thesis Sec. 2.2.2, App. 8.1, Table 5).

Nine statements, each rated from -2 (disagree strongly) to +2 (agree strongly). Items 3
(bad), 6 (irritating) and 8 (undesirable) are mirrored: agreeing with them counts
against the system, so their score is the rating negated. Then

* usefulness   = mean of the scores of items 1, 3, 5, 7, 9
* satisfaction = mean of the scores of items 2, 4, 6, 8

both in -2..+2. The thesis's own example (App. 6.2.2: Useful +2, Pleasant +1, Bad -2,
Nice +1, Effective +2, Irritating -2, Assisting +2, Undesirable -2, Raising alertness +1)
gives usefulness 1.8 and satisfaction 1.5.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, computed_field, field_validator

from leracs.errors import LeracsError

#: Rating range.
LOW, HIGH = -2, 2
Phase = Literal["before", "after"]


class AcceptanceError(LeracsError):
    """Ratings that cannot be read or are out of range."""


@dataclass(frozen=True)
class AcceptanceItem:
    """One statement of the scale; ``mirrored`` items count negatively."""

    number: int
    statement: str
    attribute: str
    opposite: str
    mirrored: bool


#: Thesis Table 5.
ACCEPTANCE_ITEMS: tuple[AcceptanceItem, ...] = (
    AcceptanceItem(1, "I think this system is useful", "Useful", "Useless", False),
    AcceptanceItem(2, "This system is pleasant to use", "Pleasant", "Unpleasant", False),
    AcceptanceItem(3, "I think this system is bad", "Bad", "Good", True),
    AcceptanceItem(4, "I think this system is nice", "Nice", "Annoying", False),
    AcceptanceItem(5, "I think this system is effective", "Effective", "Superfluous", False),
    AcceptanceItem(6, "I think this system is irritating", "Irritating", "Likeable", True),
    AcceptanceItem(7, "I think this system is assisting", "Assisting", "Worthless", False),
    AcceptanceItem(8, "I think this system is undesirable", "Undesirable", "Desirable", True),
    AcceptanceItem(9, "This system raises my alertness", "Raising alertness", "Sleep-inducing", False),
)
ITEM_BY_NUMBER: dict[int, AcceptanceItem] = {item.number: item for item in ACCEPTANCE_ITEMS}
USEFULNESS_ITEMS: tuple[int, ...] = (1, 3, 5, 7, 9)
SATISFACTION_ITEMS: tuple[int, ...] = (2, 4, 6, 8)
MIRRORED_ITEMS: tuple[int, ...] = tuple(i.number for i in ACCEPTANCE_ITEMS if i.mirrored)


def item_score(number: int, rating: int) -> int:
    """The score of *rating* on item *number*: the rating, negated for a mirrored item."""
    return -rating if ITEM_BY_NUMBER[number].mirrored else rating


class AcceptanceRatings(BaseModel):
    """The nine ratings as given (agreement with each statement, -2..+2), by item number."""

    model_config = ConfigDict(frozen=True)

    ratings: dict[int, int]

    @field_validator("ratings")
    @classmethod
    def _complete(cls, value: dict[int, int]) -> dict[int, int]:
        if sorted(value) != sorted(ITEM_BY_NUMBER):
            missing = [n for n in ITEM_BY_NUMBER if n not in value]
            raise ValueError(f"ratings needed for items 1-9; missing: {missing}")
        bad = {k: v for k, v in value.items() if not LOW <= v <= HIGH}
        if bad:
            raise ValueError(f"ratings must be whole numbers {LOW}..+{HIGH}; got {bad}")
        return dict(sorted(value.items()))

    def scores(self) -> dict[int, int]:
        """Score per item (mirrored items negated)."""
        return {n: item_score(n, r) for n, r in self.ratings.items()}

    @computed_field  # type: ignore[prop-decorator]
    @property
    def usefulness(self) -> float:
        return usefulness(self.ratings)

    @computed_field  # type: ignore[prop-decorator]
    @property
    def satisfaction(self) -> float:
        return satisfaction(self.ratings)


def _mean_score(ratings: dict[int, int], items: tuple[int, ...]) -> float:
    return math.fsum(item_score(n, ratings[n]) for n in items) / len(items)


def usefulness(ratings: dict[int, int]) -> float:
    """Mean score of items 1, 3, 5, 7, 9 (item 3 mirrored), -2..+2."""
    return _mean_score(ratings, USEFULNESS_ITEMS)


def satisfaction(ratings: dict[int, int]) -> float:
    """Mean score of items 2, 4, 6, 8 (items 6 and 8 mirrored), -2..+2."""
    return _mean_score(ratings, SATISFACTION_ITEMS)


# ---- asking and reading ---------------------------------------------------------------
def acceptance_prompt(phase: Phase) -> str:
    """The questionnaire as the persona sees it (App. 6.2.2, in our words)."""
    if phase == "before":
        head = (
            "Before you start using the system, tell us what you expect of it by filling in the "
            "van der Laan acceptance scale."
        )
    else:
        head = "Now that you have used the system, tell us what you think of it on the van der Laan acceptance scale."
    lines = [
        head,
        "Rate how much you agree with each statement from -2 (disagree strongly) through 0 "
        "(neutral) to +2 (agree strongly). Each statement has an opposite to guide you.",
        "",
        "No. Statement (attribute / opposite)",
    ]
    for item in ACCEPTANCE_ITEMS:
        lines.append(f"{item.number}. {item.statement}. ({item.attribute} / {item.opposite})")
    lines += [
        "",
        "Answer with one line per statement in the form 'Attribute: rating', for example "
        "'Useful: +1', for all nine attributes.",
    ]
    return "\n".join(lines)


#: Attribute words by item, checked longest first ("undesirable" before "desirable").
_WORDS: tuple[tuple[str, int], ...] = (
    ("undesirable", 8),
    ("raising alertness", 9),
    ("raises my alertness", 9),
    ("alertness", 9),
    ("irritating", 6),
    ("assisting", 7),
    ("effective", 5),
    ("pleasant", 2),
    ("useful", 1),
    ("nice", 4),
    ("bad", 3),
)
_RATING = re.compile(r"(?<![\w.])([+\-−]?\s?[0-2])(?![\w.])")
_NUMBERED = re.compile(r"^\s*(?:no\.?\s*)?([1-9])\s*[.):]\s+")


def _signed(text: str) -> int:
    return int(text.replace("−", "-").replace(" ", ""))


def _from_json(data: Any) -> dict[int, int] | None:
    if isinstance(data, dict) and len(data) == 1 and isinstance(next(iter(data.values())), dict):
        data = next(iter(data.values()))
    if not isinstance(data, dict):
        return None
    out: dict[int, int] = {}
    for key, value in data.items():
        name = str(key).strip().lower()
        number = int(name) if name.isdigit() else next((n for w, n in _WORDS if w in name), None)
        if number is None or number not in ITEM_BY_NUMBER:
            continue
        try:
            out[number] = _signed(str(value))
        except ValueError:
            continue
    return out


def parse_acceptance_reply(text: str) -> AcceptanceRatings:
    """Read the nine ratings from a reply: ``Useful: +2`` lines (also numbered, bulleted or
    quoting the statement), or a JSON object keyed by attribute or item number."""
    found: dict[int, int] = {}
    stripped = text.strip()
    if "{" in stripped:
        try:
            candidate = _from_json(json.loads(stripped[stripped.index("{") : stripped.rindex("}") + 1]))
        except (ValueError, json.JSONDecodeError):
            candidate = None
        if candidate:
            found = candidate
    if not found:
        for raw in text.splitlines():
            line = raw.strip().strip("*`").lower()
            if not line or re.search(r"[+\-]?2\s+to\s+[+\-]?2", line):
                continue  # an echo of the scale, not a rating
            ratings = _RATING.findall(_NUMBERED.sub("", line))
            if not ratings:
                continue
            number = next((n for w, n in _WORDS if w in line), None)
            if number is None:
                numbered = _NUMBERED.match(line)
                number = int(numbered.group(1)) if numbered else None
            if number is not None and number not in found:
                found[number] = _signed(ratings[-1])
    missing = [n for n in ITEM_BY_NUMBER if n not in found]
    if missing:
        names = ", ".join(ITEM_BY_NUMBER[n].attribute for n in missing)
        raise AcceptanceError(f"no rating found for {names}; answer 'Attribute: rating' (-2..+2) for all nine")
    bad = {ITEM_BY_NUMBER[n].attribute: v for n, v in found.items() if not LOW <= v <= HIGH}
    if bad:
        raise AcceptanceError(f"ratings must be -2..+2, got {bad}")
    return AcceptanceRatings(ratings=found)


def format_ratings(ratings: AcceptanceRatings) -> str:
    """``Useful: +2`` lines, as a persona answers."""
    return "\n".join(f"{ITEM_BY_NUMBER[n].attribute}: {r:+d}" for n, r in ratings.ratings.items())
