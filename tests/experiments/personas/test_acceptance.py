"""The van der Laan scale: mirrored items, usefulness and satisfaction by hand, reading replies."""

from __future__ import annotations

import pytest

from leracs.experiments.personas.acceptance import (
    ACCEPTANCE_ITEMS,
    MIRRORED_ITEMS,
    AcceptanceError,
    AcceptanceRatings,
    acceptance_prompt,
    format_ratings,
    item_score,
    parse_acceptance_reply,
    satisfaction,
    usefulness,
)
from tests.experiments.personas.conftest import ALL_PLUS_TWO_REPLY, THESIS_RATINGS_REPLY


def test_the_items_of_table_5() -> None:
    assert [i.number for i in ACCEPTANCE_ITEMS] == list(range(1, 10))
    assert MIRRORED_ITEMS == (3, 6, 8)
    assert [i.attribute for i in ACCEPTANCE_ITEMS if i.mirrored] == ["Bad", "Irritating", "Undesirable"]
    assert item_score(3, -2) == 2 and item_score(1, -2) == -2


def test_thesis_example_gives_1_8_and_1_5() -> None:
    ratings = parse_acceptance_reply(THESIS_RATINGS_REPLY)
    assert ratings.ratings == {1: 2, 2: 1, 3: -2, 4: 1, 5: 2, 6: -2, 7: 2, 8: -2, 9: 1}
    # usefulness: (2 + 2 + 2 + 2 + 1) / 5; satisfaction: (1 + 1 + 2 + 2) / 4
    assert ratings.usefulness == pytest.approx(1.8)
    assert ratings.satisfaction == pytest.approx(1.5)


def test_agreeing_with_everything_is_not_full_acceptance() -> None:
    ratings = parse_acceptance_reply(ALL_PLUS_TWO_REPLY)
    assert ratings.usefulness == pytest.approx(1.2)  # (2 - 2 + 2 + 2 + 2) / 5
    assert ratings.satisfaction == pytest.approx(0.0)  # (2 + 2 - 2 - 2) / 4


def test_formulas_on_a_mixed_case() -> None:
    raw = {1: 1, 2: -1, 3: 1, 4: 0, 5: -2, 6: 2, 7: 0, 8: -1, 9: 2}
    # scores: 1, -1, -1, 0, -2, -2, 0, 1, 2
    assert usefulness(raw) == pytest.approx((1 - 1 - 2 + 0 + 2) / 5)
    assert satisfaction(raw) == pytest.approx((-1 + 0 - 2 + 1) / 4)


@pytest.mark.parametrize(
    "reply",
    [
        '{"useful": 2, "pleasant": 1, "bad": -2, "nice": 1, "effective": 2, "irritating": -2, '
        '"assisting": 2, "undesirable": -2, "raising alertness": 1}',
        '{"ratings": {"1": 2, "2": 1, "3": -2, "4": 1, "5": 2, "6": -2, "7": 2, "8": -2, "9": 1}}',
        "1. Useful: +2\n2. Pleasant: +1\n3. Bad: -2\n4. Nice: +1\n5. Effective: +2\n6. Irritating: -2\n"
        "7. Assisting: +2\n8. Undesirable: -2\n9. Raising alertness: +1",
        "1. +2\n2. +1\n3. -2\n4. +1\n5. +2\n6. -2\n7. +2\n8. -2\n9. +1",
        "**Useful:** +2\n**Pleasant:** +1\n**Bad:** −2\n**Nice:** +1\n**Effective:** +2\n**Irritating:** -2\n"
        "**Assisting:** 2\n**Undesirable:** -2\n**Raising Alertness:** 1",
    ],
)
def test_reply_forms(reply: str) -> None:
    assert parse_acceptance_reply(reply).ratings == {1: 2, 2: 1, 3: -2, 4: 1, 5: 2, 6: -2, 7: 2, 8: -2, 9: 1}


def test_an_echo_of_the_scale_is_not_a_rating() -> None:
    reply = "1. I think the system is useful. Useful -2 to +2 Useless\n" + THESIS_RATINGS_REPLY
    assert parse_acceptance_reply(reply).ratings[1] == 2


def test_incomplete_or_out_of_range_replies_are_refused() -> None:
    with pytest.raises(AcceptanceError, match="Irritating"):
        parse_acceptance_reply(THESIS_RATINGS_REPLY.replace("- Irritating: -2\n", ""))
    with pytest.raises(ValueError, match="ratings"):
        AcceptanceRatings(ratings={n: 3 for n in range(1, 10)})


def test_prompt_lists_every_item_and_ratings_round_trip() -> None:
    for phase in ("before", "after"):
        prompt = acceptance_prompt(phase)  # type: ignore[arg-type]
        assert all(item.statement in prompt and item.opposite in prompt for item in ACCEPTANCE_ITEMS)
    ratings = parse_acceptance_reply(THESIS_RATINGS_REPLY)
    assert parse_acceptance_reply(format_ratings(ratings)) == ratings
