"""Language -> goal: a rule-based semantic parser for tabletop and fuse-rack instructions.

The instruction is normalised and tokenised (:mod:`lexicon`: marker ids in any form,
lemmas, typo correction), split into sentences and clauses; a sentence that describes a
tower by order is read whole (:mod:`towers`); every other clause is restated as a
command whatever its form -- a wish, an end state, a passive, a bare description
(:mod:`requests`) -- and classified (:mod:`clauses`, reading noun phrases and
destinations with :mod:`phrases`). Each clause adds goal literals (:mod:`literals`);
noun phrases are resolved against the Environment (:mod:`references`): pronouns ("it",
"them", "one") refer back to earlier objects, "the other block" excludes the one just
named, an elliptic clause inherits the verb before it, and "no, the red case" corrects
the clause before. The result is an :class:`Understanding`: the :class:`Goal`, notes,
refusals of parts the robot cannot do, and questions when something is ambiguous or not
understood (then the goal is empty and nothing is planned).
"""

from __future__ import annotations

from itertools import pairwise

from leracs.planning.goal import Goal
from leracs.planning.symbolic import lexicon
from leracs.planning.symbolic.bare_ids import name_objects
from leracs.planning.symbolic.clauses import Clause, ClauseKind, classify, split_clauses, steps_of
from leracs.planning.symbolic.conditions import ask_if_forbidden, condition_checked
from leracs.planning.symbolic.corrections import (
    alternative,
    correct,
    correction,
    excludes_from,
    names_again,
    retracting_action,
    takes_back,
)
from leracs.planning.symbolic.counts import corrected_pushes, count_at, push_modifier, pushes_for
from leracs.planning.symbolic.forms import in_words as form_in_words
from leracs.planning.symbolic.framing import (
    drop_asides,
    indifferent,
    join_fragments,
    purpose_split,
    reframed,
    tower_command,
    with_antecedent,
)
from leracs.planning.symbolic.headings import brackets_as_commas, numbered_steps, without_addressee, without_heading
from leracs.planning.symbolic.lexicon import (
    CONDITION_WORDS,
    KIND_WORDS,
    Token,
    normalise,
    sentences,
    tokenize,
)
from leracs.planning.symbolic.literals import (
    CAPABILITIES,
    Context,
    Understanding,
    act,
    finish_picks,
    remember_objects,
    tidy,
    vice_versa,
)
from leracs.planning.symbolic.manners import reasons_as_remarks
from leracs.planning.symbolic.merging import merge
from leracs.planning.symbolic.notation import in_words
from leracs.planning.symbolic.ordering import sentences_in_order
from leracs.planning.symbolic.parts import CONTAINER_KINDS, bare_np, fronted_object, has_verb, join_parts, np_end
from leracs.planning.symbolic.phrases import Dest, Destination, parse_np
from leracs.planning.symbolic.references import NounPhrase, Role
from leracs.planning.symbolic.requests import restate
from leracs.planning.symbolic.rewording import in_english
from leracs.planning.symbolic.sliding import described_beside
from leracs.planning.symbolic.spatial import ordinals_carried
from leracs.planning.symbolic.towers import read_tower
from leracs.planning.symbolic.unknowns import asks_unknown
from leracs.planning.symbolic.until import until_contact
from leracs.planning.symbolic.viewpoint import as_robot_sees
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

__all__ = ["CAPABILITIES", "Understanding", "read_instruction"]


def _same_as_before(part: list[Token]) -> Clause | None:
    """ "do the same with the green one", "same for the blue block", "likewise the green one"."""
    texts = [t.text for t in part]
    if "same" not in texts[:4] and texts[:1] not in (["likewise"], ["ditto"]):
        return None
    k = texts.index("same") + 1 if "same" in texts[:4] else 1
    while k < len(part) and texts[k] in ("thing", "with", "for", "to", "goes", "go", "applies", "again"):
        k += 1
    np, end = parse_np(part, k)
    if np is None or np.pronoun is not None:
        return None
    place = None
    if texts[end : end + 1] in (["and"], ["into"], ["in"], ["on"], ["onto"], ["to"]):
        place, _ = parse_np(part, end + 1)  # "do the same with the blue cube and the blue case"
    same = Clause(ClauseKind.SAME, " ".join(t.surface for t in part), objects=[np])
    if place is not None and place.pronoun is None:
        same.destination = Destination(Dest.UNCLEAR, place)  # its kind: the one of the clause it repeats
    return same


def _clauses_of(tokens: list[Token]) -> list[Clause]:
    """The clauses of one sentence (a tower described by order is one clause per storey)."""
    tower = read_tower(tokens)
    text = " ".join(t.surface for t in tokens)
    if tower is not None:
        if tower.top is not None:
            return [Clause(ClauseKind.ACTION, text, verb="stack", objects=tower.rest, top=tower.top)]
        return [
            Clause(ClauseKind.ACTION, text, verb="stack", objects=[upper], destination=Destination(Dest.ON, lower))
            for lower, upper in zip(tower.chain, tower.chain[1:], strict=False)
        ]
    out: list[Clause] = []
    parts = split_clauses(tokens)
    joined = frozenset(id(b) for a, b in pairwise(tokens) if a.text in ("and", "then"))
    for part in join_parts(drop_asides(parts, steps_of(tokens, parts)), joined):
        verbless_after_action = (
            bool(out) and out[-1].kind == ClauseKind.ACTION and bare_np(part[: np_end(part)]) is not None
        )
        if _condition(part):
            out.append(Clause(ClauseKind.CONDITION, " ".join(t.surface for t in part)))
            continue
        same = _same_as_before(part)
        if same is not None:
            out.append(same)
            continue
        place = bare_np(part) if out and out[-1].kind == ClauseKind.SAME and out[-1].destination is None else None
        if place is not None and place.kind in CONTAINER_KINDS:
            out[-1].destination = Destination(Dest.UNCLEAR, place)  # "the same with the blue cube and the blue case"
            continue
        if out and out[-1].verb == "push" and id(part[0]) in joined and _only_pushes(part):
            part = [
                Token("rightwards", False, "right"),
                *part[1:],
            ]  # "push it forward, then right": a push, no "right!"
        part = fronted_object(part)
        restated = restate(part)
        held = restated is not part and restated[0].text in ("pick", "give")  # "..., and the fuse in my hand"
        if (verbless_after_action and not has_verb(part) and not held) or names_again(part):
            restated = part
        pieces = [part] if restated is part else split_clauses(restated)
        part_text = " ".join(t.surface for t in part)
        for piece in pieces:
            said = part_text if len(pieces) == 1 else " ".join(t.surface for t in piece)
            out.append((None if out else described_beside(piece, said)) or classify(piece, said))
    return out


def _only_pushes(part: list[Token]) -> bool:
    """Whether *part* is "right" with only a count after it ("right", "right once", "right twice")."""
    return part[0].text == "right" and all(
        count_at(part, k)[0] is not None or part[k].text in ("times", "time") for k in range(1, len(part))
    )


def _condition(part: list[Token]) -> bool:
    """ "if the red cube is in the blue case", "unless the box is full": a condition on the
    scene (not "if you can", "if possible"), which the planner cannot check before acting."""
    texts = [t.text for t in part]
    if not texts or texts[0] not in CONDITION_WORDS:
        return False
    np, end = parse_np(part, 1)
    return np is not None and np.pronoun is None and texts[end : end + 1] in (["is"], ["are"], ["has"], ["was"])


def _sentence_clauses(tokens: list[Token]) -> list[Clause]:
    """The clauses of one sentence; with a purpose clause that asks for something, the
    words before it only name objects ("move the cube so that it ends up in the box")."""
    split = purpose_split(tokens)
    if split is None:
        return _clauses_of(tokens)
    before, purpose = split
    purpose, rest = _then_split(purpose)
    tail = _sentence_clauses(rest) if rest else []
    wanted = _clauses_of(with_antecedent(purpose, before))
    if not any(c.kind == ClauseKind.ACTION for c in wanted):
        return [*_clauses_of(before), *tail]
    named = [
        Clause(ClauseKind.FILLER, c.text, objects=c.objects) for c in _clauses_of(before) if c.kind != ClauseKind.REFUSE
    ]
    return [*named, *wanted, *tail]


def _then_split(tokens: list[Token]) -> tuple[list[Token], list[Token]]:
    """(the words up to a following "then" step, the words of that step): "..., each into
    the case of its own colour, then put the rectangles ..." ends the restatement there."""
    for j in range(1, len(tokens) - 1):
        if tokens[j].text == "then":
            end = j - 1 if tokens[j - 1].text in (",", "and") else j
            return tokens[:end], tokens[j + 1 :]
    return tokens, []


#: Words that add a task rather than replace one ("no wait, also give me the red cube").
_ADDING: frozenset[str] = lexicon.word_set("language._ADDING")


def read_instruction(instruction: str, environment: Environment, markers: MarkerMap | None = None) -> Understanding:
    """Parse *instruction* into a goal over *environment* (markers give "middle" and such)."""
    seen, facing = as_robot_sees(in_english(form_in_words(in_words(instruction))))
    plain = brackets_as_commas(without_heading(numbered_steps(without_addressee(seen))))
    text = name_objects(normalise(plain), environment)
    ctx = Context(environment, markers, loose=indifferent(text))
    if facing:
        ctx.note(
            [
                'you face me, so I took your left and right mirrored, and "toward me" as away from me; '
                "sides below are as I see them"
            ]
        )
    clauses: list[Clause] = []
    pending_correction = False
    read = sentences_in_order(_counts_joined([tokenize(s) for s in sentences(text)]))
    ctx.note([f'reading "{t.surface}" as "{t.text}"' for tokens in read for t in tokens if t.guessed])
    ctx.rectangles_named = any(KIND_WORDS.get(t.text) == "rectangle" for tokens in read for t in tokens)
    for tokens in join_fragments([reframed(_plain(tokens)) for tokens in read]):
        for clause in _sentence_clauses(tower_command(tokens)):
            words = [Token(w, False, w) for w in clause.text.split()]
            last = next((c for c in reversed(clauses) if c.kind == ClauseKind.ACTION), None)
            if last is not None and excludes_from(last, words):
                continue  # "give me a cube, but not the blue one"
            if last is not None and clause.kind == ClauseKind.FILLER and alternative(words):
                ctx.ask(f'do you mean "{last.text}" or "{clause.text}"? Please say which one')
                continue
            if last is not None and takes_back(words):
                last.kind = ClauseKind.FILLER  # "yellow on green? no, skip that one"
                pending_correction = False
                continue
            retracted = retracting_action(clause, words) if last is not None else None
            if retracted is not None:
                clause, words, pending_correction = retracted, words[-len(retracted.text.split()) :], True
            fix = correction(clause, words) if last is not None else None
            if (
                fix is None
                and pending_correction
                and last is not None
                and clause.kind in (ClauseKind.ELLIPSIS, ClauseKind.CONJUNCT, ClauseKind.UNKNOWN)
            ):
                fix = correction(clause, [Token("no", False, "no"), *words])
            if (
                fix is None
                and pending_correction
                and last is not None
                and clause.kind == ClauseKind.ACTION
                and not _ADDING & {w.text for w in words}
            ):
                last.kind = ClauseKind.FILLER  # "..., no wait, hand it to me": retracted; its objects stay for "it"
            pending_correction = False
            if fix is not None and last is not None:
                if fix == (None, None):
                    pending_correction = True
                else:
                    correct(last, *fix)
                continue
            clauses.append(clause)
    clauses = merge(clauses)
    previous: Clause | None = None
    for k, clause in enumerate(clauses):
        ctx.begin_clause()
        if asks_unknown(ctx, clause):
            continue
        if _only_picks_up_for(clause, clauses[k + 1 : k + 2]):
            remember_objects(ctx, clause, Role.ITEM)  # "take both cubes and put them in the blue case"
            continue
        if clause.kind == ClauseKind.REFUSE:
            if clause.text.split()[:2] in (["look", "at"], ["see"]) or clause.text.startswith("look at"):
                remember_objects(ctx, clause)
                continue
            ctx.refuse(f'I cannot {clause.message}, so I left out "{clause.text}"')
            remember_objects(ctx, clause)
        elif clause.kind == ClauseKind.CONDITION:
            condition_checked(ctx, clause, text)
        elif clause.kind == ClauseKind.UNKNOWN:
            ctx.ask(f'I do not understand "{clause.text}"; {CAPABILITIES}. What should I do instead?')
        elif clause.kind == ClauseKind.VICE_VERSA:
            vice_versa(ctx)
        elif clause.kind == ClauseKind.ACTION:
            before = len(ctx.literals)
            act(ctx, clause)
            previous = clause
            if "again" in clause.text.lower().split():  # "push it right, push it right again": twice
                ctx.repeated |= {id(lit) for lit in ctx.literals[before:]}
        elif clause.kind == ClauseKind.ELLIPSIS and previous is not None:
            verb = previous.verb
            dest = clause.destination
            placed = dest is not None and dest.kind in (Dest.INSIDE, Dest.ON, Dest.UNCLEAR)
            if verb in ("open", "give", "pick", "take") and placed:
                verb = "put"  # "open the drawers and the fuse in the middle one"
            if dest is not None and dest.kind is Dest.TO_USER:
                verb = "give"  # "both holders open then fuse to me"
            inherited = Clause(
                ClauseKind.ACTION,
                clause.text,
                verb=verb,
                objects=clause.objects or [NounPhrase(text="it", pronoun="it")],
                destination=clause.destination,
                sort=clause.sort,
                separate=clause.separate,
            )
            act(ctx, inherited)
        elif clause.kind == ClauseKind.ELLIPSIS or (
            clause.kind == ClauseKind.CONJUNCT and clause.destination is not None
        ):
            ctx.ask(f'what should I do with "{clause.text}"? {CAPABILITIES}')
        else:
            remember_objects(ctx, clause)  # a remark ("there are two blocks"): its objects can be "it" later
    finish_picks(ctx)
    ask_if_forbidden(ctx, clauses)
    und = ctx.understanding
    literals = [] if und.questions else tidy(ctx.literals, ctx.repeated)
    und.goal = Goal(literals=literals, separate=[] if und.questions else ctx.separate)
    if not literals and not und.questions:
        if und.refusals:
            und.questions += [*und.refusals, "What should I do instead?"]
        else:
            und.questions.append(
                f'I did not understand what to do in "{instruction.strip()}"; {CAPABILITIES}. What should I do?'
            )
    return und


def _counts_joined(read: list[list[Token]]) -> list[list[Token]]:
    """A sentence that only says how far to push ("Twice.") joins the sentence before it."""
    out: list[list[Token]] = []
    for tokens in read:
        if out and push_modifier(tokens):
            out[-1] = [*out[-1], Token(",", False, ","), *tokens]
        else:
            out.append(tokens)
    return out


def _plain(tokens: list[Token]) -> list[Token]:
    """One sentence with pushes corrected or said first in the plain shape, and reasons before
    ", so" as remarks."""
    plain = ordinals_carried(pushes_for(corrected_pushes(until_contact(tokens))))
    return reasons_as_remarks(plain, lambda rest: restate(rest) is not rest)


def _only_picks_up_for(clause: Clause, after: list[Clause]) -> bool:
    """Whether *clause* only picks objects up ("take both cubes") for the next clause to
    place them ("and put them in the blue case"): the objects are named, nothing is held."""
    if clause.kind != ClauseKind.ACTION or clause.verb not in ("take", "pick") or clause.destination is not None:
        return False
    nxt = after[0] if after else None
    return (
        nxt is not None
        and nxt.kind == ClauseKind.ACTION
        and nxt.verb in ("put", "move", "stack")
        and nxt.destination is not None
        and bool(nxt.objects)
        and nxt.objects[0].pronoun in ("it", "them")
    )
