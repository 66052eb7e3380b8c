"""What the goal planner shows a model: the task, few-shot examples, the environment, a schema.

The model fills a :class:`~leracs.planning.goal.Goal` (the LLM+P pattern). The
few-shot examples come from the instruction corpus's dev split (never the test split the
benchmark measures on): for each instruction the :data:`EXAMPLE_COUNT` dev lines whose
words overlap it most, so the model sees goals of the same kind. The reply schema is the
Goal schema narrowed to the environment: every object slot may only hold the marker ids
of objects that fit that slot (a container slot only containers, ...), and literal types
that no object of the environment can fill are left out. A grammar built from it (llama.cpp)
cannot name an absent object; replies from servers that ignore schemas are still checked.
"""

from __future__ import annotations

import copy
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

from leracs.planning import prompts
from leracs.planning.chat.base import ChatMessage, grammar_safe_schema
from leracs.planning.symbolic import Goal, goal_json_schema
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity, is_graspable
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment

#: Few-shot examples per request (each costs ~80-150 tokens). Chosen on the dev split.
EXAMPLE_COUNT = 4
#: The longest question the reply schema allows (keeps a looping small model short).
MAX_QUESTION_CHARS = 200
#: The most literals the reply schema allows (the corpus's longest goal has 6).
MAX_LITERALS = 12
#: The Goal's object slots (fields holding marker ids).
ID_SLOTS = frozenset({"object", "container", "support", "target", "holder"})
#: Reply keys, in the order the model writes them.
REPLY_KEYS = ("literals", "separate", "question")


@dataclass(frozen=True)
class GoalExample:
    """A worked example: an instruction in an environment and the goal it asks for."""

    instruction: str
    environment: Environment
    goal: Goal
    markers: MarkerMap | None = None

    @property
    def words(self) -> frozenset[str]:
        return _words(self.instruction)


def _words(text: str) -> frozenset[str]:
    return frozenset(re.findall(r"[a-z0-9]+", text.lower()))


@cache
def corpus_examples() -> tuple[GoalExample, ...]:
    """Every line of the corpus's dev split as an example (in its setting's layout)."""
    from leracs.planning.corpus import load_corpus
    from leracs.planning.corpus.judge import scene_of

    scenes: dict[tuple[str, int], tuple[Environment, MarkerMap]] = {}
    out = []
    for line in load_corpus("dev"):
        key = (line.setting, line.seed)
        if key not in scenes:
            scenes[key] = scene_of(line.setting, line.seed)
        environment, markers = scenes[key]
        out.append(GoalExample(line.instruction, environment, line.goal, markers))
    return tuple(out)


def pick_examples(
    instruction: str, environment: Environment, pool: Sequence[GoalExample], count: int = EXAMPLE_COUNT
) -> list[GoalExample]:
    """The *count* examples of *pool* most like *instruction*: shared words (Jaccard), then
    the same objects in the environment; ties keep the pool's order. One example per
    wording, none worded as *instruction* itself; the most alike comes last, next to the
    query."""
    words = _words(instruction)
    objects = frozenset(str(e) for e in environment.objects)

    def score(item: tuple[int, GoalExample]) -> tuple[float, float, int]:
        index, example = item
        union = words | example.words
        overlap = len(words & example.words) / len(union) if union else 0.0
        same_scene = 1.0 if frozenset(str(e) for e in example.environment.objects) == objects else 0.0
        return (-overlap, -same_scene, index)

    chosen: list[GoalExample] = []
    seen = {_wording(instruction)}
    for _, example in sorted(enumerate(pool), key=score):
        if len(chosen) == count:
            break
        if _wording(example.instruction) not in seen:
            seen.add(_wording(example.instruction))
            chosen.append(example)
    return chosen[::-1]


def _wording(text: str) -> tuple[str, ...]:
    return tuple(re.findall(r"[a-z0-9]+", text.lower()))


# ---- texts ------------------------------------------------------------------------------
def environment_text(environment: Environment, markers: MarkerMap | None = None) -> str:
    """One line per object with a marker: id, name, what it is for, where it is (its state,
    and its position in the robot's frame when the marker map has it)."""
    lines = []
    for entity in environment.objects:
        if entity.marker_id is None:
            continue
        parts = [_role(entity), _where(environment.state_of(entity))]
        info = markers.get(entity.marker_id) if markers is not None else None
        if info is not None:
            x_cm, y_cm = (float(v) * 100.0 for v in info.position_m[:2])
            parts.append(f"x {x_cm:.0f} cm, y {y_cm:+.0f} cm")
        lines.append(f'"{entity.marker_id}": {entity.name} ({"; ".join(p for p in parts if p)})')
    return "\n".join(lines)


def _where(state: State | None) -> str:
    if state is None:
        return ""
    if state.target is not None:
        target = state.target.name.replace("_", " ")
        if state.target.marker_id is not None:
            target += f' "{state.target.marker_id}"'
        preposition = "on" if state.kind is StateKind.ON_SOMETHING else "inside"
        return f"{preposition} the {target}"
    return {StateKind.INSIDE_HAND: "in the gripper"}.get(state.kind, state.kind.value.replace("_", " "))


def _role(entity: Entity) -> str:
    room = capacity(entity)
    if room is not None:
        return f"a container for {room}"
    if is_graspable(entity):
        return "can be picked up, stacked and pushed"
    return "stays in place"


def literal_types() -> str:
    """The literal types of the Goal schema, one line each: fields and meaning."""
    schema = goal_json_schema()
    lines = []
    for definition in _literal_defs(schema).values():
        props = definition["properties"]
        kind = props["type"]["const"]
        fields = ", ".join(name for name in props if name != "type")
        meaning = " ".join((definition.get("description") or "").split())
        meaning = meaning.split(". ")[0].rstrip(".") + "."
        lines.append(f'  - "{kind}" ({fields}): {meaning}')
    return "\n".join(lines)


def goal_reply(goal: Goal) -> str:
    """A goal as the model should write it (the reply keys only, compact JSON)."""
    data = goal.model_dump(mode="json", exclude_defaults=False)
    literals = [{k: v for k, v in literal.items() if v is not None} for literal in data["literals"]]
    reply = {"literals": literals, "separate": data["separate"], "question": data["question"]}
    return json.dumps(reply, ensure_ascii=False)


def query_text(environment: Environment, instruction: str, markers: MarkerMap | None = None) -> str:
    return prompts.render(
        "goal_2_query.txt",
        environment=environment_text(environment, markers),
        instruction=" ".join(instruction.split()),
    )


def messages(
    instruction: str,
    environment: Environment,
    examples: Sequence[GoalExample],
    markers: MarkerMap | None = None,
) -> list[ChatMessage]:
    """The conversation: the task and the examples as earlier turns, then the query.

    There is no system message: some chat formats (gemma's) drop or refuse it, so the task
    opens the first user turn.
    """
    task = prompts.render("goal_1_task.txt", literal_types=literal_types())
    out: list[ChatMessage] = []
    for number, example in enumerate(examples):
        query = query_text(example.environment, example.instruction, example.markers)
        out.append(ChatMessage.user(f"{task}\n\n{query}" if number == 0 else query))
        out.append(ChatMessage.assistant(goal_reply(example.goal)))
    query = query_text(environment, instruction, markers)
    out.append(ChatMessage.user(query if examples else f"{task}\n\n{query}"))
    return out


def repair_text(problem: str) -> str:
    return prompts.render("goal_repair.txt", problem=problem.strip().rstrip("."))


# ---- the reply schema -----------------------------------------------------------------
def _literal_defs(schema: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The literal definitions of the Goal schema, by definition name, in schema order."""
    items = schema["properties"]["literals"]["items"]
    refs = [option["$ref"].rsplit("/", 1)[-1] for option in items.get("oneOf") or items.get("anyOf") or []]
    return {name: schema["$defs"][name] for name in refs}


def _slot_ids(slot: str, environment: Environment) -> list[str]:
    out = []
    for entity in environment.objects:
        if entity.marker_id is None:
            continue
        fits = {
            "object": is_graspable(entity),
            "support": is_graspable(entity),
            "container": capacity(entity) is not None,
            "holder": entity.kind == "fuse_holder",
        }.get(slot, True)
        if fits:
            out.append(entity.marker_id)
    return out


def reply_schema(environment: Environment) -> dict[str, Any]:
    """The Goal schema narrowed to *environment* (see the module docstring).

    Every reply key is required, the literals' ``type`` comes first, and strings and lists
    have bounds, so a grammar built from it always ends. It is grammar-safe as it stands
    (bounded numbers are an ``enum`` grid, :func:`~leracs.planning.chat.base.grammar_safe_schema`),
    so what the grammar allows is what the schema allows.
    """
    schema = copy.deepcopy(goal_json_schema())
    defs = _literal_defs(schema)
    keep = []
    for name, definition in defs.items():
        props = definition["properties"]
        usable = True
        for slot, prop in props.items():
            if slot in ID_SLOTS:
                ids = _slot_ids(slot, environment)
                if not ids:
                    usable = False
                prop["items"] = {"type": "string", "enum": ids}
                prop["maxItems"] = max(1, len(ids))
        for prop in props.values():
            prop.pop("default", None)
            prop.pop("title", None)
        definition.pop("title", None)
        if usable:
            keep.append({"$ref": f"#/$defs/{name}"})
    for name in defs:
        if {"$ref": f"#/$defs/{name}"} not in keep:
            del schema["$defs"][name]
    every_id = _slot_ids("target", environment)
    schema["properties"] = {
        "literals": {"type": "array", "items": {"oneOf": keep}, "maxItems": MAX_LITERALS},
        "separate": {
            "type": "array",
            "items": {"type": "array", "items": {"type": "string", "enum": every_id}, "minItems": 2, "maxItems": 4},
            "maxItems": 3,
        },
        "question": {"type": "string", "maxLength": MAX_QUESTION_CHARS},
    }
    schema["required"] = list(REPLY_KEYS)
    schema["additionalProperties"] = False
    schema.pop("title", None)
    safe: dict[str, Any] = grammar_safe_schema(schema)
    return safe
