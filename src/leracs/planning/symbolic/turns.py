"""Reading one user turn against the dialogue state (the symbolic planner's ``read_turn``).

In the order of DESIGN.md §1: an answer to the open question (the answer stands for the
words the question quoted, and the instruction is read again); an edit of the goal under
review (:mod:`.goal_edits`: its short edits, then its feedback reader, then the instruction
and the feedback read as one text); a confirmation (the edit leaves a goal the plan
already reaches: the plan stays); an approval in words; a follow-up about the objects in
focus after a plan was approved (:mod:`.follow_ups`: "now give it to me", "do the same
with the blue one"); and only then a new instruction. Nothing is thrown away: a turn that cannot be read keeps
the plan, and the reply quotes it and says what the robot can do.
"""

from __future__ import annotations

import re

from leracs.planning.dialogue_state import Act, DialogueState, Pending, Reading, TurnContext
from leracs.planning.goal import Goal, GoalLiteral
from leracs.planning.plan import TaskPlan
from leracs.planning.symbolic import answers, discourse, follow_ups, lexicon
from leracs.planning.symbolic import goal_edits as edits
from leracs.planning.symbolic.goal_edits import revise_goal, strip_openers
from leracs.planning.symbolic.goal_edits.pushes import push_params
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.lexicon import normalise, sentences, tokenize
from leracs.planning.symbolic.references import describe_id, list_objects
from leracs.planning.symbolic.wording import literal_in_words
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

_APPROVAL = re.compile(r"^(?:(?:" + "|".join(lexicon.word_tuple("turns.APPROVALS")) + r")\b[\s,.!]*)+$")
_CLOSERS = lexicon.word_tuple("turns._CLOSERS")
#: An approval word before an edit ("ok, leave the red cube", "good, but into the blue case").
_ASSENT_LEAD = re.compile(
    r"^(?:(?:" + "|".join(sorted(lexicon.word_set("discourse.ASSENT"), key=len, reverse=True)) + r")\b\s*,?\s*)?"
    r"(?:but\s+)?"
)
#: Words that drop the task under discussion for a new one.
_NEW_TASK_WORDS = "|".join(lexicon.word_tuple("turns.NEW_TASK"))
_NEW_TASK = re.compile(rf"\b(?:{_NEW_TASK_WORDS})\b")


_NEW_TASK_LEAD = re.compile(
    rf"^.*?\b(?:{_NEW_TASK_WORDS})\b[\s,.:;]*"
    r"(?:(?:" + "|".join(lexicon.word_tuple("turns.NEW_TASK_GLUE")) + r")\s+)*"
)
_FILLERS = re.compile(r"^(?:" + "|".join(lexicon.word_tuple("turns.OPENING_FILLERS")) + r")\b\s*,?\s*")


def _strip_all(text: str) -> str:
    previous = None
    while previous != text:
        previous = text
        text = strip_openers(_FILLERS.sub("", text).strip(" ,"))
    return text


def _spelled(sentence: str) -> str:
    """*sentence* with typos corrected by the lexicon ("teh" -> "the"); plurals and
    inflections stay as written."""
    words = []
    for token in tokenize(sentence):
        typo = token.text != token.surface and not token.plural and token.text.isalpha() and token.surface.isalpha()
        typo = token.guessed or (typo and lemmas_differ(token.surface, token.text))
        words.append(token.text if typo else token.surface)
    return re.sub(r"\s+,", ",", " ".join(words))


def lemmas_differ(surface: str, text: str) -> bool:
    """A correction, not an inflection: the corrected word does not start the written one."""
    return not surface.startswith(text[: max(1, len(text) - 1)])


def clean(text: str) -> list[str]:
    """The sentences of *text*, normalised, with openers ("no,", "sorry", "so, like") and
    closers ("please", "thanks") gone; sentences that were only those are dropped."""
    out = []
    for sentence in sentences(normalise(text)):
        sentence = _HESITATION.sub("", sentence).strip(" ,")  # "and uh then put it in ..."
        for said in _SELF_CORRECTION.split(sentence):  # "in the red case i meant red case"
            body = _clean_sentence(said)
            if body:
                out.append(body)
    return out


#: Hesitations anywhere in a turn: spoken fillers that carry nothing.
_HESITATION = re.compile(r"(?<![a-z])(?:" + "|".join(lexicon.word_tuple("turns.FILLERS")) + r")(?![a-z])\s*,?")
#: A restatement after the turn's own words ("... i meant red case"): a sentence of its own.
_SELF_CORRECTION = re.compile(r"(?<=[a-z])\s+(?=i (?:meant|mean)\s+\S)")


def _clean_sentence(sentence: str) -> str:
    """One sentence with openers, closers and polite words gone ("" when it was only those)."""
    body = _strip_all(discourse.rewrite(_spelled(sentence)))
    changed = True
    while changed and body:
        changed = False
        for closer in _CLOSERS:
            if body == closer or body.endswith(" " + closer) or body.endswith("," + closer):
                body = body[: -len(closer)].rstrip(" ,")
                changed = True
        stripped = re.sub(r"\b(ple+a+se|pl+e+z+)\b", "", body).strip(" ,")
        if stripped != body:
            body, changed = stripped, True
        body = _strip_all(body) if body else body
        rewritten = discourse.rewrite(body) if body else body
        if rewritten != body:
            body, changed = rewritten, True
    return body


def read_turn(state: DialogueState, text: str, context: TurnContext) -> Reading:
    """What *text* does to the conversation (see the module doc)."""
    environment, markers, plan = context.environment, context.markers, context.plan
    parts = answers.numbered(clean(_wrong_then_right(text)), environment)
    pending = state.pending
    goal = plan.goal if plan is not None else None  # the Goal under discussion: the one the plan was made for
    instruction = plan.intent.instruction if plan is not None and plan.intent is not None else ""
    steps = plan is not None and bool(plan.task_cohesion.task_sequence) and not state.approved
    if not text.strip():  # Enter approves a plan that can run; on an open question, it says how to go on
        if steps:
            return Reading(act=Act.APPROVE)
        if pending is not None:
            return answers.how_to_go_on(pending, environment)
        return _ask("There is no plan to approve yet; say what I should do.")
    approves = parts and all(_APPROVAL.match(p) for p in parts)
    if approves or _APPROVAL.match(normalise(text)) or discourse.assents(text):
        if steps:
            return Reading(act=Act.APPROVE, goal=goal, focus=state.focus)
        if pending is not None:
            return answers.reask(pending, text, environment)
        return _ask("There is no plan waiting for approval; say what I should do next.")
    if pending is not None and parts:
        answered = answers.answer(pending, parts, environment, markers)
        if answered is not None:
            return answered
    if not parts:
        if pending is not None:
            return answers.reask(pending, text, environment)
        return _ask(f'I did not understand "{text.strip()}". {answers.can_do()}')
    whole = " ".join(parts)
    # A goal the planner read but could not plan ("pushing it twice would hit the case"):
    # feedback may still edit it ("once then", "to the right instead").
    refused = plan is not None and not steps and not state.approved and pending is None
    if goal is not None and goal.literals and (steps or refused) and not _NEW_TASK.search(whole):
        pushed = push_params(normalise(text), list(goal.literals))  # "right, not left": "right," is no opener here
        edited: Reading | None
        if pushed is not None:
            edited = _edited(goal, pushed, environment, plan, markers)
        else:
            edited = _edit(state, goal, instruction, parts, environment, markers, plan)
        if edited is not None and edited.act is Act.EDIT and edited.goal is not None:
            edited = _not_an_addition(text, goal, edited)
        if edited is not None and edited.act is Act.ASK:
            edited = _replacement(text, parts, goal, environment, markers) or edited
        if refused and (edited is None or edited.act is not Act.EDIT or _keeps_all(goal, edited)):
            edited = None  # no plan to keep, confirm or add to: the turn is read as an instruction
        if edited is not None:
            return edited
    said = _NEW_TASK_LEAD.sub("", whole) if _NEW_TASK.search(whole) else text
    if state.approved and goal is not None and goal.literals:
        talked_about = [*(state.moved or state.focus), *edits.goal_ids(goal.literals)]
        other = follow_ups.other_than(whole, talked_about, environment)  # "now open the other holder too"
        follow = follow_ups.follow_up(state, goal, other, environment, markers)
        if follow is not None:
            return follow
        said = other if other != whole else said
    understanding = read_instruction(said, environment, markers)
    if not understanding.goal.literals and pending is not None and not _looks_like_task(understanding):
        return answers.reask(pending, text, environment)
    if not understanding.goal.literals and steps:
        return _unreadable(whole, understanding)
    return Reading(
        act=Act.INSTRUCTION,
        goal=understanding.goal if understanding.goal.literals else None,
        instruction=said.strip(),
        pending=answers.pending_of(understanding, said.strip(), environment),
        focus=edits.goal_ids(understanding.goal.literals),
    )


# ---- edits of the goal under review ------------------------------------------------------------
def _edit(
    state: DialogueState,
    current: Goal,
    instruction: str,
    parts: list[str],
    env: Environment,
    markers: MarkerMap | None,
    plan: TaskPlan | None,
) -> Reading | None:
    """*parts* as edits of the *current* goal (read from *instruction*), or None."""
    literals: list[GoalLiteral] = list(current.literals)
    unread: list[str] = []
    reordered = False
    focus = list(state.focus)
    answers: list[str] = []
    for part in parts:
        body = re.sub(r"^and\s+(?=not\b|no\b)", "", _ASSENT_LEAD.sub("", part).strip())  # "... and not the red cube"
        # "no. other case", not "other way round"
        body = re.sub(r"^((?:use|take|choose|pick|try)\s+)?other\b(?!\s+way\b)", r"\1the other", body)
        if not body:
            continue
        swaps = edits.other_swaps(body, literals, env)
        if swaps is not None and len(swaps) != 1:  # "the other one": which one, when it may mean several
            return _which_other(swaps, env, body)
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
        if new is None and "," in body:  # "only the first part, the pushing is not needed": each clause an edit
            new, moved = _clauses(body, literals, env, markers, focus)
        reordered = reordered or moved
        if new is None:
            meant = edits.meant_swaps(body, literals, env, markers)
            if meant is not None and len(meant) > 1:  # "the blue one": the blue cube or the blue case?
                return _which_other(meant, env)
            unread.append(body)
        else:
            literals = new
    if unread:
        previous = current.model_copy(update={"literals": literals})
        revision = revise_goal(". ".join(unread), previous, env, markers, instruction)
        if revision.agreed:
            pass
        elif revision.goal.literals and not revision.understanding.questions and revision.changes:
            literals = list(revision.goal.literals)
        else:
            joined = read_instruction(f"{instruction}. {'. '.join(unread)}", env, markers)
            if not joined.goal.literals or joined.questions or _same(joined.goal.literals, literals):
                if not revision.goal.literals and revision.changes and not revision.understanding.questions:
                    return _nothing_left(literals, answers, env)  # "leave the red cube where it is": all of it
                return _unreadable(". ".join(unread), revision.understanding)
            literals = list(joined.goal.literals)
    if answers and _same(literals, current.literals):
        return Reading(act=Act.CONFIRM, reply=" ".join(answers) + " I kept it.", focus=focus)
    return _edited(current, literals, env, plan, markers, reordered)


def _keeps_all(current: Goal, edited: Reading) -> bool:
    """The edit keeps every literal of *current* (it only adds, or changes nothing)."""
    return edited.goal is None or all(lit in edited.goal.literals for lit in current.literals)


def _one_edit(
    body: str, literals: list[GoalLiteral], env: Environment, markers: MarkerMap | None, focus: list[str]
) -> tuple[list[GoalLiteral] | None, bool]:
    """*literals* edited by one sentence of feedback (None when it is no edit), and whether
    the edit only reordered them."""
    new = (
        push_params(body, literals)
        or edits.swap(body, literals, env, markers)
        or edits.stack_order(body, literals, env, markers)
        or edits.flip(body, literals, env, markers)
        or edits.about_it(body, literals, env, markers)
        or edits.drop_kind(body, literals, env, markers)
        or edits.drop_literal(body, literals, env, markers, focus)
        or edits.narrow(body, literals, env, markers)
        or edits.other(body, literals, env, markers)
        or edits.destination(body, literals, env, markers, focus)
        or edits.too(body, literals, env, markers)
        or edits.choose(body, literals, env, markers)
        or edits.meant(body, literals, env, markers)
    )
    if new is not None:
        return new, False
    moved = edits.reorder(body, literals, env, markers)
    if moved is not None:
        return moved, True
    return (literals, False) if _same_as(body, literals, env, markers) else (None, False)


def _clauses(
    body: str, literals: list[GoalLiteral], env: Environment, markers: MarkerMap | None, focus: list[str]
) -> tuple[list[GoalLiteral] | None, bool]:
    """A sentence of comma-joined clauses, each an edit of its own (None unless every one is;
    a clause that says again what an earlier one did counts: "only the first part, no pushing")."""
    reordered = False
    original = literals
    for clause in (c.strip() for c in body.split(",")):
        if not clause:
            continue
        new, moved = _one_edit(clause, literals, env, markers, focus)
        if new is None:
            again, _ = _one_edit(clause, original, env, markers, focus)
            if again is None or again == original or not all(lit in again for lit in literals):
                return None, False
            continue
        literals, reordered = new, reordered or moved
    return literals, reordered


def _edited(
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
    left = _left_in_place(current.literals, literals)
    if not reordered and not left and (_same(literals, current.literals) or _plan_reaches(goal, plan, markers)):
        said = "; ".join(literal_in_words(lit, env) for lit in literals)
        return Reading(
            act=Act.CONFIRM, goal=goal, reply=f"The plan already does that ({said}); I kept it.", focus=focus
        )
    return Reading(act=Act.EDIT, goal=goal, reply=_changes(current.literals, literals, env), focus=focus)


_WRONG = re.compile(
    r"^(?:(?:that is|it is|thats|this is)\s+)?(?:the\s+)?wrong\s+(?:the\s+)?(?P<what>[a-z]+)\s*[.,;:!]+\s*"
    r"(?=\S)(?!(?:the\s+)?other\b)"
)


def _wrong_then_right(text: str) -> str:
    """ "wrong holder. middle one" as the one correction "not the holder, middle one"."""
    return _WRONG.sub(lambda m: f"not the {m.group('what')}, ", normalise(text))


#: A turn that rejects the plan shown before it says something else ("nah. put the blue cube
#: in the red case", "No wait, other thing: ...", "cancel. 5 -> 1").
_REJECTING = re.compile(
    r"^\W*(?:(?:" + "|".join(lexicon.word_tuple("turns.HESITATIONS")) + r")\W+)*"
    r"(?:" + "|".join(lexicon.word_tuple("turns.REJECTING")) + r")\b"
)
_REJECT_ONLY = lexicon.word_set("turns.REJECT_ONLY")


def _replacement(
    text: str, parts: list[str], current: Goal, env: Environment, markers: MarkerMap | None
) -> Reading | None:
    """A turn that rejects the plan and gives a whole instruction of its own: that instruction
    replaces the goal (None where the turn rejects nothing, or its words read to no goal alone)."""
    if _REJECTING.match(normalise(text)) is None:
        return None
    said = [p for p in parts if not set(re.findall(r"[a-z]+", p)) <= _REJECT_ONLY]
    if said:  # "other thing open only the right holder": the rejecting words before the instruction go
        words = said[0].split()
        while words and words[0].strip(",.:;") in _REJECT_ONLY:
            words.pop(0)
        said[0] = " ".join(words)
    said = [p for p in said if p]
    # "hm, no, I got that backwards. each cube in the case of its own colour": the sentences
    # from the first one on that read to a goal by themselves.
    for start in range(len(said)):
        understanding = read_instruction(". ".join(said[start:]), env, markers)
        if understanding.goal.literals and not understanding.questions:
            break
    else:
        return None
    goal = understanding.goal
    return Reading(
        act=Act.EDIT,
        goal=goal,
        reply=_changes(current.literals, list(goal.literals), env),
        focus=edits.goal_ids(goal.literals),
    )


_CORRECTING = re.compile(r"^\W*(?:" + "|".join(lexicon.word_tuple("turns.CORRECTING")) + r")\b")


def _not_an_addition(text: str, current: Goal, edited: Reading) -> Reading:
    """A correction ("no, ...", "sorry, ...") read as an addition to the goal is a guess:
    keep the plan and ask (a wrong goal is worse than a question)."""
    assert edited.goal is not None
    new = edited.goal.literals
    grew = len(new) > len(current.literals) and all(lit in new for lit in current.literals)
    said = normalise(text)
    if not grew or (_CORRECTING.match(said) is None and _REJECTING.match(said) is None):
        return edited
    return _ask(
        f'I kept the plan: I am not sure whether "{text.strip()}" replaces part of it or adds to it. '
        'Say e.g. "no, the blue cube instead" or "the blue cube too".'
    )


def _which_other(swaps: list[tuple[str, str]], env: Environment, said: str = "the other one") -> Reading:
    if not swaps:
        return _ask(f'I kept the plan: "{said}" names nothing else on the table. Say which object you mean.')
    said = " or ".join(f"{describe_id(new, env)} instead of {describe_id(old, env)}" for old, new in swaps)
    return _ask(f"I kept the plan. Which do you mean: {said}?")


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
    case", "i meant red case")."""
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


def _same(a: list[GoalLiteral], b: list[GoalLiteral]) -> bool:
    return sorted(lit.model_dump_json() for lit in a) == sorted(lit.model_dump_json() for lit in b)


def _plan_reaches(goal: Goal, plan: TaskPlan | None, markers: MarkerMap | None) -> bool:
    if plan is None or markers is None or not plan.task_cohesion.task_sequence:
        return False
    from leracs.planning.corpus.judge import reaches

    return reaches(goal, plan, markers)


def _changes(before: list[GoalLiteral], after: list[GoalLiteral], env: Environment) -> str:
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


def _unreadable(part: str, understanding: Understanding) -> Reading:
    return _ask(
        f'I kept the plan: I did not understand "{part}". {answers.can_do()} Say e.g. "no, into the blue case", '
        '"also give me the red cube" or "leave the blue cube where it is", or press Enter to approve.'
    )


def _ask(reply: str) -> Reading:
    return Reading(act=Act.ASK, reply=reply)


def _looks_like_task(understanding: Understanding) -> bool:
    return bool(understanding.refusals)
