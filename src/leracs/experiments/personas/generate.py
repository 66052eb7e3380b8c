"""Generating personas through a chat model, and choosing the most varied set.

:func:`generate_personas` asks any :class:`~leracs.planning.chat.base.ChatModel` for *n*
personas spread over the five categories (the thesis's prompt, App. 6.2.1, in our words),
as one JSON object (with a JSON schema where the server takes one), and validates them
into :class:`~leracs.experiments.personas.models.Persona`. A reply that is not readable,
or has the wrong number of personas or categories, is answered with what is wrong, up to
``max_repairs`` times. The thesis's own line format (``0001. Name (Type) - age, gender,
job - description``) is read too.

:func:`persona_set` makes several candidate sets (thesis: three), gives every persona the
BFI-10 (ten sittings, shuffled items) and keeps the set whose personas differ most
(:func:`~leracs.experiments.personas.bfi10.most_varied`). With no chat model the
candidates are the offline profile personas (:func:`~leracs.experiments.personas.profiles.profile_personas`)
answering from their category profiles.
"""

from __future__ import annotations

import json
import random
import re
from typing import Any

from pydantic import ValidationError

from leracs.errors import LeracsError
from leracs.experiments.personas.bfi10 import (
    DEFAULT_REPEATS,
    Bfi10Respondent,
    ChatBfi10Respondent,
    administer_bfi10,
    most_varied,
    set_variability,
)
from leracs.experiments.personas.models import (
    CATEGORY_LABELS,
    Persona,
    PersonaCategory,
    PersonaError,
    PersonaSet,
    category_counts,
    parse_category,
)
from leracs.planning.chat.base import ChatMessage, ChatModel, ReplyFormat
from leracs.scene import jsonish

#: The most personas one request asks for.
MAX_PERSONAS = 50


def persona_json_schema() -> dict[str, Any]:
    """The JSON schema of the reply: ``{"personas": [{name, type, age, gender, occupation, description}]}``."""
    types = [CATEGORY_LABELS[c] for c in PersonaCategory]
    person = {
        "type": "object",
        "properties": {
            "name": {"type": "string"},
            "type": {"type": "string", "enum": types},
            "age": {"type": "integer", "minimum": 3, "maximum": 110},
            "gender": {"type": "string"},
            "occupation": {"type": "string"},
            "description": {"type": "string"},
        },
        "required": ["name", "type", "age", "gender", "occupation", "description"],
        "additionalProperties": False,
    }
    return {
        "type": "object",
        "properties": {"personas": {"type": "array", "items": person}},
        "required": ["personas"],
        "additionalProperties": False,
    }


def persona_request(n: int) -> str:
    """The request for *n* personas (thesis App. 6.2.1 in our words)."""
    counts = category_counts(n)
    spread = ", ".join(f"{k} {CATEGORY_LABELS[c]}" + ("s" if k != 1 else "") for c, k in counts.items() if k)
    return (
        f"Give me {n} realistic and diverse personas with realistic names and realistic personality "
        "descriptions, each with an age, a gender and a profession, activity or job. Describe each persona "
        "in three brief sentences separated by semicolons.\n\n"
        "These personas are going to test a robotic system that uses AI: each of them will chat with the "
        f"robot. Of the {n} personas there must be exactly: {spread} (a cognitively limited person can be, "
        "for example, a child). Give every persona its type, using exactly one of these names: "
        + ", ".join(CATEGORY_LABELS[c] for c in PersonaCategory)
        + ".\n\nAnswer with one JSON object and nothing else: "
        '{"personas": [{"name": ..., "type": ..., "age": ..., "gender": ..., "occupation": ..., '
        '"description": ...}, ...]}'
    )


_LINE = re.compile(
    r"""^\s*(?:\#?\d{1,4}\s*[.):]?\s+)?          # 0001.
    (?P<name>[^()\[\]\-–—:]+?)\s*
    [(\[](?P<type>[^)\]]+)[)\]]\s*[-–—:]\s*     # (Saboteur) -
    (?P<age>\d{1,3})\s*,\s*(?P<gender>[^,]+?)\s*,\s*(?P<occupation>.+?)\s+[-–—]\s+
    (?P<description>.+?)\s*$""",
    re.VERBOSE,
)


def _from_lines(text: str) -> list[dict[str, Any]]:
    out = []
    for line in text.splitlines():
        match = _LINE.match(line.strip().strip("*"))
        if match:
            out.append({k: v.strip() for k, v in match.groupdict().items()})
    return out


def _json(text: str) -> Any:
    body = re.sub(r"^```(?:json)?\s*|\s*```$", "", text.strip())
    try:
        return json.loads(body)
    except json.JSONDecodeError:
        pass
    try:
        return jsonish.loads(body)
    except (ValueError, LeracsError):
        return None


def _items(text: str) -> list[Any]:
    if "{" in text or "[" in text:
        data = _json(text)
        if isinstance(data, dict):
            for key in ("personas", "persona", "people"):
                if isinstance(data.get(key), list):
                    return list(data[key])
            if all(isinstance(v, dict) for v in data.values()) and data:
                return [dict(v, id=k) for k, v in data.items()]  # the thesis's {"0015": {...}} form
        if isinstance(data, list):
            return data
    return _from_lines(text)


def parse_personas(text: str, source: str = "") -> list[Persona]:
    """Personas in *text* (JSON or the thesis's lines), numbered 0001... in order."""
    items = _items(text)
    if not items:
        raise PersonaError("no personas found in the reply; expected a JSON object {\"personas\": [...]}")
    personas: list[Persona] = []
    for index, item in enumerate(items, start=1):
        if not isinstance(item, dict):
            raise PersonaError(
                f"persona {index} is not an object with name, type, age, gender, occupation, description"
            )
        data = {str(k).lower(): v for k, v in item.items()}
        data.setdefault("type", data.pop("category", data.get("kind", "")))
        data.setdefault("occupation", data.pop("profession", data.pop("job", "")))
        data["id"] = f"{index:04d}"
        data["source"] = source
        data.pop("bfi10", None)
        try:
            personas.append(Persona.model_validate(data))
        except PersonaError as exc:
            raise PersonaError(f"persona {index}: {exc}") from None
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(str(p) for p in first.get("loc", ()))
            raise PersonaError(f"persona {index} ({data.get('name', '?')}): {where}: {first.get('msg')}") from None
    return personas


def count_problems(personas: list[Persona], n: int) -> list[str]:
    """What is wrong with the number of personas or their spread over the categories."""
    problems = []
    if len(personas) != n:
        problems.append(f"{len(personas)} personas instead of {n}")
    wanted = category_counts(n)
    for category, k in wanted.items():
        got = sum(p.category is category for p in personas)
        if got != k:
            problems.append(f"{got} of type {category.label} instead of {k}")
    return problems


def generate_personas(model: ChatModel, n: int, *, max_repairs: int = 2) -> list[Persona]:
    """*n* personas from *model*, spread over the five categories as :func:`category_counts` says."""
    if not 1 <= n <= MAX_PERSONAS:
        raise PersonaError(f"ask for 1 to {MAX_PERSONAS} personas at a time, not {n}")
    messages = [ChatMessage.user(persona_request(n))]
    reply_format = ReplyFormat.json_object("personas", persona_json_schema())
    for attempt in range(max_repairs + 1):
        reply = model.complete(messages, reply_format=reply_format)
        try:
            personas = parse_personas(reply.text, f"chat:{model.name}")
            problems = count_problems(personas, n)
            if problems:
                raise PersonaError("; ".join(problems))
            return personas
        except PersonaError as exc:
            if attempt == max_repairs:
                raise PersonaError(f"{model.name} gave no valid persona set: {exc}") from None
            messages += [
                ChatMessage.assistant(reply.text),
                ChatMessage.user(
                    f"That is not right: {exc}. Give the whole list again as one JSON object with exactly "
                    f"{n} personas and the types as asked."
                ),
            ]
    raise AssertionError("unreachable")  # pragma: no cover


def with_bfi10(
    personas: list[Persona], respondent: Bfi10Respondent, *, repeats: int = DEFAULT_REPEATS, seed: int = 0
) -> list[Persona]:
    """*personas* with their BFI-10 results (*repeats* sittings each, item order shuffled)."""
    out = []
    for p in personas:
        rng = random.Random(f"bfi10:{seed}:{p.id}:{p.name}")
        out.append(p.with_bfi10(administer_bfi10(respondent, p, repeats=repeats, rng=rng)))
    return out


def persona_set(
    n: int,
    *,
    model: ChatModel | None = None,
    sets: int = 3,
    repeats: int = DEFAULT_REPEATS,
    seed: int = 0,
    max_repairs: int = 2,
) -> PersonaSet:
    """The most varied of *sets* candidate sets of *n* personas, each with its BFI-10 result.

    With *model* the personas are generated and tested by the chat model; without, they are
    the offline profile personas, tested from their profiles (each candidate with its own
    answer noise)."""
    from leracs.experiments.personas.profiles import ProfileBfi10Respondent, profile_personas

    if sets < 1:
        raise PersonaError(f"sets must be 1 or more, got {sets}")
    candidates: list[list[Persona]] = []
    for index in range(sets):
        respondent: Bfi10Respondent
        if model is None:
            people = profile_personas(n)
            respondent = ProfileBfi10Respondent(seed=seed * 1000 + index)
        else:
            people = generate_personas(model, n, max_repairs=max_repairs)
            respondent = ChatBfi10Respondent(model, max_repairs=max_repairs)
        candidates.append(with_bfi10(people, respondent, repeats=repeats, seed=seed * 1000 + index))
    results = [[p.bfi10 for p in people if p.bfi10 is not None] for people in candidates]
    scores = [set_variability(r) for r in results]
    best = most_varied(results)
    source = f"chat:{model.name}" if model is not None else "profile"
    return PersonaSet(
        personas=candidates[best],
        source=source,
        variability=scores[best],
        candidates=scores,
    )


def personas_json(personas: list[Persona]) -> str:
    """The personas keyed by id as the thesis printed them (App. 6.2.2)."""
    return json.dumps({p.id: p.card() for p in personas}, indent=2, ensure_ascii=False)


__all__ = [
    "count_problems",
    "generate_personas",
    "parse_category",
    "parse_personas",
    "persona_json_schema",
    "persona_request",
    "persona_set",
    "personas_json",
    "with_bfi10",
]
