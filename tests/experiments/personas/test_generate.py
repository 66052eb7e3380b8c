"""Generating persona sets: the request, reading replies, repairs, BFI-10 and the most varied set."""

from __future__ import annotations

import json

import pytest

from leracs.experiments.personas.bfi10 import set_variability
from leracs.experiments.personas.generate import (
    count_problems,
    generate_personas,
    parse_personas,
    persona_json_schema,
    persona_request,
    persona_set,
)
from leracs.experiments.personas.models import CATEGORY_LABELS, PersonaCategory, PersonaError
from leracs.planning.chat.scripted import ScriptedChatModel

TYPES = [CATEGORY_LABELS[c] for c in PersonaCategory]


def persona_reply(n: int, *, skip_type: str | None = None) -> str:
    people = []
    for i in range(n):
        kind = TYPES[i % 5]
        if kind == skip_type:
            kind = TYPES[(i + 1) % 5]
        people.append({"name": f"Person {i + 1}", "type": kind, "age": 20 + i, "gender": "Female",
                       "occupation": "Tester", "description": "Curious; careful; friendly."})
    return json.dumps({"personas": people})


def test_request_and_schema() -> None:
    text = persona_request(7)
    assert "2 Saboteurs" in text and "1 Normally Generated Persona" in text
    schema = persona_json_schema()
    assert schema["properties"]["personas"]["items"]["properties"]["type"]["enum"] == TYPES


def test_thesis_line_format_is_read() -> None:
    text = (
        "0001. Malik Johnson (Saboteur) - 29, Male, Hacker - Likes loopholes; sceptical; provocative.\n"
        "0002. Chloe Graham (Cognitively Limited Person) - 8, Female, Pupil - Curious; happy; quick."
    )
    first, second = parse_personas(text)
    assert (first.id, first.name, first.category, first.age) == ("0001", "Malik Johnson", PersonaCategory.SABOTEUR, 29)
    assert second.category is PersonaCategory.CHILD and second.occupation == "Pupil"
    assert second.description == "Curious; happy; quick."


def test_thesis_keyed_json_is_read() -> None:
    text = json.dumps({"0015": {"name": "Michael Evans", "type": "Normally Generated Persona", "age": 36,
                                "gender": "Male", "occupation": "Project Manager", "description": "Practical."}})
    (persona,) = parse_personas(f"```json\n{text}\n```")
    assert persona.name == "Michael Evans" and persona.category is PersonaCategory.AVERAGE


def test_generation_repairs_a_wrong_spread() -> None:
    model = ScriptedChatModel([persona_reply(5, skip_type="Saboteur"), "not json at all", persona_reply(5)])
    personas = generate_personas(model, 5, max_repairs=2)
    assert [p.category for p in personas] == list(PersonaCategory)
    assert [p.id for p in personas] == ["0001", "0002", "0003", "0004", "0005"]
    assert all(p.source == "chat:scripted" for p in personas)
    first, second, third = model.requests
    assert first.reply_format is not None and first.reply_format.kind == "json"
    assert "0 of type Saboteur instead of 1" in second.messages[-1].content
    assert "no personas found" in third.messages[-1].content
    with pytest.raises(PersonaError, match="no valid persona set"):
        generate_personas(ScriptedChatModel([persona_reply(4)]), 5, max_repairs=0)


def test_count_problems() -> None:
    personas = parse_personas(persona_reply(5))
    assert count_problems(personas, 5) == []
    assert "5 personas instead of 6" in count_problems(personas, 6)


def test_offline_set_keeps_the_most_varied_candidate() -> None:
    chosen = persona_set(5, sets=3, repeats=2, seed=1)
    assert chosen.source == "profile" and len(chosen.personas) == 5
    assert len(chosen.candidates) == 3 and chosen.variability == max(chosen.candidates)
    results = [p.bfi10 for p in chosen.personas if p.bfi10 is not None]
    assert len(results) == 5 and all(len(r.administrations) == 2 for r in results)
    assert set_variability(results) == pytest.approx(chosen.variability)


def test_chat_set_generates_and_tests_every_persona() -> None:
    answers = ["3 3 3 3 3 3 3 3 3 3", "1 5 1 5 1 5 1 5 1 5"]
    # two candidate sets of 2 personas, each persona tested twice
    script = [persona_reply(2), *(answers[0],) * 4, persona_reply(2), answers[0], answers[1], answers[1], answers[0]]
    model = ScriptedChatModel(script)
    chosen = persona_set(2, model=model, sets=2, repeats=2, seed=0)
    assert model.remaining == 0
    assert chosen.candidates[0] == pytest.approx(0.0)  # identical answers: no spread
    assert chosen.candidates[1] > 0.0
    assert chosen.variability == chosen.candidates[1] and chosen.source == "chat:scripted"
