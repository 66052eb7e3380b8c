"""Feedback on the plan under review read as edits of its goal (the symbolic planner's
short edits, then its feedback reader, then the instruction and the feedback read as one
text), and the replies that say what changed, or what could not be read.

A sentence of comma-joined clauses is read clause by clause; a remark beside an edit ("red
is yucky") and a restatement of it ("i said blue") change nothing.
"""

from __future__ import annotations

import re

from leracs.planning.dialogue_state import Act, DialogueState, Pending, Reading
from leracs.planning.goal import Goal, GoalLiteral
from leracs.planning.plan import TaskPlan
from leracs.planning.symbolic import answers, discourse, lexicon
from leracs.planning.symbolic import goal_edits as edits
from leracs.planning.symbolic.goal_edits import revise_goal
from leracs.planning.symbolic.goal_edits.pushes import push_params
from leracs.planning.symbolic.goal_edits.steps import step_edit
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS, tokenize
from leracs.planning.symbolic.references import describe_id, list_objects
from leracs.planning.symbolic.wording import literal_in_words
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

#: An approval word before an edit ("ok, leave the red cube", "good, but into the blue case").
_ASSENT_LEAD = re.compile(
    r"^(?:(?:" + "|".join(sorted(lexicon.word_set("discourse.ASSENT") - {"right"}, key=len, reverse=True))
    + r")\b(?!\s+with\b)\s*,?\s*|right\s*[,.!]\s*)?"  # "right one first", "begin with": no assent
    r"(?:but\s+)?"
)


# ---- edits of the goal under review ------------------------------------------------------------
def edit_goal(
    state: DialogueState,
    current: Goal,
    instruction: str,
    parts: list[str],
    env: Environment,
    markers: MarkerMap | None,
    plan: TaskPlan | None,
    short_only: bool = False,
) -> Reading | None:
    """*parts* as edits of the *current* goal (read from *instruction*), or None; with
    *short_only*, None unless every part is one of the short edits."""
    literals: list[GoalLiteral] = list(current.literals)
    unread: list[str] = []
    reordered = False
    focus = list(state.focus)
    answers: list[str] = []
    read: list[str] = []  # the sentences read as edits
    for part in _joined_swaps(parts):
        body = _ASSENT_LEAD.sub("", part).strip()
        body = discourse.rewrite(body) if body != part.strip() else body  # "si, y tambien ...": "also ..."
        body = re.sub(r"^and\s+(?=not\b|no\b)", "", body)  # "... and not the red cube"
        # "no. other case", not "other way round"
        body = re.sub(r"^((?:use|take|choose|pick|try)\s+)?other\b(?!\s+way\b)", r"\1the other", body)
        if not body:
            continue
        swaps = edits.other_swaps(body, literals, env)
        if swaps is not None and len(swaps) != 1:  # "the other one": which one, when it may mean several
            return which_other(swaps, env, body)
        if swaps:
            literals = edits.replace_id(literals, *swaps[0])
            continue
        if _WHY.match(body):  # a question about the plan: say where its goal comes from
            answers.append(f'The plan does that because the instruction was "{instruction or current.summary}".')
            continue
        gone = edits.dropped(body, literals, env, markers, focus)
        if gone and len(gone) == len(literals):
            return _instead(gone, answers, instruction, env)
        new, moved = _one_edit(body, literals, env, markers, focus)
        if new is None and _CLAUSE_BREAK.search(body):  # "only the first part, no pushing"
            new, moved = _clauses(body, literals, env, markers, focus)
        reordered = reordered or moved
        if new is None:
            meant = edits.meant_swaps(body, literals, env, markers)
            if meant is not None and len(meant) > 1:  # "the blue one": the blue cube or the blue case?
                return which_other(meant, env)
            unread.append(body)
        else:
            literals = new
            read.append(body)
    # "oops, red! i meant the red cube": a sentence that says again what another one did
    unread = [
        b
        for b in unread
        if not _repeats(b, read)
        and not _already_left_out(b, read, literals, env, markers)
        and not (read and discourse.is_remark(b))  # "ah, i have muddled that. blue block in the blue tray"
    ]
    if unread and short_only:
        return None
    if unread:
        previous = current.model_copy(update={"literals": literals})
        revision = revise_goal(". ".join(unread), previous, env, markers, instruction)
        if revision.agreed:
            pass
        elif revision.goal.literals and not revision.understanding.questions and revision.changes:
            literals = list(revision.goal.literals)
        elif read and not same_literals(literals, current.literals):
            return unreadable(". ".join(unread), revision.understanding)  # the edits read so far are not lost
        else:
            joined = read_instruction(f"{instruction}. {'. '.join(unread)}", env, markers)
            if not joined.goal.literals or joined.questions or same_literals(joined.goal.literals, literals):
                if not revision.goal.literals and revision.changes and not revision.understanding.questions:
                    return _nothing_left(literals, answers, env)  # "leave the red cube where it is": all of it
                return unreadable(". ".join(unread), revision.understanding)
            literals = _with_earlier_edits(list(joined.goal.literals), instruction, literals, env, markers)
    if answers and same_literals(literals, current.literals):
        return Reading(act=Act.CONFIRM, reply=" ".join(answers) + " I kept it.", focus=focus)
    return edited(current, literals, env, plan, markers, reordered)


_RESTATING = re.compile(r"^(?:i (?:said|meant|mean|wanted)|as i said|like i said)\b\s*")


def _repeats(body: str, read: list[str]) -> bool:
    """ "i said blue" beside "the blue one": a sentence that only says again words of the
    edits read in the turn."""
    words = re.findall(r"#?\w+", _RESTATING.sub("", body))
    short = _RESTATING.match(body) is not None or len(words) <= 3  # "oops, red! i meant the red cube"
    return bool(read) and short and set(words) <= set(re.findall(r"#?\w+", " ".join(read)))


def _already_left_out(
    body: str, read: list[str], literals: list[GoalLiteral], env: Environment, markers: MarkerMap | None
) -> bool:
    """ "#0. not #4" after #0 took #4's place: the "not" names only what the goal no longer has."""
    match = re.match(r"^not\s+(?P<np>.+)$", body) or EDIT_PATTERNS["stay_closed"].match(body)
    if not read or match is None:
        return False
    named = edits.ids_of(match.group("np"), env, markers)
    return bool(named) and not set(named) & set(edits.goal_ids(literals))


_NOT_EITHER = re.compile(r"^(?:and\s+)?not\s+(?P<np>.+?)(?:\s+either)?$")


def _with_earlier_edits(
    joined: list[GoalLiteral], instruction: str, current: list[GoalLiteral], env: Environment, markers: MarkerMap | None
) -> list[GoalLiteral]:
    """The goal read from the instruction and the feedback as one text, with the instruction's
    own steps as earlier turns edited them ("push it left once" - "once more" - "and forward
    after that": left twice, then forward)."""
    said = list(read_instruction(instruction, env, markers).goal.literals)
    if not said or said == current or joined[: len(said)] != said:
        return joined
    return [*current, *joined[len(said) :]]


def _joined_swaps(parts: list[str]) -> list[str]:
    """ "and not the red case either. blue": one swap, "not the red case, blue"."""
    out: list[str] = []
    for part in parts:
        before = _NOT_EITHER.match(out[-1]) if out else None
        if before is not None and "," not in out[-1] and len(part.split()) <= 3 and discourse.bare_np(part):
            out[-1] = f"not {before.group('np')}, {part}"
        else:
            out.append(part)
    return out


def keeps_all(current: Goal, edited: Reading) -> bool:
    """The edit keeps every literal of *current* (it only adds, or changes nothing)."""
    return edited.goal is None or all(lit in edited.goal.literals for lit in current.literals)


def _one_edit(
    body: str, literals: list[GoalLiteral], env: Environment, markers: MarkerMap | None, focus: list[str]
) -> tuple[list[GoalLiteral] | None, bool]:
    """*literals* edited by one sentence of feedback (None when it is no edit), and whether
    the edit only reordered them."""
    numbered, reordered = step_edit(body, literals, lambda rest, some: _one_edit(rest, some, env, markers, focus)[0])
    if numbered is not None:  # "drop step 2", "step 2 should use the red case too"
        return numbered, reordered
    new = (
        push_params(body, literals)
        or edits.keep_out(body, literals, env, markers)
        or edits.place_for(body, literals, env, markers)
        or edits.swap(body, literals, env, markers)
        or edits.stack_order(body, literals, env, markers)
        or edits.flip(body, literals, env, markers)
        or edits.restack(body, literals, env, markers)
        or edits.about_it(body, literals, env, markers)
        or edits.drop_kind(body, literals, env, markers)
        or edits.drop_literal(body, literals, env, markers, focus)
        or edits.narrow(body, literals, env, markers)
        or edits.other(body, literals, env, markers)
        or edits.destination(body, literals, env, markers, focus)
        or edits.too(body, literals, env, markers)
        or edits.choose(body, literals, env, markers)
        or edits.rechoose(body, literals, env, markers)
        or edits.meant(body, literals, env, markers)
        or edits.restate(body, literals, env, markers)
    )
    if new is not None:
        return new, False
    moved = edits.reorder(body, literals, env, markers)
    if moved is not None:
        return moved, True
    return (literals, False) if _same_as(body, literals, env, markers) else (None, False)


#: Where one sentence of feedback holds several edits: a comma, a spoken "yeah" between them.
_CLAUSE_BREAK = re.compile(r",|\s+(?:yeah|yes|yep|ok|okay)\s+")


def _clauses(
    body: str, literals: list[GoalLiteral], env: Environment, markers: MarkerMap | None, focus: list[str]
) -> tuple[list[GoalLiteral] | None, bool]:
    """A sentence of comma-joined clauses, each an edit of its own (None unless every one is;
    a clause that says again what an earlier one did counts: "only the first part, no pushing")."""
    reordered = False
    original = literals
    before = ""
    for clause in (c.strip() for c in _CLAUSE_BREAK.split(body)):
        if not clause:
            continue
        # "and lets do the green one as well", "but the blue one in the blue case"
        clause = discourse.rewrite(re.sub(r"^(?:and|but)\s+", "", clause)) or clause
        if _says_again(clause, before):  # "the blue case, the blue one": the blue case, said again
            continue
        named = re.findall(r"#\d+", before)
        if len(set(named)) == 1:  # "skip #0, leave it shut": "it" is the marker the clause before named
            clause = re.sub(r"\bit\b", named[0], clause)
        before = clause
        new, moved = _one_edit(clause, literals, env, markers, focus)
        if new is None and (discourse.is_remark(clause) or _bare_verb(clause)):
            continue
        if new is None:
            again, _ = _one_edit(clause, original, env, markers, focus)
            if again is None or again == original or not all(lit in again for lit in literals):
                return None, False
            continue
        literals, reordered = new, reordered or moved
    return (literals, reordered) if literals != original or reordered else (None, False)


def _says_again(clause: str, before: str) -> bool:
    """ "the blue one" after "the blue case": a noun phrase with "one" for the head of the
    clause before it, and no word of its own."""
    words = set(re.findall(r"#?\w+", clause))
    return bool(before) and "one" in words and words - {"one"} <= set(re.findall(r"#?\w+", before))


_BARE_VERB_WORDS = lexicon.word_set("turns.BARE_VERB_WORDS")


def _bare_verb(clause: str) -> bool:
    """ "directly put", "just push it": a verb alone, restating a step the goal keeps."""
    core = [t.text for t in tokenize(clause) if t.text not in _BARE_VERB_WORDS and t.text != ","]
    return len(core) == 1 and core[0] in lexicon.VERBS


def edited(
    current: Goal,
    literals: list[GoalLiteral],
    env: Environment,
    plan: TaskPlan | None,
    markers: MarkerMap | None,
    reordered: bool = False,
) -> Reading:
    """The reading of an edit of *current* into *literals*: a confirmation where the plan
    already does that, else the edit with one sentence of what changed."""
    goal = Goal(literals=literals, separate=[g for g in current.separate if set(g) <= set(edits.goal_ids(literals))])
    focus = edits.goal_ids(literals)
    left = _left_in_place(current.literals, literals) or len(literals) < len(current.literals)  # steps dropped
    if not reordered and not left and (same_literals(literals, current.literals) or _plan_reaches(goal, plan, markers)):
        said = "; ".join(literal_in_words(lit, env) for lit in literals)
        return Reading(
            act=Act.CONFIRM, goal=goal, reply=f"The plan already does that ({said}); I kept it.", focus=focus
        )
    return Reading(act=Act.EDIT, goal=goal, reply=changes(current.literals, literals, env), focus=focus)


def which_other(swaps: list[tuple[str, str]], env: Environment, said: str = "the other one") -> Reading:
    if not swaps:
        return ask(f'I kept the plan: "{said}" names nothing else on the table. Say which object you mean.')
    said = " or ".join(f"{describe_id(new, env)} instead of {describe_id(old, env)}" for old, new in swaps)
    return ask(f"I kept the plan. Which do you mean: {said}?")


def _nothing_left(literals: list[GoalLiteral], answers: list[str], env: Environment) -> Reading:
    """An edit that would leave nothing to do: keep the plan and ask what to do instead."""
    said = "; ".join(literal_in_words(lit, env) for lit in literals)
    reply = f"I kept the plan ({said}): without that there is nothing left to do. What should I do instead?"
    return Reading(act=Act.ASK, reply=" ".join([*answers, reply]))


_WHY = re.compile(r"^(?:" + "|".join(lexicon.word_tuple("turns.WHY")) + r")\b")


def _instead(gone: list[GoalLiteral], answers: list[str], instruction: str, env: Environment) -> Reading:
    """ "don't put it in the red case" where that is the whole goal: ask what to do instead,
    and wait for the destination (an answer such as "the blue case" fills it)."""
    lit = gone[0]
    slots = lit.slots()
    where = slots.get("container") or slots.get("support") or []
    said = literal_in_words(lit, env)
    if len(gone) != 1 or len(where) != 1:
        reply = f"Then there is nothing left to do. What should I do instead of: {said}?"
        return Reading(act=Act.ASK, reply=" ".join([*answers, reply]))
    phrase = describe_id(where[0], env)
    kind = env.by_marker(where[0])
    options = [
        str(e.marker_id)
        for e in env.objects
        if kind is not None and e.kind == kind.kind and e.marker_id is not None and str(e.marker_id) != where[0]
    ]
    listed = f" ({list_objects(options, env)})" if options else ""
    question = f"Where should it go instead of {phrase}{listed}?"
    pending = Pending(question=question, slot="destination", phrase=phrase, options=options, instruction=said)
    return Reading(act=Act.ASK, reply=" ".join([*answers, f"I kept the plan ({said}).", question]), pending=pending)


def _same_as(body: str, literals: list[GoalLiteral], env: Environment, markers: MarkerMap | None) -> bool:
    """The sentence restates (part of) the goal ("the red cube goes in the red case", "the red
    case", "i meant red case"); a sentence of several clauses is read clause by clause instead
    (a reading of the whole may drop the clause that changes something)."""
    if _CLAUSE_BREAK.search(body) or re.search(r"\bbut\b", body):
        return False
    said = read_instruction(body, env, markers).goal.literals
    if said:
        return all(lit in literals for lit in said)
    meant = lexicon.EDIT_PATTERNS["meant"].match(body)
    named = edits.ids_of(meant.group("np") if meant is not None else body, env, markers)
    return len(named) == 1 and named[0] in edits.goal_ids(literals)


def _left_in_place(before: list[GoalLiteral], after: list[GoalLiteral]) -> list[str]:
    """The objects the goal *before* moves that the edited goal *after* no longer names: the plan
    for *before* still moves them, so it cannot stand for the edit (no confirmation)."""
    named = set(edits.goal_ids(after))
    moved = dict.fromkeys(m for lit in before for m in lit.slots().get("object", []))
    return [m for m in moved if m not in named]


def same_literals(a: list[GoalLiteral], b: list[GoalLiteral]) -> bool:
    return sorted(lit.model_dump_json() for lit in a) == sorted(lit.model_dump_json() for lit in b)


def _plan_reaches(goal: Goal, plan: TaskPlan | None, markers: MarkerMap | None) -> bool:
    if plan is None or markers is None or not plan.task_cohesion.task_sequence:
        return False
    from leracs.planning.corpus.judge import reaches

    return reaches(goal, plan, markers)


def changes(before: list[GoalLiteral], after: list[GoalLiteral], env: Environment) -> str:
    new = [lit for lit in after if lit not in before]
    gone = [lit for lit in before if lit not in after]
    out = []
    if new:
        out.append("now " + "; ".join(literal_in_words(lit, env) for lit in new))
    if gone:
        out.append("no longer " + "; ".join(literal_in_words(lit, env) for lit in gone))
    if not out:
        return "Changed the order: " + "; then ".join(literal_in_words(lit, env) for lit in after) + "."
    return "Changed: " + ", ".join(out) + "."


def unreadable(part: str, understanding: Understanding) -> Reading:
    return ask(
        f'I kept the plan: I did not understand "{part}". {answers.can_do()} Say e.g. "no, into the blue case", '
        '"also give me the red cube" or "leave the blue cube where it is", or press Enter to approve.'
    )


def ask(reply: str) -> Reading:
    return Reading(act=Act.ASK, reply=reply)
