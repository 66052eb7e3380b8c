"""Clauses to goal literals: what each kind of request adds to the goal.

:func:`act` turns one classified clause into literals on a :class:`Context` (the
Environment, earlier mentions for pronouns, the literals so far, questions, refusals and
notes): hand-overs, picks, things into containers (by colour, each in a separate one),
towers, pushes (directions, to where an object stood, next to one, part of the way),
swaps and opening fuse holders. A reference that fits nothing, or fits several objects
where one is meant, becomes a question instead of a literal.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from leracs.planning.offline.clauses import Clause
from leracs.planning.offline.goals import (
    AtPositionOf,
    Beside,
    Direction,
    DrawerOpen,
    Goal,
    GoalLiteral,
    HandOver,
    Hold,
    Inside,
    OnTable,
    OnTop,
    Push,
    PushToward,
)
from leracs.planning.offline.phrases import Dest, Destination
from leracs.planning.offline.references import (
    Mode,
    NounPhrase,
    Reference,
    Role,
    describe_id,
    list_objects,
    resolve,
)
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

_SIDES: dict[str, Direction] = {"forward": "forward", "backward": "backward", "left": "left", "right": "right"}
CAPABILITIES = (
    "I can hand objects over, put them into cases or fuse holders, stack them, push them "
    "5 cm at a time, and open fuse holders"
)


@dataclass
class Understanding:
    """What the parser understood: the goal, and what it has to tell or ask the user."""

    goal: Goal
    notes: list[str] = field(default_factory=list)
    refusals: list[str] = field(default_factory=list)
    questions: list[str] = field(default_factory=list)


@dataclass
class Context:
    environment: Environment
    markers: MarkerMap | None
    mentions: list[list[str]] = field(default_factory=list)
    understanding: Understanding = field(default_factory=lambda: Understanding(Goal()))
    literals: list[GoalLiteral] = field(default_factory=list)
    separate: list[list[str]] = field(default_factory=list)
    #: Literals that repeat on purpose (one per tower of "two towers"): kept by _tidy.
    repeated: set[int] = field(default_factory=set)

    def ask(self, text: str) -> None:
        if text not in self.understanding.questions:
            self.understanding.questions.append(text)

    def refuse(self, text: str) -> None:
        if text not in self.understanding.refusals:
            self.understanding.refusals.append(text)

    def note(self, notes: list[str]) -> None:
        for text in notes:
            if text not in self.understanding.notes:
                self.understanding.notes.append(text)


def _resolve(ctx: Context, np: NounPhrase | None, role: Role, clause_ids: list[str]) -> Reference:
    if np is None:
        return Reference([], Mode.ONE, question="which object do you mean?")
    if np.pronoun == "one":
        # "hand me one": any one of the objects named last ("a block ... one")
        for ids in reversed(ctx.mentions):
            if not (set(ids) <= set(clause_ids) and clause_ids):
                return Reference(list(ids), Mode.ANY)
        question = "which one do you mean? Please name the object"
        ctx.ask(question)
        return Reference([], Mode.ONE, question=question)
    if np.pronoun is not None:
        want_many = np.pronoun == "them"
        for ids in reversed(ctx.mentions):
            if ids == clause_ids or (set(ids) <= set(clause_ids) and clause_ids):
                continue
            if (want_many and len(ids) > 1) or (not want_many and len(ids) == 1):
                return Reference(list(ids), Mode.ALL if want_many else Mode.ONE)
            if not want_many and len(ids) > 1:
                return Reference(list(ids), Mode.ANY)
        question = f"what does \"{np.text}\" refer to? Please name the object"
        ctx.ask(question)
        return Reference([], Mode.ONE, question=question)
    exclude = tuple(clause_ids) if clause_ids else tuple(
        next((ids for ids in reversed(ctx.mentions) if len(ids) == 1), [])
    )
    if np.other and clause_ids and len(clause_ids) > 1:
        exclude = ()
    ref = resolve(np, role, ctx.environment, ctx.markers, exclude=exclude)
    if ref.question:
        ctx.ask(ref.question)
    ctx.note(ref.notes)
    return ref


def _mention(ctx: Context, ref: Reference) -> None:
    if ref.ok:
        ctx.mentions.append(list(ref.ids))


def _restates_earlier(ctx: Context, clause: Clause) -> bool:
    """ "Push it." / "Put it there." after a part that already moves it: nothing new."""
    dest = clause.destination
    vague = dest is None or (dest.kind is Dest.TABLE_PLACE and dest.text.split()[:1] in (["there"], ["here"]))
    if not vague or not clause.objects or not ctx.literals or clause.verb in ("open", "give", "swap"):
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
    if kind is Dest.UNCLEAR and verb == "push" and dest is not None and dest.np is not None:
        dest.kind = kind = Dest.AT_POSITION  # "push a cube to the other cube": to where it stands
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
        _swap(ctx, clause)
        return
    if verb == "open":
        _open(ctx, clause)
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
        _push(ctx, clause)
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
    if kind is Dest.INSIDE or clause.sort or clause.separate:
        _inside(ctx, clause)
        return
    if kind is Dest.ON or verb == "stack":
        _stack(ctx, clause)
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
        ids = _objects(ctx, clause, Role.ITEM, allow_many=False)
        if ids:
            ctx.literals.append(Hold(object=ids[0]))
        return
    if verb == "put" and clause.text.split()[0] in ("sort", "organize", "organise", "arrange"):
        clause.sort = True
        _inside(ctx, clause)
        return
    ctx.ask(f"where should the object go (\"{clause.text}\")? {CAPABILITIES}")


def remember_objects(ctx: Context, clause: Clause) -> None:
    """Record the objects a clause names (a remark, a refused part) for later pronouns."""
    from leracs.planning.offline.lexicon import normalise, tokenize
    from leracs.planning.offline.phrases import find_np

    nps = list(clause.objects)
    if not nps:
        tokens = tokenize(normalise(clause.text))
        i = 0
        while i < len(tokens):
            np, j = find_np(tokens, i)
            if np is None:
                break
            nps.append(np)
            i = max(j, i + 1)
    for np in reversed(nps):  # the first one named (the object) is the one "it" means later
        ref = resolve(np, Role.ANY, ctx.environment, ctx.markers) if np.pronoun is None else None
        if ref is not None and ref.ok:
            ctx.mentions.append(ref.ids)


def _objects(ctx: Context, clause: Clause, role: Role, allow_many: bool = True) -> list[list[str]]:
    """The objects of *clause*, as one id list per object slot (a choice holds several ids)."""
    out: list[list[str]] = []
    if not clause.objects and ctx.mentions:
        clause.objects = [NounPhrase(text="it", pronoun="it")]  # "Red block. Give."
    if not clause.objects:
        ctx.ask(f"which object do you mean in \"{clause.text}\"?")
        return out
    clause_ids: list[str] = []
    for np in clause.objects:
        ref = _resolve(ctx, np, role, clause_ids)
        if not ref.ok:
            continue
        if clause_ids and set(ref.ids) <= set(clause_ids) and not np.other:
            continue  # "the red block, the red one": the same object again
        _mention(ctx, ref)
        clause_ids += ref.ids
        if ref.mode is Mode.ALL:
            out += [[m] for m in ref.ids]
        else:
            out.append(list(ref.ids))
    if not allow_many and len(out) > 1:
        ctx.ask(
            "I can hold only one object at a time; which one do you mean: "
            + ", ".join(describe_id(ids[0], ctx.environment) for ids in out) + "?"
        )
        return []
    return out


def _give(ctx: Context, clause: Clause) -> None:
    slots = _objects(ctx, clause, Role.ITEM, allow_many=False)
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
        ref = _resolve(ctx, np, Role.HOLDER, [])
        if not ref.ok:
            continue
        _mention(ctx, ref)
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
        containers = _resolve(ctx, dest.np, Role.CONTAINER, [])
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
    slots = _objects(ctx, clause, Role.ITEM)
    if not slots:
        return
    _mention(ctx, containers)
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


def _stack(ctx: Context, clause: Clause) -> None:
    dest = clause.destination
    if clause.top is not None and (dest is None or dest.np is None):
        # "a tower with X on top": X on one of the other blocks
        top = _resolve(ctx, clause.top, Role.ITEM, [])
        if not top.ok:
            return
        _mention(ctx, top)
        others = clause.objects or [NounPhrase(text="the other blocks", kind="cube", plural=True, other=True)]
        bases: list[str] = []
        for np in others:
            ref = _resolve(ctx, np, Role.ITEM, top.ids)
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
    slots = _objects(ctx, clause, Role.ITEM)
    if not slots:
        return
    clause_ids = [m for ids in slots for m in ids]
    support = _resolve(ctx, dest.np, Role.ITEM, clause_ids)
    if not support.ok:
        return
    _mention(ctx, support)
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
        slots = _objects(ctx, clause, Role.ITEM)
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


def _on_table(ctx: Context, clause: Clause) -> None:
    for ids in _objects(ctx, clause, Role.ITEM):
        ctx.literals.append(OnTable(object=ids))


def _push(ctx: Context, clause: Clause) -> None:
    dest = clause.destination
    assert dest is not None
    slots = _objects(ctx, clause, Role.ITEM, allow_many=dest.kind in (Dest.DIRECTIONS, Dest.BESIDE))
    if not slots:
        return
    if dest.kind is Dest.DIRECTIONS:
        for ids in slots:
            ctx.literals.append(Push(object=ids, directions=dest.directions))
        return
    clause_ids = [m for ids in slots for m in ids]
    role = Role.ITEM if dest.kind in (Dest.AT_POSITION, Dest.TOWARD) else Role.ANY
    target = _resolve(ctx, dest.np, role, clause_ids)
    if not target.ok:
        return
    _mention(ctx, target)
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


def _swap(ctx: Context, clause: Clause) -> None:
    slots = _objects(ctx, clause, Role.ITEM)
    if len(slots) != 2 or any(len(ids) != 1 for ids in slots):
        ctx.ask(f"which two objects should swap places (\"{clause.text}\")?")
        return
    (a,), (b,) = slots
    if clause.destination is not None and clause.destination.kind is Dest.INSIDE:
        ctx.ask("I did not understand what to swap; please name the two objects")
        return
    ctx.literals += [AtPositionOf(object=[a], target=[b]), AtPositionOf(object=[b], target=[a])]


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
