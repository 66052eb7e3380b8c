"""Edits that leave steps out or put them in another order, read from one cleaned sentence:

* :func:`reorder` -- "blue first", "do the pushing first", "begin with the yellow one";
* :func:`drop_kind` -- "skip the hand-over", "no pushing", "the right one stays shut",
  "skip the last bit", "only the first part";
* :func:`drop_literal` -- "don't put it in the red case", "don't open holder 0";
* :func:`narrow` -- "not the red one", "anything but the blue cube" (a choice loses one).
"""

from __future__ import annotations

import re

from leracs.planning.goal import PUSH_LITERALS, TERMINAL_LITERALS, GoalLiteral, Inside
from leracs.planning.symbolic.goal_edits.objects import (
    Literals,
    alternatives,
    goal_ids,
    ids_of,
    terminal_last,
    with_focus,
)
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.planning.symbolic.lexicon import word_map
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity
from leracs.scene.environment import Environment
from leracs.scene.layout import ObjectKind

_ACTION_KINDS = word_map("goal_edits.ACTION_KINDS")


_LAST = _P["after_last"]


def reorder(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "blue first", "do the red cube first", "blue first, then red" (the rest of the order
    said too: it must name the goal's other objects); "do 4 first", "stack 1st"."""
    text = re.sub(r"\b1\s*st\b", "first", text)
    then = re.match(r"^(?P<head>.+?\bfirst)\s*,?\s*(?:and\s+)?then\s+(?P<np>.+)$", text)
    if then is not None:
        later = ids_of(then.group("np"), env, markers, goal_ids(literals))
        if not later:
            return None
        text = then.group("head")
    last = _LAST.match(text)
    if last is not None and len(literals) > 1:  # "the stacking after", "the red cube last"
        kind = _kind_named(last.group("np"))
        named = set(ids_of(last.group("np"), env, markers, goal_ids(literals))) if kind is None else set()
        ends = [lit for lit in literals if (_kind_of(lit) == kind if kind else set(lit.subject()) & named)]
        rest = [lit for lit in literals if lit not in ends]
        return terminal_last(rest + ends) if ends and rest else None
    match = _P["first"].match(text) or _P["start_with"].match(text)
    if match is None or len(literals) < 2:
        return None
    phrase = match.group("np") or match.groupdict().get("np2") or ""
    phrase = re.sub(r"^(\d{1,3})$", r"#\1", phrase)  # "do 4 first": marker 4
    kind = _kind_named(phrase)
    if kind is not None:  # "do the pushing first"
        first = [lit for lit in literals if _kind_of(lit) == kind]
        rest = [lit for lit in literals if lit not in first]
        return terminal_last(first + rest) if first and rest else None
    chosen = ids_of(phrase, env, markers, goal_ids(literals))
    if not chosen:
        return None
    first = [lit for lit in literals if set(lit.subject()) & set(chosen)]
    if not first or len(first) == len(literals):
        return None
    rest = [lit for lit in literals if lit not in first]
    return terminal_last(first + rest)


def _kind_named(phrase: str) -> str | None:
    """The kind of step *phrase* names ("the pushing", "stacking"), or None."""
    return _ACTION_KINDS.get(re.sub(r"^(?:the|doing|with)\s+", "", phrase))


def _kind_of(lit: GoalLiteral) -> str:
    """The kind of step a literal is, as ``goal_edits.ACTION_KINDS`` names them."""
    return "push" if isinstance(lit, PUSH_LITERALS) else lit.type


def drop_kind(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "skip the push", "the stacking is not needed", "only the first part": those steps gone."""
    action = _P["drop_action"].match(text)
    said = next((g for g in action.groups() if g), "") if action is not None else ""
    if said.strip() in _ACTION_KINDS:
        kind = _ACTION_KINDS[said.strip()]
        rest = [lit for lit in literals if _kind_of(lit) != kind]
        return rest if rest and len(rest) < len(literals) else None
    closed = _P["stay_closed"].match(text)  # "the right one stays shut"
    if closed is not None:
        shut = set(ids_of(closed.group("np") or closed.group("np2"), env, markers, goal_ids(literals)))
        if any(isinstance(lit, Inside) and set(lit.container) <= shut for lit in literals):
            return None
        rest = [lit for lit in literals if not (lit.type == "drawer_open" and set(lit.slots()["holder"]) <= shut)]
        return rest if shut and rest and len(rest) < len(literals) else None
    part = _P["last_part"].match(text)  # "skip the last bit"
    parts = _parts(literals)
    if part is not None and len(parts) > 1:
        which = part.group("which") or part.group("which2")
        index = {"first": 0, "second": 1}.get(which, len(parts) - 1)
        return [lit for k, group in enumerate(parts) if k != index for lit in group] if index < len(parts) else None
    if _P["drop_hand"].match(text):
        kept: Literals = [lit for lit in literals if not isinstance(lit, TERMINAL_LITERALS)]
        return kept if kept and len(kept) < len(literals) else None
    match = _P["only"].match(text)
    if match is None or len(parts) < 2:
        return None
    which = match.group("which")
    return parts[0] if which == "first" else parts[1] if which == "second" else parts[-1]


def _parts(literals: Literals) -> list[Literals]:
    """The parts of a task as a person counts them: consecutive literals of one kind that
    differ only in their object ("both cubes in the red case") are one part."""
    parts: list[Literals] = []
    for lit in literals:
        last = parts[-1][-1] if parts else None
        # the same type, place and manner (the dump holds all of them), another object
        if (
            last is not None
            and "object" in lit.slots()
            and lit.model_dump(exclude={"object"}) == last.model_dump(exclude={"object"})
        ):
            parts[-1].append(lit)
        else:
            parts.append([lit])
    return parts


_SKIP_NP = _P["skip_np"]


def _skipped(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals:
    """ "skip #0" (from "dont bother with 0"): the literals whose subject it names, where no
    other literal uses it ([] otherwise)."""
    match = _SKIP_NP.match(text)
    named = set(ids_of(match.group("np"), env, markers, goal_ids(literals))) if match else set()
    gone = [lit for lit in literals if set(lit.subject()) & named]
    others = [m for lit in literals if lit not in gone for ids in lit.slots().values() for m in ids]
    return [] if named & set(others) else gone


def drop_literal(
    text: str, literals: Literals, env: Environment, markers: MarkerMap | None, focus: list[str]
) -> Literals | None:
    """ "don't put it in the red case", "skip #0": the literals it names gone (None when it
    names none, or all)."""
    gone = dropped(text, literals, env, markers, focus) or _skipped(text, literals, env, markers)
    kept = [lit for lit in literals if lit not in gone]
    return kept if gone and kept else None


def dropped(text: str, literals: Literals, env: Environment, markers: MarkerMap | None, focus: list[str]) -> Literals:
    """The literals of the goal that a "don't ..." sentence names ([] when it is not one)."""
    match = _P["dont"].match(text)
    if match is None:
        return []
    moved = list(dict.fromkeys(m for lit in literals for m in lit.slots().get("object", [])))
    subject = [m for m in focus if m in moved] or moved  # "it" is a moved object, not its case
    rest = with_focus(match.group("rest"), subject[:1] if len(subject) > 1 else subject, env)
    said = read_instruction(rest, env, markers).goal.literals
    return [lit for lit in literals if any(_covers(s, lit) for s in said)]


def _covers(said: GoalLiteral, lit: GoalLiteral) -> bool:
    """*said* names the same kind of literal as *lit*, with overlapping ids in every slot."""
    if said.type != lit.type:
        return False
    mine, theirs = said.slots(), lit.slots()
    return all(set(ids) & set(theirs.get(slot, [])) for slot, ids in mine.items())


def keep_out(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "the yellow rectangle does not go into the red case", "not the red case for the yellow
    one", "the left one has to stay empty": that object's (or every) placement leaves that
    container out (None when *text* says no such thing, or the object is placed nowhere but
    there and nowhere else can take it)."""
    used = goal_ids(literals)
    empty = _P["stay_empty"].match(text)  # "the left one has to stay empty": nothing goes there
    match = empty or _P["keep_out"].match(text) or _P["keep_out_for"].match(text)
    if match is None:
        return None
    said = match.group("where") or match.group("where2") if empty else match.group("where")
    what = set(used) if empty else set(ids_of(match.group("what"), env, markers, used))
    holders = [m for lit in literals if isinstance(lit, Inside) for m in lit.container]
    said = re.sub(r"^(?:in|into|inside)\s+", "", said)
    where = set(ids_of(said, env, markers, holders))
    kinds = {str(e.kind) for m in holders if (e := env.by_marker(m)) is not None}
    if not where and len(kinds) == 1:  # "the left one": of the containers the goal uses
        noun = "holder" if "holder" in next(iter(kinds)) else "case"
        where = set(ids_of(re.sub(r"\bone\b", noun, said), env, markers))
    if not what or not where:
        return None
    out: Literals = []
    for lit in literals:
        if isinstance(lit, Inside) and set(lit.object) <= what and set(lit.container) & where:
            kept = [m for m in lit.container if m not in where] or alternatives(lit.container, env, literals)
            if not kept:
                return None
            lit = lit.model_copy(update={"container": kept})
        out.append(lit)
    return out if out != list(literals) else None


def place_for(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    """ "red case after all for the red one": that object's placement goes to that container
    (None unless the goal places that object and the phrase names one container)."""
    match = _P["place_for"].match(text)
    if match is None:
        return None
    used = goal_ids(literals)
    what = set(ids_of(match.group("what"), env, markers, used))
    holders = [m for lit in literals if isinstance(lit, Inside) for m in lit.container]
    where = [m for m in ids_of(match.group("where"), env, markers) if capacity_of(m, env)]
    if len(what) != 1 or len(where) != 1 or not holders:
        return None
    out = [
        lit.model_copy(update={"container": where}) if isinstance(lit, Inside) and set(lit.object) <= what else lit
        for lit in literals
    ]
    return out if out != list(literals) else None


def narrow(text: str, literals: Literals, env: Environment, markers: MarkerMap | None) -> Literals | None:
    match = _P["not"].match(text)
    if match is None:
        return None
    phrase = match.group("np")
    if "," in phrase:  # "not the red case, the blue case": a swap, read elsewhere
        return None
    ruled_out = set(ids_of(phrase, env, markers, goal_ids(literals)))
    if not ruled_out:
        return None
    out: Literals = []
    changed = False
    for lit in literals:
        update = {}
        for slot, ids in lit.slots().items():
            kept = [m for m in ids if m not in ruled_out]
            if len(kept) < len(ids):
                if not kept:
                    kept = alternatives(ids, env, literals)
                if not kept and slot == "object":  # "hand me a block" - "not a cube": a block of another kind
                    kept = _of_other_kinds(ruled_out, env, literals)
                if not kept:
                    return None
                update[slot] = kept
        if update:
            changed = True
            out.append(lit.model_copy(update=update))
        else:
            out.append(lit)
    return out if changed else None


_MOVABLE = frozenset(kind.value for kind in ObjectKind if kind.graspable)


def capacity_of(marker_id: str, env: Environment) -> int | None:
    """How many objects the container with this marker holds (None: no container)."""
    entity = env.by_marker(marker_id)
    return capacity(entity) if entity is not None else None


def _of_other_kinds(ruled_out: set[str], env: Environment, literals: Literals) -> list[str]:
    """The objects the robot can move, of a kind none of *ruled_out* is, that the goal does
    not use; empty unless *ruled_out* is every object of its kinds ("not a cube")."""
    kinds = {e.kind for m in ruled_out if (e := env.by_marker(m)) is not None}
    every = {str(e.marker_id) for e in env.objects if e.kind in kinds and e.marker_id is not None}
    if every != ruled_out:
        return []
    used = set(goal_ids(literals))
    return [
        str(e.marker_id)
        for e in env.objects
        if e.marker_id is not None and e.kind not in kinds and e.kind in _MOVABLE and str(e.marker_id) not in used
    ]
