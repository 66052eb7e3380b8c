"""Stacking literals: one object on another, a tower of named objects, "two towers" of
whatever blocks there are."""

from __future__ import annotations

import itertools

from leracs.planning.goal import (
    OnTop,
)
from leracs.planning.symbolic.clauses import Clause
from leracs.planning.symbolic.context import Context, mention, objects_of, resolve_in
from leracs.planning.symbolic.references import (
    Mode,
    NounPhrase,
    Role,
    list_objects,
)


def stack_literals(ctx: Context, clause: Clause) -> None:
    dest = clause.destination
    if clause.top is not None and clause.objects and _indifferent(clause.top):
        clause.top = None  # "I want them in a stack. Either one on top.": any order of the objects named
    if clause.top is not None and (dest is None or dest.np is None):
        # "a tower with X on top": X on one of the other blocks
        top = resolve_in(ctx, clause.top, Role.ITEM, [])
        if not top.ok:
            return
        mention(ctx, top)
        others = clause.objects or [NounPhrase(text="the other blocks", kind="cube", plural=True, other=True)]
        bases: list[str] = []
        for np in others:
            ref = resolve_in(ctx, np, Role.ITEM, top.ids)
            if ref.ok:
                bases += [m for m in ref.ids if m not in top.ids]
        if not bases:
            ctx.ask("which object should the tower stand on?")
            return
        ctx.literals.append(OnTop(object=top.ids, support=sorted(set(bases), key=bases.index)))
        return
    if dest is None or dest.np is None:
        _towers(ctx, clause, 1 if clause.towers is None else clause.towers)
        return
    if _moves_the_stack(ctx, clause):
        return
    slots = objects_of(ctx, clause, Role.ITEM)
    if not slots:
        return
    clause_ids = [m for ids in slots for m in ids]
    support = resolve_in(ctx, dest.np, Role.ITEM, clause_ids)
    if not support.ok:
        return
    mention(ctx, support)
    if len(slots) == 1:
        ctx.literals.append(OnTop(object=slots[0], support=support.ids))
        return
    if any(len(ids) > 1 for ids in slots):
        ctx.ask("I can put only one object on top of another; which one should go on top?")
        return
    items = [ids[0] for ids in slots]
    if support.mode is Mode.ALL and len(support.ids) > 1:
        # "put the cubes on the rectangles": each on one of them, each on its own
        if len(items) > len(support.ids):
            ctx.ask(
                f"I have {len(support.ids)} objects to stack {len(items)} on; which should go on top of which?"
            )
            return
        for item in items:
            ctx.literals.append(OnTop(object=[item], support=list(support.ids)))
            ctx.repeated.add(id(ctx.literals[-1]))
        ctx.separate.append(items)
        return
    # "put the red and the blue cube on the yellow rectangle": a tower on it, in the order named
    lower = support.ids
    for item in items:
        ctx.literals.append(OnTop(object=[item], support=list(lower)))
        lower = [item]


def _moves_the_stack(ctx: Context, clause: Clause) -> bool:
    """ "Put the red cube on the blue cube, and both of them on the yellow rectangle": "them"
    after one object put on another is that stack; its lowest object goes there."""
    last = ctx.literals[-1] if ctx.literals else None
    np = clause.objects[0] if len(clause.objects) == 1 else None
    if np is None or np.pronoun != "them" or not isinstance(last, OnTop) or len(last.support) != 1:
        return False
    assert clause.destination is not None and clause.destination.np is not None
    support = resolve_in(ctx, clause.destination.np, Role.ITEM, [*last.object, *last.support])
    if not support.ok:
        return True
    mention(ctx, support)
    ctx.literals.insert(len(ctx.literals) - 1, OnTop(object=list(last.support), support=support.ids))  # lowest first
    return True


def _indifferent(np: NounPhrase) -> bool:
    """Whether *np* is "either one" / "any one": no object in particular."""
    named = np.colours or np.marker or np.places or np.adjectives or np.pronoun
    return np.quantifier is Mode.ANY and np.kind in (None, "thing") and not named


def _stackable(ctx: Context, count: int) -> list[str]:
    """The blocks to build *count* towers from when none are named: the cubes, or, when
    they are too few, every cube and rectangle (the thesis's "blocks" include both)."""
    env = ctx.environment
    cubes = [o.marker_id for o in env.objects if o.marker_id is not None and o.kind == "cube"]
    if len(cubes) >= 2 * max(count, 1):
        return cubes
    return [o.marker_id for o in env.objects if o.marker_id is not None and o.kind in ("cube", "rectangle")]


def _towers(ctx: Context, clause: Clause, count: int) -> None:
    """Towers from the clause's objects: *count* of them (0: as many as the objects make).

    One tower of named objects is stacked in the order named (the first at the bottom);
    otherwise taller objects go at the bottom. Two objects per tower leave the planner
    free to pair them (the cheapest way, a cube on a rectangle before a rectangle on a cube).
    """
    env = ctx.environment
    named = len(clause.objects) > 1 and all(np.quantifier is None and not np.plural for np in clause.objects)
    if clause.objects:
        slots = objects_of(ctx, clause, Role.ITEM)
        if not slots:
            return
        if any(len(ids) > 1 for ids in slots) and len(slots) > 1:
            ctx.ask(f"which objects should I stack (\"{clause.text}\")? Please name them")
            return
        pool = [m for ids in slots for m in ids]
        loose = all(np.kind == "cube" and np.plural and not np.colours for np in clause.objects)
        if loose and len(pool) < 2 * max(count, 1):
            pool = _stackable(ctx, count)  # "two towers from the blocks": rectangles count as blocks
    else:
        pool = _stackable(ctx, count)
        ctx.mentions.append(list(pool))
    count = count or len(pool) // 2
    names = list_objects(pool, env, "and")
    if len(pool) < 2:
        ctx.ask(f"a tower needs two objects, and I have only {names or 'none'} to stack")
        return
    if len(pool) < 2 * count:
        ctx.ask(
            f"{len(pool)} objects make at most {len(pool) // 2} tower{'s' if len(pool) >= 4 else ''} "
            f"of two ({names}); how many towers should I build?"
        )
        return
    if len(pool) == 2 * count and not (named and count == 1):
        for _ in range(count):
            ctx.literals.append(OnTop(object=list(pool), support=list(pool)))
            ctx.repeated.add(id(ctx.literals[-1]))
        if count > 1:
            ctx.separate.append(list(pool))
        return
    order = pool if named else sorted(pool, key=lambda m: -_height_m(ctx, m))
    columns: list[list[str]] = [[m] for m in order[:count]]
    for index, item in enumerate(order[count:]):
        columns[index % count].append(item)
    for column in columns:
        for lower, upper in itertools.pairwise(column):
            ctx.literals.append(OnTop(object=[upper], support=[lower]))


def _height_m(ctx: Context, marker_id: str) -> float:
    """How tall the object is (m): from the marker map, else by kind."""
    if ctx.markers is not None and marker_id in ctx.markers:
        return ctx.markers[marker_id].height_m
    entity = ctx.environment.by_marker(marker_id)
    return 0.09 if entity is not None and entity.kind == "rectangle" else 0.045


