"""Conditions the planner can check before it acts: "if the red case is empty, ...", "if
holder four is closed, open it first". The Environment says whether a container holds
anything and whether a holder is open; a condition that holds asks nothing, one that does
not (or that names no such state) is still asked about."""

from __future__ import annotations

from leracs.planning.goal import DrawerOpen, Inside
from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.clauses import Clause
from leracs.planning.symbolic.lexicon import VERBS, Token, tokenize
from leracs.planning.symbolic.literals import Context, remember_objects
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


def condition_checked(ctx: Context, clause: Clause, text: str) -> None:
    """ "if the red case is empty, ...": go ahead when the Environment says it holds, else ask."""
    held = holds(tokenize(clause.text), ctx.environment, ctx.markers, text)
    if held:
        ctx.note([f'"{clause.text}": it is, so I go ahead'])
        remember_objects(ctx, clause)  # "if the red case is empty, put the red cube in it"
    elif held is False:
        ctx.ask(f'"{clause.text}": it is not; what should I do instead?')
    else:
        ctx.ask(f'I cannot check a condition such as "{clause.text}" before I act; what should I do now?')


def ask_if_forbidden(ctx: Context, clauses: list[Clause]) -> None:
    """ "Put the fuse into holder 4, but don't open any drawers": the goal needs a closed
    holder opened that the instruction did not ask to open, so it asks instead of planning."""
    opened = {m for lit in ctx.literals if isinstance(lit, DrawerOpen) for m in lit.holder}
    needed = set()
    for literal in ctx.literals:
        for marker in literal.container if isinstance(literal, Inside) else []:
            entity = ctx.environment.by_marker(marker)
            state = ctx.environment.state_of(entity) if entity is not None else None
            if entity is not None and entity.kind == "fuse_holder" and state is not None:
                needed |= {marker} if state.kind == StateKind.CLOSED and marker not in opened else set()
    for clause in clauses:
        forbids = any(VERBS.get(w) == "open" for w in clause.text.lower().split())
        if clause.message == "constraint" and forbids and needed:
            ctx.ask(f'"{clause.text}", but this needs a fuse holder opened; should I open it?')
            return
