"""The BFI-10: trait scoring with reversed items, sittings, variability of a set, reading replies."""

from __future__ import annotations

import random

import pytest

from leracs.experiments.personas.bfi10 import (
    BFI10_ITEMS,
    ITEM_TEXTS,
    Bfi10Administration,
    Bfi10Error,
    Bfi10Result,
    ChatBfi10Respondent,
    Trait,
    administer_bfi10,
    bfi10_prompt,
    most_varied,
    parse_bfi10_reply,
    set_variability,
    trait_scores,
)
from leracs.experiments.personas.models import Persona
from leracs.planning.chat.scripted import ScriptedChatModel


def test_two_items_per_trait_one_reversed() -> None:
    assert len(BFI10_ITEMS) == 10
    for trait in Trait:
        items = [i for i in BFI10_ITEMS if i.trait is trait]
        assert len(items) == 2 and sorted(i.reversed for i in items) == [False, True]
    reversed_texts = {i.text for i in BFI10_ITEMS if i.reversed}
    assert reversed_texts == {
        "is reserved.", "tends to find fault with others.", "tends to be lazy.",
        "is relaxed, handles stress well.", "has few artistic interests.",
    }


def test_trait_scores_by_hand() -> None:
    # The thesis's example sitting (App. 6.2.2): "2 4 2 3 2 3 2 5 1 4" in its question order.
    sitting = Bfi10Administration(
        questions_order=[
            "is reserved.", "is generally trusting.", "is relaxed, handles stress well.", "gets nervous easily.",
            "has an active imagination.", "tends to find fault with others.", "is outgoing, sociable.",
            "does a thorough job.", "tends to be lazy.", "has few artistic interests.",
        ],
        response="2 4 2 3 2 3 2 5 1 4",
    )
    traits = sitting.traits()
    # extraversion: outgoing 2, reserved 2 -> (2 + (6-2)) / 2 = 3
    assert traits[Trait.EXTRAVERSION] == pytest.approx(3.0)
    # agreeableness: trusting 4, fault 3 -> (4 + 3) / 2 = 3.5
    assert traits[Trait.AGREEABLENESS] == pytest.approx(3.5)
    # conscientiousness: thorough 5, lazy 1 -> (5 + 5) / 2 = 5
    assert traits[Trait.CONSCIENTIOUSNESS] == pytest.approx(5.0)
    # neuroticism: nervous 3, relaxed 2 -> (3 + 4) / 2 = 3.5
    assert traits[Trait.NEUROTICISM] == pytest.approx(3.5)
    # openness: imagination 2, few artistic 4 -> (2 + 2) / 2 = 2
    assert traits[Trait.OPENNESS] == pytest.approx(2.0)


def test_result_is_the_mean_of_the_sittings() -> None:
    a = Bfi10Administration(questions_order=list(ITEM_TEXTS), response=[1] * 10)
    b = Bfi10Administration(questions_order=list(reversed(ITEM_TEXTS)), response=[5] * 10)
    result = Bfi10Result(administrations=[a, b])
    assert all(v == pytest.approx(3.0) for v in result.item_means.values())
    assert all(v == pytest.approx(3.0) for v in result.traits.values())
    # each sitting scores every trait 3 (x and 6-x average to 3): no spread between sittings
    assert all(v == pytest.approx(0.0) for v in result.trait_std().values())
    again = Bfi10Result.model_validate_json(result.model_dump_json())
    assert again.traits == result.traits


def test_invalid_sittings_are_refused() -> None:
    with pytest.raises(ValueError, match="each of the ten"):
        Bfi10Administration(questions_order=[*ITEM_TEXTS[:9], ITEM_TEXTS[0]], response=[3] * 10)
    with pytest.raises(ValueError, match="1-5"):
        Bfi10Administration(questions_order=list(ITEM_TEXTS), response=[3] * 9 + [6])
    with pytest.raises(Bfi10Error, match="missing"):
        trait_scores({ITEM_TEXTS[0]: 3.0})


def _uniform(level: int) -> Bfi10Result:
    """A persona whose straight items are *level* and reversed items 6 - level: every trait = level."""
    answers = [6 - level if i.reversed else level for i in BFI10_ITEMS]
    return Bfi10Result(administrations=[Bfi10Administration(questions_order=list(ITEM_TEXTS), response=answers)])


def test_set_variability_by_hand() -> None:
    # trait scores 1, 3, 5 on every trait: sample std = 2 on each, mean over traits = 2
    assert set_variability([_uniform(1), _uniform(3), _uniform(5)]) == pytest.approx(2.0)
    assert set_variability([_uniform(3), _uniform(3)]) == pytest.approx(0.0)
    assert set_variability([_uniform(2)]) == 0.0
    assert most_varied([[_uniform(3), _uniform(3)], [_uniform(1), _uniform(5)], [_uniform(2), _uniform(4)]]) == 1


@pytest.mark.parametrize(
    "text",
    ["5 1 4 2 3 3 1 5 2 4", "5,1,4,2,3,3,1,5,2,4", "1. 5\n2. 1\n3. 4\n4. 2\n5. 3\n6. 3\n7. 1\n8. 5\n9. 2\n10. 4",
     "- 5\n- 1\n- 4\n- 2\n- 3\n- 3\n- 1\n- 5\n- 2\n- 4"],
)
def test_replies_are_read(text: str) -> None:
    assert parse_bfi10_reply(text) == [5, 1, 4, 2, 3, 3, 1, 5, 2, 4]


@pytest.mark.parametrize("text", ["5 1 4", "5 1 4 2 3 3 1 5 2 7", "I would rather not say."])
def test_unreadable_replies_are_refused(text: str) -> None:
    with pytest.raises(Bfi10Error):
        parse_bfi10_reply(text)


def test_administration_shuffles_each_sitting(expert: Persona) -> None:
    class Echo:
        def __init__(self) -> None:
            self.orders: list[list[str]] = []

        def answer_bfi10(self, persona: Persona, questions: list[str]) -> list[int]:
            self.orders.append(list(questions))
            return [1 + ITEM_TEXTS.index(q) % 5 for q in questions]

    echo = Echo()
    result = administer_bfi10(echo, expert, repeats=10, rng=random.Random(3))
    assert len(result.administrations) == 10
    assert len({tuple(o) for o in echo.orders}) == 10  # a new order every sitting
    assert all(sorted(o) == sorted(ITEM_TEXTS) for o in echo.orders)
    # the answer follows the item, not its position: item means are the per-item answers
    assert result.item_means == {t: float(1 + ITEM_TEXTS.index(t) % 5) for t in ITEM_TEXTS}


def test_chat_respondent_repairs_an_unreadable_reply(expert: Persona) -> None:
    model = ScriptedChatModel(["Sure! Here you go: 5 1 4", "4 2 4 3 2 2 1 5 2 4"])
    answers = ChatBfi10Respondent(model).answer_bfi10(expert, list(ITEM_TEXTS))
    assert answers == [4, 2, 4, 3, 2, 2, 1, 5, 2, 4]
    first, second = model.requests
    prompt = first.messages[0].content
    assert expert.description in prompt and all(f"- {t}" in prompt for t in ITEM_TEXTS)
    assert "expected 10 answers" in second.messages[-1].content
    assert bfi10_prompt(expert, ITEM_TEXTS[::-1]).index(ITEM_TEXTS[-1]) < bfi10_prompt(
        expert, ITEM_TEXTS[::-1]
    ).index(ITEM_TEXTS[0])
