"""The TaskPlan: the thesis's output dictionary of task decomposition (App. 6.1.3).

A plan is what the decomposer model returns for an instruction::

    {"task_cohesion": {"task_sequence": [...], "step_instructions": [...],
                       "object_name": [...]},
     "environment_before": {...}, "environment_after": {...},
     "instruction_summary": "...", "question": ""}

``task_sequence`` holds the primitive calls as the model wrote them (``pick("3")``); they
stay strings here, the robot layer's primitive registry reads them. :func:`parse_task_plan`
reads what models really send (fences, prose, labels, the thesis's escaped quotes,
Python-style quotes, ``'''`` or ``"`` delimiters, a reply that is one JSON string) and
the thesis's own misplaced keys; anything else is a :class:`PlanParseError` with a
one-line message. Defaults are filled for two keys only, whose absence loses nothing:
``question`` (``""``, the thesis's "leave this key empty if you understood") and
``object_name`` (``[]``, informational). Every other key is required, so a partial plan
(App. 9's, which has only a task sequence) is refused, naming the missing keys.

:func:`task_plan_json_schema` derives the JSON schema handed to a model for structured
output; :func:`write_schemas` writes it under ``schemas/``.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator
from pydantic.json_schema import SkipJsonSchema

from leracs.errors import LeracsError
from leracs.planning.goal import Goal, Intent
from leracs.scene import jsonish
from leracs.scene.entities import Entity
from leracs.scene.environment import Environment


class PlanParseError(LeracsError):
    """A reply or value that is not a task plan; the message says what is wrong."""


#: Keys of the output dictionary, in the thesis's order.
PLAN_KEYS = (
    "task_cohesion",
    "environment_before",
    "environment_after",
    "instruction_summary",
    "question",
)
#: Keys of ``task_cohesion``, in the thesis's order.
COHESION_KEYS = ("task_sequence", "step_instructions", "object_name")
#: Keys filled with a default when a reply leaves them out (or sends null).
OPTIONAL_KEYS = ("question", "task_cohesion.object_name")

#: The canonical entity string (``str(Entity)``), as a regular expression. It holds a
#: ``"``, so it is checked after parsing (by ``Entity.parse`` and ``State.parse``)
#: and never put into a schema: grammar engines such as llama.cpp's json_schema_to_gbnf
#: copy pattern characters into the grammar without JSON escaping, so a schema pattern
#: with a ``"`` makes every grammar-following reply invalid JSON.
ENTITY_PATTERN = r'<[a-z][a-z0-9_]*(\(marker_id:"[A-Za-z0-9]+"\))?>'
#: A state of the STATE LIST in canonical form, as a regular expression (checked after parsing).
STATE_PATTERN = (
    rf"((on_something|inside_something)\({ENTITY_PATTERN}\)|(inside_hand|open|closed)\(\))"
)

#: The folder of the generated schema files (package data).
SCHEMA_DIR = Path(__file__).resolve().parent / "schemas"
_SHAPE = (
    "a plan has task_cohesion {task_sequence, step_instructions, object_name}, "
    "environment_before, environment_after, instruction_summary, question"
)


class TaskCohesion(BaseModel):
    """The robot's actions, split up: one step instruction per primitive call."""

    model_config = ConfigDict(frozen=True)

    task_sequence: list[str] = Field(
        description='primitive calls from the ROBOT ACTION LIST, in order, e.g. pick("3")'
    )
    step_instructions: list[str] = Field(
        description="one plain-language explanation per entry of task_sequence, same length"
    )
    object_name: list[str] = Field(
        description='entity strings of the objects involved, e.g. <red_cube(marker_id:"3")>'
    )

    @field_validator("task_sequence", "step_instructions", mode="after")
    @classmethod
    def _strip(cls, value: list[str]) -> list[str]:
        return [item.strip() for item in value]

    @field_validator("object_name", mode="before")
    @classmethod
    def _entities(cls, value: Any) -> Any:
        if value is None:
            return []
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list):
            return value
        out: list[Any] = []
        for item in value:
            if not isinstance(item, str):
                out.append(item)
                continue
            try:
                out.append(str(Entity.parse(item)))
            except LeracsError as exc:
                raise PlanParseError(f"bad object_name: {exc}") from None
        return out

    @model_validator(mode="after")
    def _same_length(self) -> TaskCohesion:
        steps, words = len(self.task_sequence), len(self.step_instructions)
        if steps != words:
            raise PlanParseError(
                f"task_sequence and step_instructions lengths differ: {steps} vs {words}; "
                "give exactly one step instruction per action"
            )
        return self


class TaskPlan(BaseModel):
    """The output dictionary of task decomposition (thesis App. 6.1.3)."""

    model_config = ConfigDict(frozen=True)

    task_cohesion: TaskCohesion = Field(description="the robot's actions, split up")
    environment_before: Environment = Field(description="the environment before the manipulation")
    environment_after: Environment = Field(
        description="the predicted environment after the manipulation"
    )
    instruction_summary: str = Field(description="a brief summary of the instruction")
    question: str = Field(
        default="",
        description="a request to rephrase the instruction; empty when it was understood",
    )
    #: What the plan was made for, from a planner that plans goals (None from one that
    #: writes whole plans, such as the LLM decomposer); not part of the thesis's JSON.
    intent: SkipJsonSchema[Intent | None] = Field(default=None, exclude=True, repr=False)

    @model_validator(mode="before")
    @classmethod
    def _thesis_quirks(cls, value: Any) -> Any:
        if not isinstance(value, dict):
            return value
        return _normalise(value)

    # ---- writing ------------------------------------------------------------------
    def to_thesis_dict(self) -> dict[str, Any]:
        """The thesis's output dictionary of entity and state strings (as in out/demo/0.json)."""
        cohesion = self.task_cohesion
        return {
            "task_cohesion": {
                "task_sequence": list(cohesion.task_sequence),
                "step_instructions": list(cohesion.step_instructions),
                "object_name": list(cohesion.object_name),
            },
            "environment_before": self.environment_before.to_thesis_dict(),
            "environment_after": self.environment_after.to_thesis_dict(),
            "instruction_summary": self.instruction_summary,
            "question": self.question,
        }

    def dumps(self, indent: int | None = 2) -> str:
        """The thesis dictionary as JSON text (UTF-8, not ASCII-escaped)."""
        return json.dumps(self.to_thesis_dict(), indent=indent, ensure_ascii=False)

    @classmethod
    def loads(cls, text: str) -> TaskPlan:
        """Same as :func:`parse_task_plan`."""
        return parse_task_plan(text)

    # ---- queries ------------------------------------------------------------------
    @property
    def steps(self) -> list[tuple[str, str]]:
        """(primitive call, step instruction) pairs, in order."""
        return list(
            zip(self.task_cohesion.task_sequence, self.task_cohesion.step_instructions, strict=True)
        )

    @property
    def goal(self) -> Goal | None:
        """The Goal the plan was made for (None when its planner gave none)."""
        return None if self.intent is None else self.intent.goal

    def with_intent(self, intent: Intent | None) -> TaskPlan:
        """This plan, made for *intent*."""
        return self.model_copy(update={"intent": intent})

    @property
    def asks_user(self) -> bool:
        """True when the model asked the user to rephrase instead of (only) planning."""
        return bool(self.question.strip())


# ---- reading ----------------------------------------------------------------------
def parse_task_plan(text: str, report: jsonish.ParseReport | None = None) -> TaskPlan:
    """Read a model's reply into a TaskPlan; *report* collects what had to be forgiven.

    Raises :class:`PlanParseError` with a one-line message when the reply holds no
    dictionary, is truncated, misses keys, has lists of different lengths or a bad
    environment.
    """
    if not isinstance(text, str):
        raise PlanParseError(f"a reply must be text, got {type(text).__name__}")
    try:
        data = jsonish.loads(_unquote(text), report)
    except LeracsError as exc:
        raise PlanParseError(f"no task plan in the reply: {exc}") from None
    if not isinstance(data, dict):
        raise PlanParseError(f"a task plan must be a dictionary, got {type(data).__name__}")
    return plan_from_dict(data)


def plan_from_dict(data: dict[str, Any]) -> TaskPlan:
    """Validate an already decoded dictionary (e.g. from structured output) into a TaskPlan
    (a model's text never carries an intent: an ``intent`` key is dropped)."""
    try:
        if isinstance(data, dict) and "intent" in data:
            data = {k: v for k, v in data.items() if k != "intent"}
        return TaskPlan.model_validate(data)
    except PlanParseError:
        raise
    except LeracsError as exc:
        raise PlanParseError(f"bad plan: {exc}") from None
    except ValidationError as exc:
        raise PlanParseError(f"bad plan: {_first_error(exc)}; {_SHAPE}") from None


def _unquote(text: str) -> str:
    """The text inside a reply that is one JSON string literal: ``"{\\"task_cohesion\\": …}"``."""
    stripped = text.strip()
    if len(stripped) > 1 and stripped[0] == stripped[-1] == '"' and '\\"' in stripped:
        try:
            inner = json.loads(stripped)
        except json.JSONDecodeError:
            return text
        if isinstance(inner, str) and "{" in inner:
            return inner
    return text


def _normalise(raw: dict[str, Any]) -> dict[str, Any]:
    """Move the thesis's misplaced keys into place, fill the defaults, check the keys."""
    data = dict(raw)
    if "task_cohesion" not in data and len(data) == 1:
        (only,) = data.values()
        if isinstance(only, dict) and "task_cohesion" in only:
            data = dict(only)  # a wrapper such as {"dictionary": {...}}
    cohesion = data.get("task_cohesion")
    if cohesion is None and "task_sequence" in data:
        cohesion = {key: data.pop(key) for key in COHESION_KEYS if key in data}
    if isinstance(cohesion, dict):
        cohesion = dict(cohesion)
        # Example 2 gives object_name at the top level; Fig. 17 gives the summary and the
        # question inside task_cohesion; the inner one yields to a top-level one.
        if "object_name" in data:
            top = data.pop("object_name")
            cohesion.setdefault("object_name", top)
        for key in ("environment_before", "environment_after", "instruction_summary", "question"):
            if key in cohesion:
                inner = cohesion.pop(key)
                data.setdefault(key, inner)
        data["task_cohesion"] = cohesion
    if data.get("question") is None:
        data["question"] = ""
    if isinstance(cohesion, dict) and cohesion.get("object_name") is None:
        cohesion["object_name"] = []
    missing = [key for key in PLAN_KEYS if key not in data]
    if isinstance(cohesion, dict):
        missing += [f"task_cohesion.{key}" for key in COHESION_KEYS if key not in cohesion]
    if missing:
        keys = "key" if len(missing) == 1 else "keys"
        raise PlanParseError(f"the plan is missing {keys} {', '.join(missing)}; {_SHAPE}")
    if not isinstance(cohesion, dict | TaskCohesion):
        raise PlanParseError(
            f"task_cohesion must be a dictionary, got {type(cohesion).__name__}; {_SHAPE}"
        )
    for key in ("environment_before", "environment_after"):
        data[key] = _environment(key, data[key])
    return data


def _environment(key: str, value: Any) -> Environment:
    if isinstance(value, Environment):
        return value
    try:
        if isinstance(value, str):
            return Environment.loads(value)
        if isinstance(value, dict):
            return Environment.model_validate(_state_pairs_to_maps(value))
    except LeracsError as exc:
        raise PlanParseError(f"bad {key}: {exc}") from None
    except ValidationError as exc:
        raise PlanParseError(f"bad {key}: {_first_error(exc)}") from None
    raise PlanParseError(
        f"bad {key}: expected an environment dictionary, got {type(value).__name__}"
    )


def _state_pairs_to_maps(env: dict[str, Any]) -> dict[str, Any]:
    """Turn the strict schema's ``[{"entity": e, "state": s}]`` lists into ``{e: s}`` maps."""
    out = dict(env)
    for key in ("asset_states", "object_states"):
        value = out.get(key)
        if (
            isinstance(value, list)
            and value
            and all(isinstance(item, dict) and set(item) == {"entity", "state"} for item in value)
        ):
            out[key] = {item["entity"]: item["state"] for item in value}
    return out


def _first_error(exc: ValidationError) -> str:
    first = exc.errors()[0]
    where = ".".join(str(p) for p in first.get("loc", ()))
    return f"{where}: {first.get('msg')}" if where else str(first.get("msg"))


# ---- JSON schema ------------------------------------------------------------------
_ENTITY_DESCRIPTION = (
    'an entity name: <name> or <name(marker_id:"N")>, e.g. <red_cube(marker_id:"3")>'
)
_STATE_DESCRIPTION = (
    "one state of the STATE LIST: on_something(<entity>), inside_something(<entity>), "
    "inside_hand(), open(), closed()"
)


def task_plan_json_schema(*, strict: bool = False) -> dict[str, Any]:
    """The JSON schema of a TaskPlan's thesis dictionary, for structured output.

    Derived from the pydantic model's serialization schema, with every ``$ref``
    inlined, every property required and ``additionalProperties: false`` on every
    object with fixed properties. Entity and state strings carry no ``pattern`` (their
    canonical form holds a ``"``, which grammar engines mishandle, see
    :data:`ENTITY_PATTERN`); the parser checks them after decoding. The states are maps from entity string to state
    string, as in the thesis; such maps are outside OpenAI's ``strict`` mode, so
    ``strict=True`` gives lists of ``{"entity": ..., "state": ...}`` instead
    (:func:`parse_task_plan` reads both).
    """
    raw = TaskPlan.model_json_schema(mode="serialization")
    defs = raw.pop("$defs", {})
    defs["Entity"] = {"type": "string", "description": _ENTITY_DESCRIPTION}
    defs["State"] = {"type": "string", "description": _STATE_DESCRIPTION}
    schema = _inline(raw, defs)
    _close(schema)
    object_name = schema["properties"]["task_cohesion"]["properties"]["object_name"]
    object_name["items"] = copy.deepcopy(defs["Entity"])
    if strict:
        for env_key in ("environment_before", "environment_after"):
            env = schema["properties"][env_key]
            for key in ("asset_states", "object_states"):
                env["properties"][key] = _pairs_schema(env["properties"][key])
    return schema


def task_plan_response_format(*, strict: bool = False) -> dict[str, Any]:
    """An OpenAI-style ``response_format`` asking for a TaskPlan."""
    return {
        "type": "json_schema",
        "json_schema": {
            "name": "task_plan",
            "strict": strict,
            "schema": task_plan_json_schema(strict=strict),
        },
    }


def _inline(node: Any, defs: dict[str, Any]) -> Any:
    if isinstance(node, list):
        return [_inline(item, defs) for item in node]
    if not isinstance(node, dict):
        return node
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        merged = {**_inline(copy.deepcopy(defs[name]), defs)}
        merged.update({k: _inline(v, defs) for k, v in node.items() if k != "$ref"})
        return merged
    return {key: _inline(value, defs) for key, value in node.items()}


def _close(node: Any) -> None:
    """Require every property, forbid extra ones, drop defaults (recursively, in place)."""
    if isinstance(node, list):
        for item in node:
            _close(item)
        return
    if not isinstance(node, dict):
        return
    node.pop("default", None)
    if node.get("type") == "object" and "properties" in node:
        node["required"] = list(node["properties"])
        node["additionalProperties"] = False
    for value in node.values():
        _close(value)


def _pairs_schema(map_schema: dict[str, Any]) -> dict[str, Any]:
    entity = {"type": "string", "description": _ENTITY_DESCRIPTION}
    return {
        "type": "array",
        "title": map_schema.get("title", "States"),
        "description": "the state of each entity, one entry per entity",
        "items": {
            "type": "object",
            "properties": {"entity": entity, "state": map_schema["additionalProperties"]},
            "required": ["entity", "state"],
            "additionalProperties": False,
        },
    }


#: The generated schema files: file name -> function giving the schema.
SCHEMAS: dict[str, Callable[[], dict[str, Any]]] = {
    "task_plan.schema.json": lambda: task_plan_json_schema(strict=False),
    "task_plan.strict.schema.json": lambda: task_plan_json_schema(strict=True),
}
#: The command that regenerates the schema files.
REGENERATE_COMMAND = (
    '.venv/bin/python -c "from leracs.planning import write_schemas; write_schemas()"'
)


def schema_text(name: str) -> str:
    """The text of the generated schema file *name* (see :data:`SCHEMAS`)."""
    if name not in SCHEMAS:
        raise PlanParseError(f"unknown schema {name!r}; known: {', '.join(SCHEMAS)}")
    return json.dumps(SCHEMAS[name](), indent=2, ensure_ascii=False) + "\n"


def write_schemas(directory: Path | None = None) -> list[Path]:
    """Write every schema of :data:`SCHEMAS` into *directory* (default: the package's schemas/)."""
    target = SCHEMA_DIR if directory is None else Path(directory)
    target.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for name in SCHEMAS:
        path = target / name
        path.write_text(schema_text(name), encoding="utf-8")
        written.append(path)
    return written
