"""The BFI-10 personality test given to every persona (thesis Sec. 2.2.2, App. 6.2.1).

Ten items rated 1 (disagree strongly) to 5 (agree strongly), two per Big Five trait, one
of each pair reversed (Rammstedt & John, 2007). A trait's score is the mean of its
straight item and ``6 -`` its reversed item, so it runs 1-5 too. As in the thesis the test
is taken several times (10), each time with the items in a new random order; the mean of
the answers is the persona's result. A *set* of personas is as varied as the mean, over
the five traits, of the standard deviation of the personas' trait scores; of several
candidate sets the most varied is kept (:func:`most_varied`).

Who answers is a :class:`Bfi10Respondent`: a chat model given the thesis's prompt
(:class:`ChatBfi10Respondent`), or an offline profile
(:class:`leracs.experiments.personas.profiles.ProfileBfi10Respondent`).
"""

from __future__ import annotations

import math
import random
import re
import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any, Protocol

from pydantic import BaseModel, ConfigDict, Field, computed_field, field_validator, model_validator

from leracs.errors import LeracsError
from leracs.planning.chat.base import ChatError, ChatMessage, ChatModel

if TYPE_CHECKING:
    from leracs.experiments.personas.models import Persona

#: Lowest and highest answer.
LOW, HIGH = 1, 5
#: Administrations per persona (thesis: 10).
DEFAULT_REPEATS = 10


class Bfi10Error(LeracsError):
    """A BFI-10 answer that cannot be read, or a result that is not valid."""


class Trait(StrEnum):
    EXTRAVERSION = "extraversion"
    AGREEABLENESS = "agreeableness"
    CONSCIENTIOUSNESS = "conscientiousness"
    NEUROTICISM = "neuroticism"
    OPENNESS = "openness"


@dataclass(frozen=True)
class Bfi10Item:
    """One statement ("I see myself as someone who ..."), its trait and whether it is reversed."""

    text: str
    trait: Trait
    reversed: bool


#: The ten items in the order the thesis lists them (App. 6.2.1).
BFI10_ITEMS: tuple[Bfi10Item, ...] = (
    Bfi10Item("gets nervous easily.", Trait.NEUROTICISM, False),
    Bfi10Item("tends to find fault with others.", Trait.AGREEABLENESS, True),
    Bfi10Item("is outgoing, sociable.", Trait.EXTRAVERSION, False),
    Bfi10Item("is generally trusting.", Trait.AGREEABLENESS, False),
    Bfi10Item("tends to be lazy.", Trait.CONSCIENTIOUSNESS, True),
    Bfi10Item("is relaxed, handles stress well.", Trait.NEUROTICISM, True),
    Bfi10Item("has few artistic interests.", Trait.OPENNESS, True),
    Bfi10Item("does a thorough job.", Trait.CONSCIENTIOUSNESS, False),
    Bfi10Item("is reserved.", Trait.EXTRAVERSION, True),
    Bfi10Item("has an active imagination.", Trait.OPENNESS, False),
)
ITEM_BY_TEXT: dict[str, Bfi10Item] = {item.text: item for item in BFI10_ITEMS}
ITEM_TEXTS: tuple[str, ...] = tuple(item.text for item in BFI10_ITEMS)


def _canonical(text: str) -> str:
    key = " ".join(text.split()).lower()
    return key if key.endswith(".") else key + "."


def _item(text: str) -> Bfi10Item:
    item = ITEM_BY_TEXT.get(_canonical(text))
    if item is None:
        raise Bfi10Error(f"not a BFI-10 item: {text!r}; items: " + "; ".join(ITEM_TEXTS))
    return item


def trait_scores(answers: dict[str, float]) -> dict[Trait, float]:
    """Trait scores (1-5) from answers by item text: mean of the straight item and ``6 -`` the reversed."""
    missing = [t for t in ITEM_TEXTS if t not in answers]
    if missing:
        raise Bfi10Error("answers missing for: " + "; ".join(missing))
    out: dict[Trait, float] = {}
    for trait in Trait:
        keyed = [
            (HIGH + LOW - answers[item.text]) if item.reversed else answers[item.text]
            for item in BFI10_ITEMS
            if item.trait is trait
        ]
        out[trait] = math.fsum(keyed) / len(keyed)
    return out


class Bfi10Administration(BaseModel):
    """One sitting: the items in the order asked and the answer to each, in that order."""

    model_config = ConfigDict(frozen=True)

    questions_order: list[str]
    response: list[int]

    @field_validator("response", mode="before")
    @classmethod
    def _digits(cls, value: Any) -> Any:
        if isinstance(value, str):  # the thesis's form: "2 4 2 3 2 3 2 5 1 4"
            return [int(v) for v in value.split()]
        return value

    @model_validator(mode="after")
    def _complete(self) -> Bfi10Administration:
        # ValueError (not Bfi10Error) so that pydantic reports it as a validation error.
        if sorted(_canonical(t) for t in self.questions_order) != sorted(ITEM_TEXTS):
            raise ValueError("questions_order must list each of the ten BFI-10 items once")
        if len(self.response) != len(self.questions_order):
            raise ValueError(f"{len(self.response)} answers for {len(self.questions_order)} items; one each")
        if any(not LOW <= a <= HIGH for a in self.response):
            raise ValueError(f"answers must be whole numbers {LOW}-{HIGH}, got {self.response}")
        return self

    def answers(self) -> dict[str, int]:
        """Answer by item text (canonical spelling)."""
        return {_item(t).text: a for t, a in zip(self.questions_order, self.response, strict=True)}

    def traits(self) -> dict[Trait, float]:
        return trait_scores({k: float(v) for k, v in self.answers().items()})


class Bfi10Result(BaseModel):
    """All sittings of one persona; the result is the mean answer per item and per trait."""

    model_config = ConfigDict(frozen=True, extra="ignore")

    administrations: list[Bfi10Administration] = Field(min_length=1)

    @computed_field  # type: ignore[prop-decorator]
    @property
    def item_means(self) -> dict[str, float]:
        """Mean answer per item over the sittings (1-5)."""
        sittings = [a.answers() for a in self.administrations]
        return {t: statistics.fmean(s[t] for s in sittings) for t in ITEM_TEXTS}

    @computed_field  # type: ignore[prop-decorator]
    @property
    def traits(self) -> dict[Trait, float]:
        """Trait scores (1-5) of the mean answers (equal to the mean of each sitting's scores)."""
        return trait_scores(self.item_means)

    def trait_std(self) -> dict[Trait, float]:
        """How much each trait score varied between sittings (sample std; 0 for one sitting)."""
        per_sitting = [a.traits() for a in self.administrations]
        if len(per_sitting) < 2:
            return {t: 0.0 for t in Trait}
        return {t: statistics.stdev(s[t] for s in per_sitting) for t in Trait}


def set_variability(results: Sequence[Bfi10Result]) -> float:
    """How varied a persona set is: the mean over traits of the sample std of the
    personas' trait scores (0 for fewer than two personas)."""
    if len(results) < 2:
        return 0.0
    return statistics.fmean(statistics.stdev(r.traits[t] for r in results) for t in Trait)


def most_varied(sets: Sequence[Sequence[Bfi10Result]]) -> int:
    """Index of the most varied set (the first of equals)."""
    if not sets:
        raise Bfi10Error("no persona sets to choose from")
    scores = [set_variability(s) for s in sets]
    return scores.index(max(scores))


# ---- asking --------------------------------------------------------------------------
class Bfi10Respondent(Protocol):
    """Whoever fills in the test for a persona."""

    def answer_bfi10(self, persona: Persona, questions: Sequence[str]) -> list[int]:
        """One answer (1-5) per question, in the order given."""
        ...


def bfi10_prompt(persona: Persona, questions: Sequence[str]) -> str:
    """The thesis's rating prompt (App. 6.2.1) in our words, with the items in the given order."""
    who = f"{persona.age}, {persona.gender.lower()}, {persona.occupation}: {persona.description}"
    lines = [
        f"Picture this person (age, gender, occupation, description): {who}",
        "Fill in the questionnaire below as this person would, rating each statement from 1 "
        "(disagree strongly) to 5 (agree strongly). Answer on one line with one digit per "
        "statement, in the order given, separated by spaces, for example: 5 1 4 2 3 3 1 5 2 4. "
        "Write only the digits.",
        "",
        "I see myself as someone who ...",
    ]
    lines += [f"- {q}" for q in questions]
    return "\n".join(lines)


_ENUMERATION = re.compile(r"^\s*(?:\d{1,2}\s*[.):]|[-*•])\s+(?=\S)", re.MULTILINE)


def parse_bfi10_reply(text: str, count: int = len(BFI10_ITEMS)) -> list[int]:
    """The *count* answers in *text*: digits separated by spaces or commas, or one per line
    (a leading ``1.`` numbering or a bullet is ignored)."""
    body = _ENUMERATION.sub("", text)
    numbers = [int(n) for n in re.findall(r"(?<![\d.])\d+(?![\d.])", body)]
    if len(numbers) != count:
        raise Bfi10Error(f"expected {count} answers ({LOW}-{HIGH}), found {len(numbers)} numbers in {text[:120]!r}")
    if any(not LOW <= n <= HIGH for n in numbers):
        raise Bfi10Error(f"answers must be {LOW}-{HIGH}, got {numbers}")
    return numbers


class ChatBfi10Respondent:
    """A chat model answering the thesis's prompt; each sitting is a fresh conversation.

    An unreadable reply is answered with what was wrong, up to *max_repairs* times."""

    def __init__(self, model: ChatModel, *, max_repairs: int = 2) -> None:
        self.model = model
        self.max_repairs = max_repairs

    def answer_bfi10(self, persona: Persona, questions: Sequence[str]) -> list[int]:
        messages = [ChatMessage.user(bfi10_prompt(persona, questions))]
        for attempt in range(self.max_repairs + 1):
            reply = self.model.complete(messages).text
            try:
                return parse_bfi10_reply(reply, len(questions))
            except Bfi10Error as exc:
                if attempt == self.max_repairs:
                    raise Bfi10Error(
                        f"{self.model.name} gave no readable BFI-10 answer for {persona.name}: {exc}"
                    ) from None
                messages += [
                    ChatMessage.assistant(reply),
                    ChatMessage.user(
                        f"I could not read that: {exc}. Answer with exactly {len(questions)} digits from "
                        f"{LOW} to {HIGH} on one line, separated by spaces, and nothing else."
                    ),
                ]
        raise AssertionError("unreachable")  # pragma: no cover


def administer_bfi10(
    respondent: Bfi10Respondent,
    persona: Persona,
    *,
    repeats: int = DEFAULT_REPEATS,
    rng: random.Random | None = None,
) -> Bfi10Result:
    """Give the test *repeats* times, each with the items in a new random order."""
    if repeats < 1:
        raise Bfi10Error(f"repeats must be 1 or more, got {repeats}")
    rng = rng or random.Random(f"bfi10:{persona.id}:{persona.name}")
    sittings: list[Bfi10Administration] = []
    for _ in range(repeats):
        order = list(ITEM_TEXTS)
        rng.shuffle(order)
        try:
            answers = respondent.answer_bfi10(persona, order)
        except ChatError as exc:
            raise Bfi10Error(f"BFI-10 for {persona.name}: {exc}") from None
        sittings.append(Bfi10Administration(questions_order=order, response=list(answers)))
    return Bfi10Result(administrations=sittings)


def describe_traits(result: Bfi10Result) -> str:
    """``extraversion 3.5, agreeableness 2.0, ...`` (1-5)."""
    return ", ".join(f"{t.value} {v:.1f}" for t, v in result.traits.items())
