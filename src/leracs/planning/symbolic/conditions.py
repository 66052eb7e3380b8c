"""Conditions the planner can check before it acts: "if the red case is empty, ...", "if
holder four is closed, open it first". The Environment says whether a container holds
anything and whether a holder is open; a condition that holds asks nothing, one that does
not (or that names no such state) is still asked about."""

from __future__ import annotations

from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.lexicon import Token
from leracs.planning.symbolic.phrases import parse_np
from leracs.planning.symbolic.references import Role, resolve
from leracs.robot.markers import MarkerMap
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment

#: State words of a condition and the state they name ("shut" is closed, "free" is empty).
_STATES: dict[str, str] = lexicon.word_map("conditions.STATES")
#: Words that give the condition an alternative ("..., otherwise ..."): then it is asked about.
_ALTERNATIVES: frozenset[str] = lexicon.word_set("conditions.ALTERNATIVES")


def holds(
    tokens: list[Token], environment: Environment, markers: MarkerMap | None, instruction: str = ""
) -> bool | None:
    """Whether the condition *tokens* ("if the red case is empty") holds in *environment*
    (None: not a condition the Environment can answer, or one with an alternative in
    *instruction*: "..., otherwise give it to me")."""
    if _ALTERNATIVES & set(instruction.lower().replace(",", " ").split()):
        return None
    np, end = parse_np(tokens, 1)
    words = [t.text for t in tokens[end:]]
    if np is None or np.pronoun is not None or words[:1] not in (["is"], ["are"]) or len(words) != 2:
        return None
    state = _STATES.get(words[1])
    ref = resolve(np, Role.ANY, environment, markers)
    if state is None or not ref.ok or len(ref.ids) != 1:
        return None
    entity = environment.by_marker(ref.ids[0])
    current = environment.state_of(entity) if entity is not None else None
    if entity is None or entity.kind not in ("case", "fuse_holder") or (state != "empty" and entity.kind == "case"):
        return None
    if state == "empty":
        targets = [s.target for o in environment.objects if (s := environment.state_of(o)) is not None]
        return not any(t is not None and t.marker_id == entity.marker_id for t in targets)
    opened = current is not None and current.kind is StateKind.OPEN
    return opened == (state == "open")
