"""Clauses to goal literals: what each kind of request adds to the goal.

:func:`act` turns one classified clause into literals on a :class:`Context` (the
Environment, earlier mentions for pronouns, the literals so far, questions, refusals and
notes): hand-overs, picks, things into containers (by colour, each in a separate one),
towers, pushes (directions, to where an object stood, next to one, part of the way),
swaps and opening fuse holders. A reference that fits nothing, or fits several objects
where one is meant, becomes a question instead of a literal.
"""

from __future__ import annotations

from leracs.planning.goal import (
    DrawerOpen,
    GoalLiteral,
    HandOver,
    Hold,
    Inside,
    OnTable,
)
from leracs.planning.symbolic.clauses import Clause
from leracs.planning.symbolic.context import (
    CAPABILITIES,
    Context,
    Understanding,
    anchor_on_object,
    mention,
    objects_of,
    remember_objects,
    resolve_in,
)
from leracs.planning.symbolic.phrases import Dest, Destination
from leracs.planning.symbolic.references import (
    Mode,
    NounPhrase,
    Role,
    describe_id,
    list_objects,
    resolve,
)
from leracs.planning.symbolic.sliding import push_literals, swap_literals, vice_versa
from leracs.planning.symbolic.stacking import stack_literals

__all__ = ["CAPABILITIES", "Context", "Understanding", "act", "finish_picks", "remember_objects", "tidy", "vice_versa"]


def _restates_earlier(ctx: Context, clause: Clause) -> bool:
    """ "Push it." / "Put it there." after a part that already moves it: nothing new."""
    dest = clause.destination
    vague = dest is None or (dest.kind is Dest.TABLE_PLACE and dest.text.split()[:1] in (["there"], ["here"]))
    if not vague or not clause.objects or not ctx.literals or clause.verb in ("open", "give", "swap", "pick", "take"):
        return False
    moved = {m for lit in ctx.literals for m in lit.slots().get("object", [])}
    for np in clause.objects:
        if np.pronoun is None:
            return False
        recent = {m for ids in ctx.mentions[-3:] for m in ids}
        if not recent & moved:
            return False
    return True


def act(ctx: Context, clause: Clause) -> None:
    verb = clause.verb or ""
    dest = clause.destination
    kind = dest.kind if dest is not None else None
    if _restates_earlier(ctx, clause):
        return
    inside = kind is Dest.INSIDE and dest is not None and dest.np is not None and _names_container(ctx, dest.np)
    if verb == "push" and inside and {"in", "into", "inside"} & set(clause.text.split()):
        verb = "put"  # "shove the fuse into the middle holder": a push cannot reach inside; not "push it to the case"
    if kind is Dest.UNCLEAR and verb == "push" and dest is not None and dest.np is not None:
        dest.kind = kind = Dest.AT_POSITION  # "push a cube to the other cube": to where it stands
    if kind is Dest.UNCLEAR and dest is not None and dest.np is not None and _names_container(ctx, dest.np):
        dest.kind = kind = Dest.INSIDE  # "id 4 -> id 2", "the cube to marker 1": into the container
    said_there = dest.text.split() == ["there"] if dest is not None else "there" in clause.text.split()[-3:]
    there = _there(ctx) if verb in ("put", "move") and kind in (None, Dest.TABLE_PLACE) and said_there else None
    if there is not None:
        box = ctx.environment.by_marker(there)
        place = NounPhrase(text="there", marker=there, kind=box.kind if box is not None else None)
        clause.destination = dest = Destination(Dest.INSIDE, place)
        kind = Dest.INSIDE  # "open the right holder and put the fuse there": into the container just named
    said_np = dest.np if dest is not None else None
    where_it_is = kind is Dest.AT_POSITION and dest is not None and dest.text == "where"
    there = _there(ctx) if there is None and where_it_is and said_np is not None and said_np.pronoun == "it" else there
    if there is not None and kind is Dest.AT_POSITION:  # "..., so the red cube goes there": the case named
        clause.destination = dest = Destination(Dest.INSIDE, NounPhrase(text="there", marker=there))
        kind, verb = Dest.INSIDE, "put"
    if kind is Dest.TABLE_PLACE:
        ctx.refuse(
            f"I cannot carry an object to a spot on the table (only into a case, onto another object, "
            f"or by 5 cm pushes), so I left out \"{clause.text}\""
        )
        remember_objects(ctx, clause)
        return
    if verb == "put_down":
        _on_table(ctx, clause)
        return
    if verb == "swap":
        swap_literals(ctx, clause)
        return
    if verb == "open":
        _open(ctx, clause)
        return
    placed = dest is not None and dest.np is not None and kind in (Dest.INSIDE, Dest.ON) and dest.np.kind != "table"
    if verb == "give" and placed and dest is not None and dest.np is not None:
        ctx.ask(  # "give the red cube to the blue case": handed over, or put there?
            f"should I hand it to you, or put it {'into' if kind is Dest.INSIDE else 'onto'} {dest.np.text} "
            f'("{clause.text}")? {CAPABILITIES}'
        )
        return
    if verb == "give" or kind is Dest.TO_USER:
        _give(ctx, clause)
        return
    if kind is Dest.DIRECTIONS and verb not in ("push", "move"):
        ctx.ask(
            f"should I push it (\"{clause.text}\")? I can only move objects sideways by pushing them 5 cm at a time"
        )
        return
    if kind in (Dest.AT_POSITION, Dest.TOWARD, Dest.DIRECTIONS, Dest.BESIDE):
        push_literals(ctx, clause)
        return
    if verb == "push":
        ctx.ask(
            f"where should I push it (\"{clause.text}\")? Say for example \"push it twice to the right\" "
            "or \"to the position of the blue cube\""
        )
        return
    if kind is Dest.ON_TABLE:
        _on_table(ctx, clause)
        return
    if kind is Dest.INSIDE and _two_open_choices(ctx, clause):
        # which goes where is not said: ask for the object first, as for "the cube" (an answer fills it)
        np = clause.objects[0]
        options = resolve(np, Role.ANY, ctx.environment, ctx.markers, loose=True).ids
        ctx.ask(f'which one do you mean by "{np.text}": {list_objects(options, ctx.environment)}?')
        return
    if kind is Dest.INSIDE or clause.sort or clause.separate:
        _inside(ctx, clause)
        return
    if kind is Dest.ON or verb == "stack":
        stack_literals(ctx, clause)
        return
    if kind is Dest.UNCLEAR:
        ctx.ask(
            f"what do you mean by \"{dest.text if dest else clause.text}\"? "
            "I can put objects into cases, onto other objects, or push them"
        )
        return
    if verb in ("put", "move") and len(clause.objects) == 1 and clause.objects[0].marker is not None:
        box = ctx.environment.by_marker(clause.objects[0].marker)
        if box is not None and box.kind in ("case", "fuse_holder"):
            # "pick(3), place(1)": what is held goes into the container named
            clause.destination = Destination(Dest.INSIDE, clause.objects[0])
            clause.objects = [NounPhrase(text="it", pronoun="it")]
            _inside(ctx, clause)
            return
    if verb in ("pick", "take"):
        ids = objects_of(ctx, clause, Role.ITEM, allow_many=False)
        if ids:
            ctx.literals.append(Hold(object=ids[0]))
        return
    if verb == "put" and clause.text.split()[0] in ("sort", "organize", "organise", "arrange"):
        clause.sort = True
        _inside(ctx, clause)
        return
    opened = [lit for lit in ctx.literals if isinstance(lit, DrawerOpen)]
    if verb == "put" and len(opened) == 1:
        # "open the middle holder, seat the fuse" / "open a holder and insert the fuse": into the one opened
        slots = objects_of(ctx, clause, Role.ITEM)
        ctx.literals += [Inside(object=ids, container=list(opened[0].holder)) for ids in slots]
        return
    ctx.ask(f"where should the object go (\"{clause.text}\")? {CAPABILITIES}")


def _two_open_choices(ctx: Context, clause: Clause) -> bool:
    """ "Block in box." with two blocks and two boxes: the object and the container are both
    a bare noun that fits several, so which goes where is not said (not "cube to me")."""
    phrases = [*clause.objects[:1], *([clause.destination.np] if clause.destination else [])]
    if ctx.loose or len(clause.objects) != 1 or len(phrases) != 2:
        return False
    for np in phrases:
        if np is None or not np.bare or np.plural or np.pronoun or np.colours or np.marker:
            return False
        if np.adjectives or np.places:
            return False
        if len(resolve(np, Role.ANY, ctx.environment, ctx.markers, loose=True).ids) < 2:
            return False
    return True


def _there(ctx: Context) -> str | None:
    """The container named last (one), for "put it there"; None when none or several."""
    for ids in reversed(ctx.mentions):
        entities = [ctx.environment.by_marker(m) for m in ids]
        boxes = [m for m, e in zip(ids, entities, strict=True) if e is not None and e.kind in ("case", "fuse_holder")]
        if boxes:
            return boxes[0] if len(ids) == 1 else None
    return None


def _names_container(ctx: Context, np: NounPhrase) -> bool:
    """Whether *np* names only containers (a marker id or a kindless phrase can)."""
    ref = resolve(np, Role.ANY, ctx.environment, ctx.markers)
    boxes = [ctx.environment.by_marker(m) for m in ref.ids] if ref.ok else []
    return bool(boxes) and all(b is not None and b.kind in ("case", "fuse_holder") for b in boxes)


def _give(ctx: Context, clause: Clause) -> None:
    slots = objects_of(ctx, clause, Role.ITEM, allow_many=False)
    if slots:
        ctx.literals.append(HandOver(object=slots[0]))


def _open(ctx: Context, clause: Clause) -> None:
    if not clause.objects:
        ctx.ask(f"what should I open (\"{clause.text}\")? I can open fuse holders")
        return
    for np in clause.objects:
        pool_ref = resolve(np, Role.ANY, ctx.environment, ctx.markers)
        if pool_ref.ok and all(
            (e := ctx.environment.by_marker(m)) is not None and e.kind != "fuse_holder" for m in pool_ref.ids
        ):
            ctx.refuse(f"I can only open fuse holders, so I left out \"{clause.text}\"")
            continue
        ref = resolve_in(ctx, np, Role.HOLDER, [])
        if not ref.ok:
            continue
        mention(ctx, ref)
        if ref.mode is Mode.ALL:
            ctx.literals += [DrawerOpen(holder=[m]) for m in ref.ids]
        else:
            ctx.literals.append(DrawerOpen(holder=ref.ids))


def _inside(ctx: Context, clause: Clause) -> None:
    dest = clause.destination
    if dest is not None and dest.np is not None:
        if clause.sort and not dest.np.colours and dest.np.marker is None:
            dest.np.quantifier = Mode.ALL  # "in the case of its own colour": any case, by colour
        # Resolve the container first so "the other" and pronouns see the right mentions.
        anchor_on_object(ctx, dest.np, clause)
        containers = resolve_in(ctx, dest.np, Role.CONTAINER, [])
        if not containers.ok:
            return
    else:
        every_case = NounPhrase(text="the cases", kind="case", plural=True)
        containers = resolve(every_case, Role.CONTAINER, ctx.environment, ctx.markers)
        if not containers.ok:
            ctx.ask("I see no case to put things into")
            return
    if not clause.objects and clause.sort:
        clause.objects = [NounPhrase(text="the objects", kind="thing", plural=True)]
    slots = objects_of(ctx, clause, Role.ITEM)
    if not slots:
        return
    mention(ctx, containers)
    said = dest.np.text.split() if dest is not None and dest.np is not None else []
    every = said[:1] in (["both"], ["each"], ["every"], ["all"])
    every = (every or (clause.separate and "own" not in clause.text.split())) and not clause.sort  # not "its own case"
    if every and len(containers.ids) > len(slots) and all(len(ids) == 1 for ids in slots):
        moved = list_objects([ids[0] for ids in slots], ctx.environment, "and")
        ctx.ask(f"{moved} can go into only one of {list_objects(containers.ids, ctx.environment, 'and')}; which one?")
        return  # "put the fuse in both holders": one object cannot be in each
    if clause.sort:
        placed = 0
        for ids in slots:
            for marker_id in ids if len(ids) == 1 else []:
                entity = ctx.environment.by_marker(marker_id)
                colour = entity.colour if entity is not None else None
                cross = dest is not None and dest.cross
                matching = [
                    c for c in containers.ids
                    if (box := ctx.environment.by_marker(c)) is not None and colour is not None
                    and (box.colour != colour if cross else box.colour == colour)
                ]
                if matching:
                    ctx.literals.append(Inside(object=[marker_id], container=matching))
                    placed += 1
                elif entity is not None:
                    name = describe_id(marker_id, ctx.environment)
                    ctx.note([f"no case has the colour of {name}, so it stays where it is"])
            if len(ids) > 1:
                options = [
                    m for m in ids
                    if any(_same_colour(ctx, m, c) for c in containers.ids)
                ]
                if options:
                    ctx.literals.append(Inside(object=options, container=containers.ids))
                    placed += 1
        if not placed:
            ctx.ask("none of these objects has the colour of a case; which case should they go into?")
        return
    if clause.separate and len(slots) == 1 and len(slots[0]) > 1 and len(containers.ids) > 1 and (
        clause.objects[0].quantifier is Mode.ANY
    ):
        # "one block in each box": as many of them as there are containers, one in each
        items = slots[0][: len(containers.ids)] if len(slots[0]) >= len(containers.ids) else slots[0]
        for _ in items:
            ctx.literals.append(Inside(object=list(slots[0]), container=list(containers.ids)))
            ctx.repeated.add(id(ctx.literals[-1]))
        ctx.separate.append(list(slots[0]))
        return
    if clause.separate:
        ctx.separate.append([m for ids in slots for m in ids])
    if dest is not None and dest.np is not None and dest.np.other and len(containers.ids) > 1:
        # "... in a case and a cube in the other case": not the case of the previous part
        before = next((lit for lit in reversed(ctx.literals) if isinstance(lit, Inside)), None)
        if before is not None:
            ctx.separate.append([*before.object, *(m for ids in slots for m in ids)])
    for ids in slots:
        ctx.literals.append(Inside(object=ids, container=containers.ids))


def _same_colour(ctx: Context, item: str, container: str) -> bool:
    a, b = ctx.environment.by_marker(item), ctx.environment.by_marker(container)
    return a is not None and b is not None and a.colour is not None and a.colour == b.colour


def _on_table(ctx: Context, clause: Clause) -> None:
    for ids in objects_of(ctx, clause, Role.ITEM):
        ctx.literals.append(OnTable(object=ids))


def finish_picks(ctx: Context) -> None:
    """Drop "pick up X" when a later part of the instruction moves X anyway."""
    kept: list[GoalLiteral] = []
    for index, literal in enumerate(ctx.literals):
        if isinstance(literal, Hold):
            later = ctx.literals[index + 1:]
            if any(set(literal.object) & set(other.slots().get("object", [])) for other in later):
                continue
            if later:
                # A pick followed by work on other objects: the hand must be free for that.
                ctx.ask(
                    f"should I keep holding {describe_id(literal.object[0], ctx.environment)} "
                    "while doing the rest? I have only one gripper"
                )
        kept.append(literal)
    ctx.literals = kept


def tidy(literals: list[GoalLiteral], repeated: set[int]) -> list[GoalLiteral]:
    out: list[GoalLiteral] = []
    for literal in literals:
        if literal not in out or id(literal) in repeated:
            out.append(literal)
    return out

