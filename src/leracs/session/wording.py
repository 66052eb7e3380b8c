"""Messages for people: the one formatter the web page and the terminal show the chat through.

The session writes what it knows (``step 4 pick("0") failed: collision — the arm was
blocked by obj_yellow_rectangle_5 ... during the move to (0.636, -0.170, 0.083) m``, or
``<red_cube(marker_id:"3")>: expected inside_hand(), observed inside_something(...)``);
:func:`for_people` rewrites such text the way a person reads it: objects by the names the
environment table shows ("the yellow rectangle"), states in words ("in the red case"),
steps by what they do ("picking up the green rectangle"), without simulator body names,
raw predicates or coordinates. The original text stays in the turn's ``data["details"]``.

The page (``medium="page"``) also words the prompts with its buttons (Approve, Execute,
Snapshot) where the terminal's speak of keys (an empty line approves, ``q`` quits).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Literal

from leracs.scene.environment import Environment
from leracs.session.events import Role, StepEventModel, Turn, TurnKind

Medium = Literal["page", "terminal"]

#: Turn kinds whose text is a sentence for people (plans and environments are shown as
#: tables and lists, their text is the raw JSON or the numbered calls).
_WORDED = {TurnKind.TEXT, TurnKind.ERROR, TurnKind.OUTCOME, TurnKind.QUESTION, TurnKind.IMAGE}

_ENTITY = re.compile(r'<([a-z0-9_]+)(?:\(marker_id:"([^"]*)"\))?>')
_BODY = re.compile(r"\bobj_([a-z0-9_]+?)(?:_(\d+))?\b")
_ROBOT_BODY = re.compile(r"\b(?:fr3_)?link\d\b|\b(?:left|right)_finger\b")
_QUOTED_MARKER = re.compile(r'\bmarker "([^"]+)"')
_PREDICATE = re.compile(r"\b(on_something|inside_something|inside_hand|open|closed)\(([^()]*)\)")
_COORDS = r"\(\s*-?\d+(?:\.\d+)?(?:\s*,\s*-?\d+(?:\.\d+)?)+\s*\)\s*m\b"
_AT_COORDS = re.compile(r"\s*\b(?:at|to|near|from)\s+" + _COORDS)
_BARE_COORDS = re.compile(r"\s*" + _COORDS)
_MILLIMETRES = re.compile(r"\s*\([^()]*\b\d+(?:\.\d+)?\s*mm\b[^()]*\)")
_CALL = re.compile(r"\b([a-z][a-z0-9_]*)\(((?:\"[^\"]*\"(?:\s*,\s*)?|[^()\"]*)*)\)")
#: A primitive call on a marker (or the gripper) anywhere in a sentence: said as what it does.
_KNOWN_CALL = re.compile(r'\b(pick|place|push|move_to_marker|grasp)\(("(?:\d+|open|close)"(?:\s*,\s*[^()]*)?)\)')
_STEP_FAILED = re.compile(r"\b(failed|cancelled)(?: \(([a-z_]+)\))?:\s*(?:([a-z_]+) —\s*)?(?=(.?))")

#: What a failure reason means, where the step's own message says nothing.
REASONS: dict[str, str] = {
    "collision": "the arm was blocked",
    "grasp_failed": "the gripper closed on nothing",
    "dropped": "the object slipped out of the hand",
    "moved": "an object was not where the plan expected it",
    "push_missed": "the push did not move the object where it should go",
    "unknown_marker": "a marker the step needs was not found",
    "hand_empty": "the hand was empty",
    "hand_full": "the hand was already holding something",
    "unreachable": "the arm cannot reach that spot",
    "outside_workspace": "that spot is outside the arm's workspace",
    "timeout": "the robot did not answer in time",
    "connection_lost": "the connection to the robot was lost",
    "reflex": "the robot stopped itself (a safety reflex)",
    "robot_error": "the robot reported an error",
    "cancelled": "you cancelled the execution",
}

#: How a step reads, by primitive; ``{0}`` is the words for its first argument.
_STEP_WORDS: dict[str, str] = {
    "move_to_marker": "moving to {0}",
    "pick": "picking up {0}",
    "place": "putting it down on {0}",
    "push": "pushing {0}",
    "all_update": "looking at the markers",
    "init_constraints": "preparing the constraints",
}


def object_words(name: str, marker_id: str | None = None, names: Mapping[str, str] | None = None) -> str:
    """How the page's environment table names an object: "the green rectangle"
    (with its marker where two objects share the name)."""
    if marker_id is not None and names and marker_id in names:
        return names[marker_id]
    return "the " + name.replace("_", " ")


def names_of(environment: Environment | None) -> dict[str, str]:
    """Marker id -> the object's words in *environment* ("the red cube", or
    "the red cube (marker 3)" when another object has the same name)."""
    if environment is None:
        return {}
    out: dict[str, str] = {}
    for entity in environment.objects:
        if entity.marker_id is None:
            continue
        words = "the " + entity.name.replace("_", " ")
        if sum(1 for o in environment.objects if o.name == entity.name) > 1:
            words += f" (marker {entity.marker_id})"
        out[entity.marker_id] = words
    return out


def state_words(predicate: str, argument: str) -> str:
    """A state in words; *argument* is already in words ("the red case")."""
    if predicate == "inside_hand":
        return "in the hand"
    if predicate == "inside_something":
        return f"in {argument}"
    if predicate == "on_something":
        return f"on {argument}"
    return predicate  # open, closed


def _call_words(name: str, args: str, names: Mapping[str, str]) -> str | None:
    first = re.match(r'\s*"([^"]*)"', args)
    subject = names.get(first.group(1), f"marker {first.group(1)}") if first else ""
    if name == "grasp":
        return "closing the gripper" if "close" in args else "opening the gripper"
    if name in _STEP_WORDS:
        return _STEP_WORDS[name].format(subject or "it")
    if "_" in name or first:
        return name.replace("_", " ") + (f" {subject}" if subject else "")
    return None


def for_people(text: str, names: Mapping[str, str] | None = None) -> str:
    """*text* without internal names, raw predicates or coordinates (see the module doc)."""
    known = names or {}
    out = _ENTITY.sub(lambda m: object_words(m.group(1), m.group(2), known), text)
    out = _BODY.sub(lambda m: object_words(m.group(1), m.group(2), known), out)
    out = _ROBOT_BODY.sub("the arm", out)
    out = _QUOTED_MARKER.sub(lambda m: known.get(m.group(1), f"marker {m.group(1)}"), out)
    for _ in range(3):  # states nest: on_something(inside_something(...)) does not occur, but targets do
        out = _PREDICATE.sub(lambda m: state_words(m.group(1), m.group(2).strip()), out)
    out = re.sub(r"expected ([^,;]+), observed ([^;.]+)", r"should be \1 but is \2", out)
    out = re.sub(r"(the [a-z ]+(?: \(marker \d+\))?): should be", r"\1 should be", out)
    out = re.sub(r"\bis missing\b", "was not seen", out)
    out = re.sub(r"\bis not expected\b", "was not expected there", out)
    out = _AT_COORDS.sub("", out)
    out = _BARE_COORDS.sub("", out)
    out = _MILLIMETRES.sub("", out)
    out = re.sub(
        r"\bstep (\d+) " + _CALL.pattern,
        lambda m: _step(m, known),
        out,
    )
    out = _STEP_FAILED.sub(_failed, out)
    out = _KNOWN_CALL.sub(lambda m: _call_words(m.group(1), m.group(2), known) or m.group(0), out)
    out = re.sub(r"\b(the|a) (held|same|other) the\b", r"\1 \2", out)
    out = re.sub(r"\.\s*;", ";", out)
    out = re.sub(r"\s{2,}", " ", out).replace(" ,", ",").replace(" .", ".").strip()
    return out[:1].upper() + out[1:]


def _step(match: re.Match[str], names: Mapping[str, str]) -> str:
    words = _call_words(match.group(2), match.group(3), names)
    return f"step {match.group(1)}" + (f" ({words})" if words else "")


def _failed(match: re.Match[str]) -> str:
    status, reason = match.group(1), match.group(2) or match.group(3) or ""
    if match.group(4) in ("", ";", ".") and reason:
        return f"{status}: {REASONS.get(reason, reason.replace('_', ' '))}"
    return f"{status}: "


# ---- prompts in the page's words -----------------------------------------------------------
def _page_prompts() -> dict[str, str]:
    from leracs.session import chat, execution

    return {
        chat.PROMPT_ENVIRONMENT: (
            "Is this what is on the table? Correct it in the table or type a correction and press Send; "
            "press Approve when it is right. You may also type your instruction straight away."
        ),
        chat.PROMPT_INSTRUCTION: "Environment approved. Type what the robot should do and press Send.",
        chat.PROMPT_PLAN: "Type feedback on the plan and press Send, or press Approve.",
        execution.PROMPT_NEXT: "Type the next instruction, or press Snapshot to look at the table again.",
    }


_PAGE_PHRASES: list[tuple[re.Pattern[str], str]] = [
    (re.compile(r"Plan approved and saved as \S+?\. Ready to execute\."), "Plan approved. Press Execute to run it."),
    (re.compile(r"press Enter to approve and execute it", re.I), "press Approve and then Execute"),
    (re.compile(r"press Enter to approve", re.I), "press Approve"),
    (re.compile(r"Take a new snapshot or give a new instruction"), "Press Snapshot, or type a new instruction"),
    (re.compile(r"take a new snapshot", re.I), "press Snapshot"),
    (re.compile(r"Rephrase the instruction as feedback, or give a new one\."), "Say it in other words and press Send."),
]


def prompt_words(text: str, medium: Medium) -> str:
    """*text* with its prompts in the words of *medium* (the page: buttons, not keys)."""
    if medium != "page":
        return text
    prompts = _page_prompts()
    if text in prompts:
        return prompts[text]
    for pattern, words in _PAGE_PHRASES:
        text = pattern.sub(words, text)
    return text


def turn_for_people(turn: Turn, names: Mapping[str, str] | None = None, medium: Medium = "page") -> Turn:
    """*turn* as a person reads it; the original text goes to ``data["details"]`` when more
    than its prompt changed."""
    if turn.kind is TurnKind.PLAN:
        summary = str((turn.data.get("plan") or {}).get("instruction_summary", ""))
        return turn.model_copy(update={"data": {**turn.data, "summary_words": for_people(summary, names)}})
    if turn.role is Role.USER or turn.kind not in _WORDED or not turn.text:
        return turn
    plain = for_people(turn.text, names)
    worded = prompt_words(plain, medium)
    if worded == turn.text:
        return turn
    data = turn.data if plain == turn.text else {**turn.data, "details": turn.text}
    return turn.model_copy(update={"text": worded, "data": data})


def step_for_people(step: StepEventModel, names: Mapping[str, str] | None = None) -> StepEventModel:
    """*step* with its message in words (the reason stays the machine's code)."""
    message = for_people(step.message, names) if step.message else ""
    if not message and step.status in ("failed", "cancelled"):
        message = REASONS.get(step.reason, step.reason.replace("_", " "))
    return step if message == step.message else step.model_copy(update={"message": message})
