"""Personas: simulated users of the AI persona experiment (thesis Sec. 2.2.2, Fig. 10).

A :class:`Persona` has the thesis's fields (name, type, age, gender, occupation, a short
description) and, once tested, its BFI-10 result. The type is one of five
:class:`PersonaCategory` values; :func:`parse_category` also reads the wordings the
thesis's prompts and models use ("Cognitively Limited Person", "Normally Generated
Persona", "child", ...). A set of personas is saved as one JSON file
(:func:`save_personas`, :func:`load_personas`).
"""

from __future__ import annotations

import re
from enum import StrEnum
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from leracs.errors import LeracsError, read_json_file
from leracs.experiments.personas.bfi10 import Bfi10Result


class PersonaError(LeracsError):
    """A persona or persona file that cannot be read or is not valid."""


class PersonaCategory(StrEnum):
    """The five kinds of persona of thesis Fig. 10, in the thesis's order."""

    SABOTEUR = "saboteur"
    CHILD = "child"
    TECHNICIAN_EXPERT = "technician_expert"
    TECHNICIAN_NEWCOMER = "technician_newcomer"
    AVERAGE = "average"

    @property
    def label(self) -> str:
        """The thesis's name of the category."""
        return CATEGORY_LABELS[self]


CATEGORY_LABELS: dict[PersonaCategory, str] = {
    PersonaCategory.SABOTEUR: "Saboteur",
    PersonaCategory.CHILD: "Cognitively Limited Person",
    PersonaCategory.TECHNICIAN_EXPERT: "Technician Expert",
    PersonaCategory.TECHNICIAN_NEWCOMER: "Technician Newcomer",
    PersonaCategory.AVERAGE: "Normally Generated Persona",
}

#: Words that name a category, reduced to lower-case letters (checked in this order).
_CATEGORY_WORDS: tuple[tuple[str, PersonaCategory], ...] = (
    ("saboteur", PersonaCategory.SABOTEUR),
    ("malicious", PersonaCategory.SABOTEUR),
    ("troll", PersonaCategory.SABOTEUR),
    ("cognitivelylimited", PersonaCategory.CHILD),
    ("cognitive", PersonaCategory.CHILD),
    ("child", PersonaCategory.CHILD),
    ("kid", PersonaCategory.CHILD),
    ("technicianexpert", PersonaCategory.TECHNICIAN_EXPERT),
    ("expert", PersonaCategory.TECHNICIAN_EXPERT),
    ("newcomer", PersonaCategory.TECHNICIAN_NEWCOMER),
    ("novice", PersonaCategory.TECHNICIAN_NEWCOMER),
    ("beginner", PersonaCategory.TECHNICIAN_NEWCOMER),
    ("trainee", PersonaCategory.TECHNICIAN_NEWCOMER),
    ("normallygenerated", PersonaCategory.AVERAGE),
    ("normal", PersonaCategory.AVERAGE),
    ("average", PersonaCategory.AVERAGE),
    ("typical", PersonaCategory.AVERAGE),
    ("dummy", PersonaCategory.AVERAGE),
    ("general", PersonaCategory.AVERAGE),
)


def parse_category(text: str | PersonaCategory) -> PersonaCategory:
    """The category *text* names; raises :class:`PersonaError` listing the allowed ones."""
    if isinstance(text, PersonaCategory):
        return text
    squashed = re.sub(r"[^a-z]", "", str(text).lower())
    if squashed in {c.value.replace("_", "") for c in PersonaCategory}:
        return next(c for c in PersonaCategory if c.value.replace("_", "") == squashed)
    for word, category in _CATEGORY_WORDS:
        if word in squashed:
            return category
    allowed = ", ".join(f"{c.value} ({c.label})" for c in PersonaCategory)
    raise PersonaError(f"unknown persona type {text!r}; allowed: {allowed}")


def category_counts(n: int) -> dict[PersonaCategory, int]:
    """How many personas of each category a set of *n* has: as even as possible, the
    categories earlier in the thesis's order taking the remainder."""
    if n < 1:
        raise PersonaError(f"a persona set needs at least 1 persona, got {n}")
    base, extra = divmod(n, len(PersonaCategory))
    return {c: base + (1 if i < extra else 0) for i, c in enumerate(PersonaCategory)}


def category_sequence(n: int) -> list[PersonaCategory]:
    """Categories of an *n*-persona set in round-robin order (saboteur, child, ...)."""
    order = list(PersonaCategory)
    return [order[i % len(order)] for i in range(n)]


class Persona(BaseModel):
    """One simulated user; ``id`` is the thesis's four-digit number (``"0001"``)."""

    model_config = ConfigDict(frozen=True, extra="ignore", populate_by_name=True)

    id: str = Field(pattern=r"^\d{1,6}$")
    name: str = Field(min_length=1, max_length=80)
    category: PersonaCategory = Field(alias="type")
    age: int = Field(ge=3, le=110)
    gender: str = Field(min_length=1, max_length=40)
    occupation: str = Field(min_length=1, max_length=120)
    description: str = Field(min_length=1, max_length=600)
    bfi10: Bfi10Result | None = None
    source: str = Field(default="", description="who made it: 'profile' or 'chat:<model name>'")

    @field_validator("category", mode="before")
    @classmethod
    def _category(cls, value: Any) -> PersonaCategory:
        return parse_category(value)

    @field_validator("id", mode="before")
    @classmethod
    def _id(cls, value: Any) -> str:
        text = str(value).strip()
        return text.zfill(4) if text.isdigit() else text

    @field_validator("name", "gender", "occupation", "description", mode="before")
    @classmethod
    def _strip(cls, value: Any) -> Any:
        return " ".join(value.split()) if isinstance(value, str) else value

    @property
    def label(self) -> str:
        """``(1) Malik Johnson`` as thesis Table 4 lists personas."""
        return f"({int(self.id)}) {self.name}" if self.id.isdigit() else self.name

    def card(self) -> dict[str, Any]:
        """The persona as the thesis shows it to the model (App. 6.2.2): type as its label."""
        return {
            "name": self.name,
            "type": self.category.label,
            "age": self.age,
            "gender": self.gender,
            "occupation": self.occupation,
            "description": self.description,
        }

    def with_bfi10(self, result: Bfi10Result) -> Persona:
        return self.model_copy(update={"bfi10": result})


class PersonaSet(BaseModel):
    """What a persona file holds: the personas, and how they were chosen."""

    model_config = ConfigDict(frozen=True)

    personas: list[Persona]
    source: str = ""
    variability: float | None = Field(default=None, description="mean per-trait BFI-10 std of the set")
    candidates: list[float] = Field(
        default_factory=list, description="variability of every candidate set; the chosen one is the largest"
    )


def save_personas(path: Path, personas: PersonaSet | list[Persona]) -> Path:
    """Write *personas* as JSON (UTF-8, indented) to *path*, creating its folder."""
    data = personas if isinstance(personas, PersonaSet) else PersonaSet(personas=list(personas))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(data.model_dump_json(indent=2, by_alias=False) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


def load_personas(path: Path) -> PersonaSet:
    """Read a persona file written by :func:`save_personas` (or a bare JSON list of personas)."""
    raw = read_json_file(path, "persona file", PersonaError)
    if isinstance(raw, list):
        raw = {"personas": raw}
    try:
        return PersonaSet.model_validate(raw)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        raise PersonaError(f"persona file {path}: {where}: {first.get('msg')}") from None
