"""The objects a goal edit is about: the ids a noun phrase of feedback names, the ids of a
goal, one id swapped for another, and "it" standing for the objects in focus."""

from __future__ import annotations

import re

from leracs.planning.goal import TERMINAL_LITERALS, Goal, GoalLiteral, Inside
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS, KIND_WORDS, normalise, tokenize
from leracs.planning.symbolic.phrases import parse_np
from leracs.planning.symbolic.references import Role, _described, describe_id, resolve
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity, is_graspable
from leracs.scene.environment import Environment

Literals = list[GoalLiteral]


def ids_of(
    phrase: str, environment: Environment, markers: MarkerMap | None, among: list[str] | None = None
) -> list[str]:
    """The marker ids a bare noun phrase names (all candidates of an ambiguous one), kept to
    *among* when given; [] when the phrase is not one noun phrase."""
    tokens = [t for t in tokenize(normalise(phrase)) if t.text != ","]
    np, end = parse_np(tokens, 0)
    if np is None or end != len(tokens) or np.pronoun is not None:
        return []
    if np.marker is not None:
        found = [np.marker] if environment.by_marker(np.marker) is not None else []
    else:
        ref = resolve(np, Role.ANY, environment, markers)
        found = list(ref.ids)
        if ref.question or np.other:
            found = [str(e.marker_id) for e in _described(np, list(environment.objects)) if e.marker_id is not None]
    if among is not None:
        found = [m for m in found if m in among]
    return found


def goal_ids(literals: Literals) -> list[str]:
    """Every marker id the goal names, in order of first mention."""
    return list(dict.fromkeys(m for lit in literals for ids in lit.slots().values() for m in ids))


def alternatives(ids: list[str], env: Environment, literals: Literals) -> list[str]:
    """The other objects of the same kind as *ids* that the goal does not use."""
    kinds = {e.kind for m in ids if (e := env.by_marker(m)) is not None}
    used = set(goal_ids(literals))
    return [
        str(e.marker_id) for e in env.objects if e.kind in kinds and e.marker_id and e.marker_id not in used | set(ids)
    ]


def replace_id(literals: Literals, old: str, new: str) -> Literals:
    """*literals* with *new* wherever they name *old*."""
    out: Literals = []
    for lit in literals:
        update = {
            slot: list(dict.fromkeys(new if m == old else m for m in ids))
            for slot, ids in lit.slots().items()
            if old in ids
        }
        out.append(lit.model_copy(update=update) if update else lit)
    return out


def same_role(a: str, b: str, env: Environment) -> bool:
    """Both objects are moved things, both containers, or both fuse holders."""
    ea, eb = env.by_marker(a), env.by_marker(b)
    if ea is None or eb is None:
        return False
    return (is_graspable(ea), capacity(ea) is not None, ea.kind == "fuse_holder") == (
        is_graspable(eb),
        capacity(eb) is not None,
        eb.kind == "fuse_holder",
    )


def with_focus(text: str, focus: list[str], env: Environment) -> str:
    """*text* with "it", "them" and "that one" standing for the objects of *focus*."""
    if not focus:
        return text
    words = " and ".join(describe_id(m, env) for m in focus)
    out = re.sub(r"\b(?:that one|this one|that|it)\b", words, text)
    return re.sub(r"\b(?:them|those|both of them)\b", words, out)


def terminal_last(literals: Literals) -> Literals:
    """*literals* with what ends in the hand last, the others in their order; of two
    endings for the same object ("give me the red cube" - "only pick it up and hold it"),
    the later one."""
    ends = [lit for lit in literals if isinstance(lit, TERMINAL_LITERALS)]
    kept = [lit for i, lit in enumerate(ends) if not any(later.object == lit.object for later in ends[i + 1 :])]
    return [lit for lit in literals if not isinstance(lit, TERMINAL_LITERALS)] + kept


_SAME = re.compile(r"\b(?:the\s+)?same\s+([a-z]+)\b")


def same_as_before(text: str, literals: Literals, environment: Environment) -> str:
    """*text* with "the same case" as the one case of the goal ("not the green, the yellow one,
    same case"): the only object of that kind the goal names."""

    def named(match: re.Match[str]) -> str:
        kind = KIND_WORDS.get(match.group(1))
        ids = {m for lit in literals for key, slot in lit.slots().items() if key != "object" for m in slot}
        kinds = [m for m in ids if (e := environment.by_marker(m)) is not None and e.kind == kind]
        return describe_id(kinds[0], environment) if kind is not None and len(kinds) == 1 else match.group(0)

    return _SAME.sub(named, text)


def apart(text: str, goal: Goal, environment: Environment) -> Goal | None:
    """ "one in each case actually", "separate cases": the objects the goal puts into one kind
    of container, each into a different one of them (None unless *text* says only that)."""
    if EDIT_PATTERNS["apart"].match(normalise(text).strip(" .!")) is None:
        return None
    inside = [lit for lit in goal.literals if isinstance(lit, Inside) and len(lit.object) == 1]
    boxes = {environment.by_marker(m) for lit in inside for m in lit.container}
    kinds = {box.kind for box in boxes if box is not None}
    if len(inside) < 2 or len(kinds) != 1:
        return None
    kind = kinds.pop()
    every = [e.marker_id for e in environment.objects if e.kind == kind and e.marker_id is not None]
    if len(every) < len(inside):
        return None
    literals = [lit.model_copy(update={"container": every}) if lit in inside else lit for lit in goal.literals]
    return Goal(literals=literals, separate=[*goal.separate, [lit.object[0] for lit in inside]])
