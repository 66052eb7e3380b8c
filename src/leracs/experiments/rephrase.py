"""What a simulated user says when the planner asks a question: an answer, or the goal again.

A person whose instruction was not understood answers the question when they can ("any
of them, the red cube (marker 3)") or says the goal again in other words: plainly, then
with the marker ids, then step by step, then as the end state. :func:`rephrase` is a pure
function of its inputs (the rng gives the variety) and never returns a text it returned
before for the same conversation (*previous*). The goal can be given as a scenario
predicate (:mod:`leracs.experiments.scenarios`), as an offline-planner
:class:`~leracs.planning.goal.Goal`, or only as text.
"""

from __future__ import annotations

import random
import re
from collections.abc import Callable, Sequence

from leracs.experiments import scenarios as sc
from leracs.planning import goal as gl
from leracs.scene.entities import Entity
from leracs.scene.environment import Environment

StructuredGoal = sc.Predicate | gl.Goal
_KIND_WORDS = {"cube": "block", "rectangle": "rectangle", "case": "case", "fuse_holder": "fuse holder",
               "dummy_fuse": "dummy fuse"}
_PLURAL = {"block": "blocks", "rectangle": "rectangles", "case": "cases", "fuse holder": "fuse holders",
           "dummy fuse": "dummy fuses", "object": "objects"}


# ---- naming objects ----------------------------------------------------------------------
class _Namer:
    """Words for objects, plain (``the red block``) or with marker ids."""

    def __init__(self, environment: Environment, ids: bool, rng: random.Random) -> None:
        self.environment = environment
        self.ids = ids
        self.rng = rng

    def one(self, entity: Entity) -> str:
        words = entity.name.replace("_", " ").replace("cube", "block")
        same = [o for o in self.environment.objects if o.name == entity.name]
        if self.ids or len(same) > 1:
            return f"the {words} (marker {entity.marker_id})"
        return f"the {words}"

    def selector(self, selector: sc.Selector, many: str) -> str:
        """*many*: ``any`` (one of them will do) or ``all``."""
        chosen = selector.pick(self.environment)
        if len(chosen) == 1:
            return self.one(chosen[0])
        if not chosen:
            return str(selector)
        if many == "any":
            if self.ids:
                return "one of " + " or ".join(self.one(e) for e in chosen)
            noun = _noun(selector)
            return f"one of the {_PLURAL.get(noun, noun + 's')}"
        return " and ".join(self.one(e) for e in chosen)

    def ids_of(self, ids: Sequence[str], many: str = "any") -> str:
        entities = [e for m in ids if (e := self.environment.by_marker(m)) is not None]
        if not entities:
            return "marker " + " or marker ".join(ids)
        if len(entities) == 1:
            return self.one(entities[0])
        joined = (" or " if many == "any" else " and ").join(self.one(e) for e in entities)
        return f"one of {joined}" if many == "any" else joined


def _noun(selector: sc.Selector) -> str:
    kinds = [_KIND_WORDS.get(k, k) for k in selector.kinds]
    return kinds[0] if len(kinds) == 1 else "object"


# ---- commands from a structured goal ----------------------------------------------------
def _commands(goal: StructuredGoal, namer: _Namer) -> list[str]:
    """The goal as short commands, one per part."""
    if isinstance(goal, gl.Goal):
        return [_literal_command(lit, namer) for lit in goal.literals]
    if isinstance(goal, sc.AllOf):
        return [c for part in goal.parts for c in _commands(part, namer)]
    if isinstance(goal, sc.HandedOver):
        return [f"give me {namer.selector(goal.object, 'any')}"]
    if isinstance(goal, sc.Inside):
        many = "any" if goal.quantifier == "any" else "all"
        return [f"put {namer.selector(goal.object, many)} into {namer.selector(goal.container, 'any')}"]
    if isinstance(goal, sc.Tower):
        return [f"put {namer.selector(goal.top, 'any')} on top of {_other(goal.bottom, goal.top, namer)}"]
    if isinstance(goal, sc.InPlaceOf):
        target = _other(goal.target, goal.object, namer)
        return [f"push {namer.selector(goal.object, 'any')} to the position of {target}"]
    if isinstance(goal, sc.SortedByColour):
        what = namer.selector(goal.object, "all")
        return [f"sort {what} into the cases by colour, each into the case of its own colour"]
    if isinstance(goal, sc.SeparateContainers):
        return [f"put {namer.selector(goal.object, 'all')} each into a separate case"]
    if isinstance(goal, sc.DrawerOpen):
        return [f"open {namer.selector(goal.holder, 'all')}"]
    return []  # pragma: no cover


def _other(selector: sc.Selector, first: sc.Selector, namer: _Namer) -> str:
    """The second object of a pair: "the other block" when both selectors are the same."""
    if selector == first and len(selector.pick(namer.environment)) > 1:
        return f"the other {_noun(selector)}"
    return namer.selector(selector, "any")


#: What the simulated user says for each kind of goal literal: ``{slot}`` names the
#: objects of that slot (see :meth:`~leracs.planning.goal.Inside.slots`) and
#: ``{directions}`` a push's directions; any other literal (a push toward) is the last.
_COMMANDS: dict[type, str] = {
    gl.HandOver: "give me {object}",
    gl.Hold: "pick up {object} and hold it",
    gl.Inside: "put {object} into {container}",
    gl.OnTop: "put {object} on top of {support}",
    gl.AtPositionOf: "push {object} to the position of {target}",
    gl.Push: "push {object} {directions}",
    gl.DrawerOpen: "open {holder}",
    gl.OnTable: "leave {object} on the table",
    gl.Beside: "push {object} next to {target}",
}
_TOWARD = "push {object} halfway to {target}"


def _literal_command(literal: gl.GoalLiteral, namer: _Namer) -> str:
    words = {slot: namer.ids_of(ids) for slot, ids in literal.slots().items()}
    if isinstance(literal, gl.Push):
        words["directions"] = " and ".join(literal.directions)
    return _COMMANDS.get(type(literal), _TOWARD).format(**words)


# ---- styles ---------------------------------------------------------------------------------
def _joined(commands: Sequence[str], glue: str = ", then ") -> str:
    text = glue.join(c for c in commands if c)
    return text[:1].upper() + text[1:] + "." if text else ""


def _plain(commands: list[str], rng: random.Random) -> str:
    opening = rng.choice(("", "Please ", "I mean: "))
    text = _joined(commands)
    return opening + (text[:1].lower() + text[1:] if opening else text)


def _polite(commands: list[str], rng: random.Random) -> str:
    text = _joined(commands).rstrip(".")
    start = rng.choice(("Could you please", "Would you", "Can you"))
    return f"{start} {text[:1].lower() + text[1:]}?"


def _stepwise(commands: list[str], rng: random.Random) -> str:
    words = ("First", "Then", "After that", "Finally")
    parts = []
    for k, command in enumerate(commands):
        lead = words[min(k, len(words) - 1)] if len(commands) > 1 else "Just"
        parts.append(f"{lead} {command}.")
    return " ".join(parts)


def _end_state(goal_text: str) -> str:
    text = goal_text.strip().rstrip(".")
    return f"What I want in the end: {text[:1].lower() + text[1:]}." if text else ""


def _from_text(goal_text: str) -> list[str]:
    """Commands from the goal text alone: its end-state wording turned into requests."""
    text = goal_text.strip().rstrip(".")
    if not text:
        return []
    text = re.sub(r"^the robot needs to hand you\b", "give me", text, flags=re.I)
    text = re.sub(r"\b(needs?|has|have) to be standing in place of\b", "should take the place of", text)
    text = re.sub(r"\b(needs?|has|have) to be standing\b", "should be", text)
    return [text[:1].lower() + text[1:]]


# ---- answering the question -----------------------------------------------------------------
_WHICH = re.compile(r"\bwhich\b|\bdo you mean\b", re.I)


def _answer(question: str, goal: StructuredGoal | None, environment: Environment, rng: random.Random) -> str:
    """An answer to a "which one do you mean" question: a choice the goal allows, named by marker."""
    if goal is None or not _WHICH.search(question):
        return ""
    offered = [m for m in re.findall(r"marker (\d+)", question) if environment.by_marker(m) is not None]
    allowed = _allowed_ids(goal, environment)
    fitting = [m for m in dict.fromkeys(offered) if m in allowed]
    if not fitting:
        return ""
    namer = _Namer(environment, True, rng)
    if len(fitting) > 1:
        return "ids"  # any of them will do: the goal with every object named by its marker says so
    entity = environment.by_marker(fitting[0])
    assert entity is not None
    return f"I mean {namer.one(entity)}."


def _allowed_ids(goal: StructuredGoal, environment: Environment) -> set[str]:
    if isinstance(goal, gl.Goal):
        return set(goal.marker_ids())
    out: set[str] = set()
    for selector in _selectors(goal):
        out |= {e.marker_id for e in selector.pick(environment) if e.marker_id is not None}
    return out


def _selectors(goal: sc.Predicate) -> list[sc.Selector]:
    if isinstance(goal, sc.AllOf):
        return [s for part in goal.parts for s in _selectors(part)]
    return [v for v in (getattr(goal, name, None) for name in ("object", "container", "top", "bottom",
                                                               "target", "holder")) if isinstance(v, sc.Selector)]


# ---- the function --------------------------------------------------------------------------
def rephrase(
    goal_text: str,
    question: str,
    previous: Sequence[str],
    environment: Environment,
    rng: random.Random,
    goal: StructuredGoal | None = None,
) -> str:
    """An answer to *question*, or the goal said again in a style not used yet.

    *previous* holds what the user already said in this conversation (the first
    instruction included); the result is never one of them. *goal* (a scenario predicate
    or a Goal) lets the user name objects and marker ids; without it the goal text is
    reworded.
    """
    said = {_key(p) for p in previous}
    plain_namer, id_namer = _Namer(environment, False, rng), _Namer(environment, True, rng)
    if goal is not None:
        plain, with_ids = _commands(goal, plain_namer), _commands(goal, id_namer)
    else:
        plain = with_ids = _from_text(goal_text)
    answer = _answer(question, goal, environment, rng)
    styles: list[Callable[[], str]] = [
        lambda: _joined(with_ids) if answer == "ids" else (answer + " " + _joined(with_ids)).strip() if answer else "",
        lambda: _plain(plain, rng),
        lambda: _joined(with_ids),
        lambda: _stepwise(with_ids, rng),
        lambda: _polite(plain, rng),
        lambda: _end_state(goal_text),
        lambda: _polite(with_ids, rng),
        lambda: _stepwise(plain, rng),
    ]
    for style in styles:
        text = style().strip()
        if text and _key(text) not in said:
            return text
    base = _joined(with_ids) or goal_text.strip() or "Please do what I asked."
    for attempt in range(2, 2 + len(previous) + 2):
        text = f"{rng.choice(('Once more', 'Again', 'To repeat'))} (try {attempt}): {base}"
        if _key(text) not in said:
            return text
    return f"{base} ({len(previous) + 1})"  # pragma: no cover


def _key(text: str) -> str:
    return " ".join(re.findall(r"[a-z0-9]+", text.lower()))


__all__ = ["rephrase"]
