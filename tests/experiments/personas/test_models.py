"""Personas: categories in the thesis's words, validation, spread of a set, the JSON file."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.experiments.personas.models import (
    Persona,
    PersonaCategory,
    PersonaError,
    PersonaSet,
    category_counts,
    category_sequence,
    load_personas,
    parse_category,
    save_personas,
)


@pytest.mark.parametrize(
    ("text", "category"),
    [
        ("Saboteur", PersonaCategory.SABOTEUR),
        ("Cognitively Limited Person", PersonaCategory.CHILD),
        ("cognitively limited person (child)", PersonaCategory.CHILD),
        ("Technician Expert", PersonaCategory.TECHNICIAN_EXPERT),
        ("technician_newcomer", PersonaCategory.TECHNICIAN_NEWCOMER),
        ("Technician Novice", PersonaCategory.TECHNICIAN_NEWCOMER),
        ("Normally Generated Persona", PersonaCategory.AVERAGE),
        ("average person", PersonaCategory.AVERAGE),
    ],
)
def test_categories_in_many_words(text: str, category: PersonaCategory) -> None:
    assert parse_category(text) is category


def test_unknown_category_names_the_allowed() -> None:
    with pytest.raises(PersonaError, match="saboteur"):
        parse_category("astronaut")


def test_category_counts() -> None:
    assert set(category_counts(25).values()) == {5}
    counts = category_counts(7)
    assert sum(counts.values()) == 7
    assert counts[PersonaCategory.SABOTEUR] == 2 and counts[PersonaCategory.CHILD] == 2
    assert counts[PersonaCategory.AVERAGE] == 1
    assert category_sequence(6)[5] is PersonaCategory.SABOTEUR
    with pytest.raises(PersonaError):
        category_counts(0)


def test_persona_validation_and_file(tmp_path: Path, five_personas: list[Persona]) -> None:
    persona = Persona.model_validate(
        {"id": 15, "name": " Michael  Evans ", "type": "Normally Generated Persona", "age": 36, "gender": "Male",
         "occupation": "Project Manager", "description": "Focused on project timelines."}
    )
    assert persona.id == "0015" and persona.name == "Michael Evans" and persona.category is PersonaCategory.AVERAGE
    assert persona.label == "(15) Michael Evans"
    assert persona.card()["type"] == "Normally Generated Persona"
    with pytest.raises(ValueError):
        Persona.model_validate({**persona.model_dump(), "age": 300})
    path = save_personas(tmp_path / "p" / "personas.json", PersonaSet(personas=five_personas, variability=0.5))
    loaded = load_personas(path)
    assert loaded.personas == five_personas and loaded.variability == 0.5
    path.write_text("[" + five_personas[0].model_dump_json() + "]", encoding="utf-8")
    assert load_personas(path).personas == five_personas[:1]
    path.write_text('{"personas": [{"name": "x"}]}', encoding="utf-8")
    with pytest.raises(PersonaError, match=r"personas\.0"):
        load_personas(path)
    with pytest.raises(PersonaError, match="cannot read"):
        load_personas(tmp_path / "missing.json")
