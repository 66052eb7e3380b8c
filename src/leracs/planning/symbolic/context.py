"""What the parser knows while it reads: the Environment, earlier mentions (for "it",
"them", "one"), the literals so far, and what to tell or ask the user; resolving a noun
phrase in that context."""

from __future__ import annotations

from dataclasses import dataclass, field

from leracs.planning.goal import (
    Goal,
    GoalLiteral,
)
from leracs.planning.symbolic.clauses import Clause
from leracs.planning.symbolic.references import (
    Mode,
    NounPhrase,
    Reference,
    Role,
    all_blocks_question,
    describe_id,
    fits_role,
    kind_matches,
    resolve,
)
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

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
    #: The instruction says any one will do ("whichever", "one of the cases"): "the block" may be either.
    loose: bool = False
    #: The instruction names rectangles somewhere ("all the blocks and rectangles"): "all the blocks" is the cubes.
    rectangles_named: bool = False
    #: Where each clause's mentions start in :attr:`mentions` (the clause read now is the last).
    starts: list[int] = field(default_factory=list)

    def begin_clause(self) -> None:
        self.starts.append(len(self.mentions))

    def previous_clause_mentions(self) -> list[list[str]]:
        """The mentions of the clause before the one read now."""
        if len(self.starts) < 2:
            return []
        return self.mentions[self.starts[-2] : self.starts[-1]]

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


def resolve_in(ctx: Context, np: NounPhrase | None, role: Role, clause_ids: list[str]) -> Reference:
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
    if np.pronoun == "it" and role is Role.ITEM and not clause_ids:
        before = [ids[0] for ids in ctx.previous_clause_mentions() if len(ids) == 1 and _fits(ctx, ids[0], role)]
        if len(set(before)) > 1:  # "put the red cube on the blue cube and give it to me": which one?
            names = " or ".join(describe_id(m, ctx.environment) for m in dict.fromkeys(before))
            question = f'what does "{np.text}" refer to: {names}?'
            ctx.ask(question)
            return Reference([], Mode.ONE, question=question)
    if np.pronoun is not None:
        want_many = np.pronoun == "them"
        for ids in reversed(ctx.mentions):
            if ids == clause_ids or (set(ids) <= set(clause_ids) and clause_ids):
                continue
            if role in (Role.ITEM, Role.CONTAINER) and not all(_fits(ctx, m, role) for m in ids):
                continue  # "it" as the thing moved is not the case named last, nor "in it" the cube
            if (want_many and len(ids) > 1) or (not want_many and len(ids) == 1):
                return Reference(list(ids), Mode.ALL if want_many else Mode.ONE)
            if not want_many and len(ids) > 1:
                return Reference(list(ids), Mode.ANY)
        if want_many and not any(len(ids) > 1 for ids in ctx.mentions):
            # "stack em", "swap them" with nothing named before: the two objects there are
            pair = resolve(NounPhrase(text="them", kind="thing", plural=True), role, ctx.environment, ctx.markers)
            if pair.ok and len(pair.ids) == 2:
                return Reference(list(pair.ids), Mode.ALL)
        question = f"what does \"{np.text}\" refer to? Please name the object"
        ctx.ask(question)
        return Reference([], Mode.ONE, question=question)
    exclude = tuple(clause_ids) if clause_ids else tuple(
        next((ids for ids in reversed(ctx.mentions) if len(ids) == 1 and _same_kind(ctx, ids[0], np)), [])
        or next((ids for ids in reversed(ctx.mentions) if len(ids) == 1 and np.other and _fits(ctx, ids[0], role)), [])
        or next((ids for ids in reversed(ctx.mentions) if len(ids) == 1), [])
    )
    if np.other and clause_ids and len(clause_ids) > 1:
        exclude = ()
    for place in np.places:  # "the case next to it": the object named last
        if place.anchor is not None and place.anchor.pronoun is not None and place.anchor_ids is None:
            place.anchor_ids = next((ids for ids in reversed(ctx.mentions) if ids), None)
    ref = resolve(np, role, ctx.environment, ctx.markers, exclude=exclude, loose=ctx.loose)
    if ref.question:
        ctx.ask(ref.question)
    ctx.note(ref.notes)
    return ref


def anchor_on_object(ctx: Context, np: NounPhrase, clause: Clause) -> None:
    """ "put the fuse in the holder next to it": "it" is the clause's object, even before
    that object is resolved."""
    for place in np.places:
        if place.anchor is not None and place.anchor.pronoun == "it" and clause.objects:
            first = clause.objects[0]
            ref = resolve(first, Role.ANY, ctx.environment, ctx.markers) if first.pronoun is None else None
            if ref is not None and ref.ok and len(ref.ids) == 1:
                place.anchor_ids = list(ref.ids)


def mention(ctx: Context, ref: Reference) -> None:
    if ref.ok:
        ctx.mentions.append(list(ref.ids))


def remember_objects(ctx: Context, clause: Clause, role: Role = Role.ANY) -> None:
    """Record the objects a clause names (a remark, a refused part) for later pronouns; a
    part that only picks objects up names things to move (*role* ITEM: "the red thing")."""
    from leracs.planning.symbolic.lexicon import normalise, tokenize
    from leracs.planning.symbolic.phrases import find_np

    nps = list(clause.objects)
    if not nps:
        tokens = tokenize(normalise(clause.text))
        if tokens[:1] and tokens[0].text == "not":
            return  # "..., not the middle one, ...": ruled out, never what "it" means later
        i = 0
        while i < len(tokens):
            np, j = find_np(tokens, i)
            if np is None:
                break
            nps.append(np)
            i = max(j, i + 1)
    for np in reversed(nps):  # the first one named (the object) is the one "it" means later
        ref = resolve(np, role, ctx.environment, ctx.markers) if np.pronoun is None else None
        kindless = ref is not None and role is Role.ANY and np.kind in (None, "thing") and bool(np.places)
        if kindless and ref is not None and resolve(np, Role.ITEM, ctx.environment, ctx.markers).ids != ref.ids:
            continue  # "the third one from the left, hand it to me": counting the cases or not?
        if ref is not None and ref.ok:
            ctx.mentions.append(ref.ids)


def objects_of(ctx: Context, clause: Clause, role: Role, allow_many: bool = True) -> list[list[str]]:
    """The objects of *clause*, as one id list per object slot (a choice holds several ids)."""
    out: list[list[str]] = []
    if not clause.objects and ctx.mentions:
        clause.objects = [NounPhrase(text="it", pronoun="it")]  # "Red block. Give."
    if not clause.objects:
        ctx.ask(f"which object do you mean in \"{clause.text}\"?")
        return out
    unsure = next((q for np in clause.objects if (q := all_blocks_question(np, ctx.environment))), None)
    if unsure is not None and not ctx.rectangles_named:
        ctx.ask(unsure)
        return out
    clause_ids: list[str] = []
    for np in clause.objects:
        ref = resolve_in(ctx, np, role, clause_ids)
        if not ref.ok:
            continue
        if clause_ids and set(ref.ids) <= set(clause_ids) and not np.other:
            continue  # "the red block, the red one": the same object again
        mention(ctx, ref)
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


def _same_kind(ctx: Context, marker: str, np: NounPhrase) -> bool:
    """Whether the object with *marker* is of the kind *np* names ("the other cube" excludes
    the cube named last, not the case it went into)."""
    entity = ctx.environment.by_marker(marker)
    return entity is not None and np.kind not in (None, "thing") and kind_matches(entity, np.kind)


def _fits(ctx: Context, marker: str, role: Role) -> bool:
    entity = ctx.environment.by_marker(marker)
    return entity is not None and fits_role(entity, role)
