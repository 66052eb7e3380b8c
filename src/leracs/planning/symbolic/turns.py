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
from leracs.planning.goal import Goal
from leracs.planning.plan import TaskPlan
from leracs.planning.symbolic import answers, discourse, follow_ups, lexicon, plan_edits
from leracs.planning.symbolic import goal_edits as edits
from leracs.planning.symbolic.goal_edits import strip_openers
from leracs.planning.symbolic.goal_edits.objects import terminal_last
from leracs.planning.symbolic.goal_edits.pushes import push_params
from leracs.planning.symbolic.goal_edits.steps import step_objects
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.planning.symbolic.lexicon import KIND_WORDS, normalise, sentences, tokenize
from leracs.planning.symbolic.rewording import in_english
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

_EMOJI = lexicon.word_map("turns.EMOJI")
_EMOJI_RE = re.compile("|".join(sorted(map(re.escape, _EMOJI), key=len, reverse=True)))
#: A tag question ("just the once, right?"): its "right" is no direction.
_TAG_QUESTION = _P["tag_question"]
_APPROVAL = re.compile(r"^(?:(?:" + "|".join(lexicon.word_tuple("turns.APPROVALS")) + r")\b[\s,.!]*)+$")
_CLOSERS = lexicon.word_tuple("turns._CLOSERS")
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
    for sentence in sentences(normalise(list_items(text))):
        sentence = _HESITATION.sub("", sentence).strip(" ,")  # "and uh then put it in ..."
        sentence = _REPEATED.sub(r"\1", sentence)  # "in the the red case"
        sentence = _CHANGED_MIND.sub("", sentence)  # "the blue, actually no, the red one"
        for said in _SELF_CORRECTION.split(sentence):  # "in the red case i meant red case"
            body = _clean_sentence(said)
            if body:
                out.append(body)
    return out


def list_items(text: str) -> str:
    """ "1. looks right 2. go" as the sentences "looks right. go"."""
    if _LIST_ITEM.search(text) and re.search(r"(?:^|\s)2[.)]\s", text):
        return _LIST_ITEM.sub(". ", text).strip(" .")
    return text


#: An item of a numbered list ("1. yes 2. but the red one").
_LIST_ITEM = re.compile(r"(?:^|(?<=\s))\d[.)]\s+")
#: A word said twice in dictation ("the the red case").
_REPEATED = re.compile(r"\b([a-z]+)(?:\s+\1\b)+")
#: A change of mind inside a sentence: what came before it is taken back.
_MIND_WORDS = "|".join(m.replace(" ", r",?\s+") for m in lexicon.word_tuple("turns.CHANGED_MIND"))
_CHANGED_MIND = re.compile(r"^.*?,\s*(?:" + _MIND_WORDS + r")\s*,?\s+(?=\S)")
#: Hesitations anywhere in a turn: spoken fillers that carry nothing.
_HESITATION = re.compile(r"(?<![a-z])(?:" + "|".join(lexicon.word_tuple("turns.FILLERS")) + r")(?![a-z])\s*,?")
#: A restatement after the turn's own words ("... i meant red case"): a sentence of its own.
_SELF_CORRECTION = re.compile(r"(?<=[a-z])\s+(?=i (?:meant|mean|said)\s+\S)")


def _without_closers(body: str) -> str:
    """*body* without the closers ("thanks", "the rest is fine") it ends with."""
    changed = True
    while changed and body:
        changed = False
        for closer in _CLOSERS:
            if body == closer or body.endswith(" " + closer) or body.endswith("," + closer):
                body = body[: -len(closer)].rstrip(" ,")
                changed = True
    return body


def _clean_sentence(sentence: str) -> str:
    """One sentence with openers, closers and polite words gone ("" when it was only those)."""
    body = _strip_all(discourse.rewrite(_spelled(_without_closers(sentence))))
    changed = True
    while changed and body:
        stripped = _without_closers(body)
        changed = stripped != body
        body = stripped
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
    text = list_items(_TAG_QUESTION.sub("?", _EMOJI_RE.sub(lambda m: _EMOJI[m.group(0)], in_english(text))))
    goal = context.plan.goal if context.plan is not None else None
    if goal is not None and not state.approved:  # "same case": the goal's case, where that reads
        named = edits.same_as_before(text, list(goal.literals), context.environment)
        if named != text and (reading := _read_turn(state, named, context)).act is not Act.ASK:
            return reading
    return _read_turn(state, text, context)


def _read_turn(state: DialogueState, text: str, context: TurnContext) -> Reading:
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
        return plan_edits.ask("There is no plan to approve yet; say what I should do.")
    approves = parts and all(_APPROVAL.match(p) for p in parts)
    if approves or _APPROVAL.match(normalise(text)) or discourse.assents(text):
        if steps:
            return Reading(act=Act.APPROVE, goal=goal, focus=state.focus)
        if pending is not None:
            return answers.reask(pending, text, environment)
        return plan_edits.ask("There is no plan waiting for approval; say what I should do next.")
    if pending is not None and parts:
        answered = answers.answer(pending, parts, environment, markers)
        if answered is None or answered.goal is None or not answered.goal.literals:
            answered = _answer_then_edit(state, pending, parts, environment, markers) or answered
        if answered is not None:
            return answered
    if not parts:
        if pending is not None:
            return answers.reask(pending, text, environment)
        return plan_edits.ask(f'I did not understand "{text.strip()}". {answers.can_do()}')
    whole = " ".join(parts)
    # A goal the planner read but could not plan ("pushing it twice would hit the case"):
    # feedback may still edit it ("once then", "to the right instead").
    refused = plan is not None and not steps and not state.approved and pending is None
    if goal is not None and goal.literals and (steps or refused) and not _NEW_TASK.search(whole):
        separated = edits.apart(whole, goal, environment)
        if separated is not None:  # "one in each case actually"
            reply = plan_edits.changes(goal.literals, list(separated.literals), environment) + " Each in another one."
            return Reading(act=Act.EDIT, goal=separated, reply=reply, focus=edits.goal_ids(separated.literals))
        pushed = push_params(normalise(text), list(goal.literals))  # "right, not left": "right," is no opener here
        edited: Reading | None
        if pushed is not None:
            edited = plan_edits.edited(goal, pushed, environment, plan, markers)
        else:
            edited = plan_edits.edit_goal(state, goal, instruction, parts, environment, markers, plan, refused)
        if edited is not None and edited.act is Act.EDIT and edited.goal is not None:
            edited = _other_ending(text, goal, edited, environment, plan, markers) or edited
            edited = _not_an_addition(text, goal, edited)
        if edited is not None and edited.act is Act.ASK:
            edited = _replacement(text, parts, goal, environment, markers) or edited
        if refused and (edited is None or edited.act is not Act.EDIT or plan_edits.keeps_all(goal, edited)):
            edited = None  # no plan to keep, confirm or add to: the turn is read as an instruction
        if edited is not None:
            return edited
    said = _after_new_task(whole) if _NEW_TASK.search(whole) else text
    if state.approved and goal is not None and goal.literals:
        talked_about = [*(state.moved or state.focus), *edits.goal_ids(goal.literals)]
        stepped = step_objects(whole, list(goal.literals), environment)  # "the one from step 1"
        other = follow_ups.other_than(stepped, talked_about, environment)  # "now open the other holder too"
        follow = follow_ups.follow_up(state, goal, other, environment, markers)
        if follow is not None:
            return follow
        said = other if other != whole else said
    understanding = read_instruction(said, environment, markers)
    if refused and not understanding.goal.literals and goal is not None and _IT.search(said):
        # "now put it in the red case" after a plan that could not be made: "it" is its object
        moved = [m for lit in goal.literals for m in lit.slots().get("object", [])]
        if len(set(moved)) == 1:
            said = edits.with_focus(said, moved[:1], environment)
            understanding = read_instruction(said, environment, markers)
    if not understanding.goal.literals and pending is not None and not _looks_like_task(understanding):
        return answers.reask(pending, text, environment)
    if not understanding.goal.literals and steps:
        return plan_edits.unreadable(whole, understanding)
    return Reading(
        act=Act.INSTRUCTION,
        goal=understanding.goal if understanding.goal.literals else None,
        instruction=said.strip(),
        pending=answers.pending_of(understanding, said.strip(), environment),
        focus=edits.goal_ids(understanding.goal.literals),
    )


_IT = re.compile(r"\b(?:it|that one|this one)\b")


_HEAD = _P["answer_head"]


def _answer_then_edit(
    state: DialogueState, pending: Pending, parts: list[str], env: Environment, markers: MarkerMap | None
) -> Reading | None:
    """ "The red one, and put it in the blue case please": the answer, then the rest as an
    edit of the goal it answered (None unless both read)."""
    head = _HEAD.match(parts[0]) if len(parts) == 1 else None
    first, rest = (head.group("head"), [head.group("tail")]) if head else (parts[0], parts[1:])
    if not rest:
        return None
    answered = answers.answer(pending, [first], env, markers)
    if answered is not None and answered.goal is None and answered.pending is not None:
        # two questions in one ("which cube ... which case?"): the rest answers the next one
        rest_said = " ".join(re.sub(r"^(?:and\s+)?(?:(?:put|place)\s+it\s+)?", "", r) for r in rest)
        if not any(KIND_WORDS.get(w) not in (None, "thing") for w in re.findall(r"[a-z]+", rest_said)):
            return None  # "the red one, the blue one": which question the second part answers is a guess
        second = answers.answer(answered.pending, [rest_said], env, markers)
        return second if second is not None and second.goal is not None and second.goal.literals else None
    if answered is None or answered.goal is None or not answered.goal.literals:
        return None
    edited = plan_edits.edit_goal(state, answered.goal, answered.instruction, rest, env, markers, None)
    if edited is None or edited.act is not Act.EDIT or edited.goal is None:
        return None
    return answered.model_copy(
        update={"goal": edited.goal, "reply": f"{answered.reply} {edited.reply}", "focus": edited.focus}
    )


def _after_new_task(text: str) -> str:
    """What follows the last words that drop the task ("on second thought, disregard that.
    instead, ...")."""
    while (match := _NEW_TASK_LEAD.match(text)) is not None and match.end() > 0:
        text = text[match.end() :]
    return text


_WRONG = re.compile(
    r"^(?:(?:that is|it is|thats|this is)\s+)?(?:the\s+)?wrong\s+(?:the\s+)?(?P<what>[a-z]+)\s*[.,;:!]+\s*"
    r"(?=\S)(?!(?:the\s+)?other\b)"
)


def _wrong_then_right(text: str) -> str:
    """ "wrong holder. middle one" as the one correction "not the holder, middle one"."""
    return _WRONG.sub(
        lambda m: "no, " if m.group("what") in ("one", "thing") else f"not the {m.group('what')}, ", normalise(text)
    )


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
    said = [p for p in parts if not set(re.findall(r"[a-z]+|#?\d+", p)) <= _REJECT_ONLY]  # not "3 on 4"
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
        reply=plan_edits.changes(current.literals, list(goal.literals), env),
        focus=edits.goal_ids(goal.literals),
    )


_CORRECTING = re.compile(r"^\W*(?:" + "|".join(lexicon.word_tuple("turns.CORRECTING")) + r")\b")


#: Words that mark a turn as adding a task, whatever opens it ("sorry, also ...").
_ADDING = re.compile(r"\b(?:also|too|as well|in addition|additionally|before that|after that|and then)\b")
_BEFORE = re.compile(r"\b(?:before (?:that|this|it|you do that)|first of all)\b")


_ONLY = _P["only_cue"]


def _other_ending(
    text: str, current: Goal, edited: Reading, env: Environment, plan: TaskPlan | None, markers: MarkerMap | None
) -> Reading | None:
    """ "no, only pick it up and hold it" after "give me the red cube": a correction that adds
    another ending for the same object replaces the ending (None when it does not)."""
    assert edited.goal is not None
    said = normalise(text)
    if _CORRECTING.match(said) is None and _ONLY.search(said) is None:
        return None
    ended = terminal_last(list(edited.goal.literals))
    if len(ended) != len(current.literals) or len(edited.goal.literals) <= len(current.literals):
        return None
    return plan_edits.edited(current, ended, env, plan, markers)


def _not_an_addition(text: str, current: Goal, edited: Reading) -> Reading:
    """A correction ("no, ...", "sorry, ...") read as an addition to the goal is a guess:
    keep the plan and ask (a wrong goal is worse than a question)."""
    assert edited.goal is not None
    new = edited.goal.literals
    grew = len(new) > len(current.literals) and all(lit in new for lit in current.literals)
    said = normalise(text)
    if grew and _BEFORE.search(said):  # "sorry, before that could you also push the blue cube"
        added = [lit for lit in new if lit not in current.literals]
        goal = edited.goal.model_copy(update={"literals": terminal_last([*added, *current.literals])})
        edited = edited.model_copy(update={"goal": goal})
    if not grew or (_CORRECTING.match(said) is None and _REJECTING.match(said) is None) or _ADDING.search(said):
        return edited
    return plan_edits.ask(
        f'I kept the plan: I am not sure whether "{text.strip()}" replaces part of it or adds to it. '
        'Say e.g. "no, the blue cube instead" or "the blue cube too".'
    )


def _looks_like_task(understanding: Understanding) -> bool:
    return bool(understanding.refusals)
