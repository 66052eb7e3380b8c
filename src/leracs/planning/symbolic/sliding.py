"""Pushing literals: directions, to where an object stood, next to one, part of the way;
swaps and "vice versa"; a verbless "X next to Y" said first."""

from __future__ import annotations

from leracs.planning.goal import (
    AtPositionOf,
    Beside,
    Inside,
    Push,
    PushToward,
)
from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.clauses import Clause, ClauseKind
from leracs.planning.symbolic.context import Context, mention, objects_of, resolve_in
from leracs.planning.symbolic.destinations import beside_at
from leracs.planning.symbolic.lexicon import VERBS, Token
from leracs.planning.symbolic.phrases import Dest, parse_np
from leracs.planning.symbolic.references import (
    Role,
    describe_id,
)

_SIDES: dict[str, str] = lexicon.word_map("sliding._SIDES")


def push_literals(ctx: Context, clause: Clause) -> None:
    dest = clause.destination
    assert dest is not None
    slots = objects_of(ctx, clause, Role.ITEM, allow_many=dest.kind in (Dest.DIRECTIONS, Dest.BESIDE))
    if not slots:
        return
    if dest.kind is Dest.DIRECTIONS:
        for ids in slots:
            ctx.literals.append(Push(object=ids, directions=dest.directions))
        return
    clause_ids = [m for ids in slots for m in ids]
    role = Role.ITEM if dest.kind is Dest.AT_POSITION else Role.ANY  # part of the way towards a holder is fine
    target = resolve_in(ctx, dest.np, role, clause_ids)
    if not target.ok:
        return
    mention(ctx, target)
    if dest.kind is Dest.BESIDE:
        if clause.verb != "push":
            ctx.note(["I move it there by pushing: I can only move objects along the table in 5 cm pushes"])
        side = _SIDES.get(dest.side or "")
        for ids in slots:
            ctx.literals.append(Beside(object=ids, target=target.ids, side=side))
        return
    if dest.kind is Dest.TOWARD:
        if dest.fraction is None:
            ctx.ask(
                f"how far towards {describe_id(target.ids[0], ctx.environment)} should I push it? "
                "Say for example \"halfway\" or \"to its position\""
            )
            return
        ctx.literals.append(PushToward(object=slots[0], target=target.ids, fraction=dest.fraction))
        return
    ctx.literals.append(AtPositionOf(object=slots[0], target=target.ids))


def swap_literals(ctx: Context, clause: Clause) -> None:
    unnamed = all(np.pronoun == "them" for np in clause.objects)  # "..., so they're swapped"
    if unnamed and _crossed(ctx):
        ctx.note([f'"{clause.text}": the placements before already swap the colours'])
        return  # "Red cube inside the blue box, blue cube inside the red box. Exchange the colour."
    slots = objects_of(ctx, clause, Role.ITEM)
    if len(slots) != 2 or any(len(ids) != 1 for ids in slots):
        ctx.ask(f"which two objects should swap places (\"{clause.text}\")?")
        return
    (a,), (b,) = slots
    if clause.destination is not None and clause.destination.kind is Dest.INSIDE:
        ctx.ask("I did not understand what to swap; please name the two objects")
        return
    ctx.literals += [AtPositionOf(object=[a], target=[b]), AtPositionOf(object=[b], target=[a])]


def _crossed(ctx: Context) -> bool:
    """Whether the goal so far puts two objects each into the case of the other's colour."""
    env = ctx.environment
    pairs = []
    for lit in ctx.literals:
        if not isinstance(lit, Inside) or len(lit.object) != 1 or len(lit.container) != 1:
            return False
        item, box = env.by_marker(lit.object[0]), env.by_marker(lit.container[0])
        if item is None or box is None or item.colour is None or item.colour == box.colour:
            return False
        pairs.append((item.colour, box.colour))
    return len(pairs) == 2 and pairs[0] == pairs[1][::-1]


def vice_versa(ctx: Context) -> None:
    if not ctx.literals:
        ctx.ask("\"vice versa\" of what?")
        return
    last = ctx.literals[-1]
    env = ctx.environment
    if isinstance(last, AtPositionOf) and len(last.object) == 1 and len(last.target) == 1:
        ctx.literals.append(AtPositionOf(object=last.target, target=last.object))
        return
    if isinstance(last, Inside) and len(last.object) == 1 and len(last.container) == 1:
        item, box = env.by_marker(last.object[0]), env.by_marker(last.container[0])
        if item is not None and box is not None:
            other_item = [o for o in env.objects if o.colour == box.colour and o.kind == item.kind and o != item]
            other_box = [o for o in env.objects if o.colour == item.colour and o.kind == box.kind and o != box]
            if len(other_item) == 1 and len(other_box) == 1:
                a, b = other_item[0].marker_id, other_box[0].marker_id
                assert a is not None and b is not None
                ctx.literals.append(Inside(object=[a], container=[b]))
                return
    ctx.ask("I did not understand what \"vice versa\" should swap; please say it in full")


def described_beside(part: list[Token], text: str) -> Clause | None:
    """ "red cube next to blue cube, its left side": a verbless part that is an object and a
    place beside another, said first, asks to push it there (None when it is not one)."""
    if any(t.text in VERBS for t in part):
        return None
    for k in range(1, len(part) - 1):
        dest, end = beside_at(part, k)
        np, np_end = parse_np(part[:k], 0)
        if dest is not None and end == len(part) and np is not None and np.pronoun is None and np_end == k:
            return Clause(ClauseKind.ACTION, text, verb="push", objects=[np], destination=dest)
    return None
