"""The prompt texts (package data) and how they are filled in.

The texts follow the structure of the thesis's prompts (App. 6.1), in our own words: a
role, the ROBOT ACTION LIST, the environment rules with the STATE LIST, the output
format, worked examples, and the query with the environment and the instruction. Each
set-up prompt is answered with :data:`ACKNOWLEDGEMENT`. Placeholders are written
``${name}`` (:class:`string.Template`), so the JSON braces in the texts need no escaping.
The action list is rendered from a :class:`~leracs.robot.registry.PrimitiveRegistry`,
the state list from :class:`~leracs.scene.entities.StateKind`: a newly registered
primitive or state appears in every prompt with no other change.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from string import Template
from typing import Any

from leracs.errors import LeracsError
from leracs.robot.registry import PrimitiveRegistry
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment


class PromptError(LeracsError):
    """A prompt file is missing or a placeholder has no value."""


#: What each state of the STATE LIST means, as the prompts explain it.
STATE_MEANINGS: dict[StateKind, str] = {
    StateKind.ON_SOMETHING: "the object stands on <something>",
    StateKind.INSIDE_SOMETHING: "the object lies inside <something> (a case or an open drawer)",
    StateKind.INSIDE_HAND: "the robot's gripper holds the object",
    StateKind.CLOSED: "the object (a drawer) is closed and can be opened",
    StateKind.OPEN: "the object (a drawer) is open",
}

#: The example environment shown in the environment prompts (thesis App. 6.1.2, corrected).
ENVIRONMENT_EXAMPLE = "example_environment.json"
#: The worked examples of the decomposer's fifth prompt, in order.
EXAMPLES = (
    "example_1_put_in_case.json",
    "example_2_push.json",
    "example_3_tower_and_hand_over.json",
    "example_4_question.json",
)


@cache
def text(name: str) -> str:
    """The prompt file *name* (without its final newline)."""
    try:
        return resources.files(__name__).joinpath(name).read_text(encoding="utf-8").rstrip("\n")
    except FileNotFoundError:
        raise PromptError(f"no prompt file {name!r} in {__name__}") from None


def render(name: str, **values: str) -> str:
    """Fill the ``${placeholders}`` of prompt file *name*; every placeholder needs a value."""
    try:
        return Template(text(name)).substitute(values)
    except KeyError as exc:
        raise PromptError(f"prompt {name} needs a value for ${{{exc.args[0]}}}") from None


def data(name: str) -> Any:
    """A JSON data file of the prompts (examples, the example environment)."""
    return json.loads(text(name))


def acknowledgement() -> str:
    return text("acknowledgement.txt")


def state_list() -> str:
    """The STATE LIST, one line per state."""
    lines = []
    for kind in StateKind:
        argument = "<something>" if kind.takes_target else ""
        meaning = STATE_MEANINGS.get(kind, kind.value.replace("_", " "))
        lines.append(f"- {kind.value}({argument}): {meaning}")
    return "\n".join(lines)


def action_list(registry: PrimitiveRegistry) -> str:
    """The ROBOT ACTION LIST rendered from *registry*."""
    return registry.action_list()


def environment_text(environment: Environment) -> str:
    """An environment as the prompts show it: the thesis dictionary as JSON."""
    return pretty_json(environment.to_thesis_dict())


def pretty_json(value: Any, indent: str = "") -> str:
    """JSON with one dictionary entry per line and lists of plain values on one line.

    Shorter than ``json.dumps(indent=2)`` (fewer tokens) and as easy to read.
    """
    inner = indent + "  "
    if isinstance(value, dict) and value:
        entries = [f"{inner}{json.dumps(k, ensure_ascii=False)}: {pretty_json(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(entries) + "\n" + indent + "}"
    if isinstance(value, list) and any(isinstance(v, dict | list) for v in value):
        return "[\n" + ",\n".join(inner + pretty_json(v, inner) for v in value) + "\n" + indent + "]"
    return json.dumps(value, ensure_ascii=False)


def _dict_text(value: Any) -> str:
    return pretty_json(value)


def examples_text() -> str:
    """The worked examples: for each, the input (environment + instruction) and the output."""
    blocks = []
    for number, name in enumerate(EXAMPLES, start=1):
        example = data(name)
        query = {"environment": example["environment"], "instruction": example["instruction"]}
        output = _dict_text(example["output"])
        blocks.append(f"Example {number}:\n- Input:\n{_dict_text(query)}\n- Output:\n{output}")
    return "\n\n".join(blocks)


def decomposer_setup(registry: PrimitiveRegistry) -> list[str]:
    """The five set-up prompts of task decomposition.

    Role, action list, environment rules, output format, examples (thesis Fig. 6b).
    """
    example = _dict_text(data(ENVIRONMENT_EXAMPLE))
    return [
        render("decomposer_1_role.txt"),
        render("decomposer_2_actions.txt", action_list=action_list(registry)),
        render("decomposer_3_environment.txt", state_list=state_list(), environment_example=example),
        render("decomposer_4_output.txt"),
        render("decomposer_5_examples.txt", examples=examples_text()),
    ]


def decomposer_query(environment: Environment, instruction: str) -> str:
    """The sixth prompt: the environment and the user's instruction."""
    return render(
        "decomposer_6_query.txt",
        environment=environment_text(environment),
        instruction=instruction.strip(),
    )


def decomposer_feedback(feedback: str) -> str:
    return render("decomposer_feedback.txt", feedback=feedback.strip())


def decomposer_repair(problem: str) -> str:
    return render("decomposer_repair.txt", problem=problem.strip())


def interpreter_setup() -> list[str]:
    """The set-up prompts of environment interpretation (role, format, example)."""
    example = _dict_text(data(ENVIRONMENT_EXAMPLE))
    return [
        render("interpreter_1_role.txt"),
        render("interpreter_2_format.txt", state_list=state_list()),
        render("interpreter_3_example.txt", environment_example=example),
    ]


def interpreter_query(marker_ids: list[str] | None = None, note: str = "") -> str:
    """The query sent with the image; *marker_ids* are the markers perception detected."""
    hint = ""
    if marker_ids:
        hint = " The camera detected the markers " + ", ".join(f'"{m}"' for m in marker_ids) + "."
    if note.strip():
        hint += " " + note.strip()
    return render("interpreter_4_query.txt", marker_hint=hint)


def interpreter_feedback(feedback: str) -> str:
    return render("interpreter_feedback.txt", feedback=feedback.strip())


def interpreter_repair(problem: str) -> str:
    return render("interpreter_repair.txt", problem=problem.strip())


def decomposer_system() -> str:
    return text("system.txt")


def interpreter_system() -> str:
    return text("interpreter_system.txt")
