"""Answers to the robot's open question (:class:`~leracs.planning.dialogue_state.Pending`):
the answer stands for the words the question quoted, and the instruction is read again
("the blue one" for "the cube" in "put the cube in the red case"); an answer that fills
nothing gets the question again in other words, naming the options on the table; an
empty line says how to go on (never the same line twice running).
"""

from __future__ import annotations

import re

from leracs.planning.dialogue_state import Act, Pending, Reading
from leracs.planning.symbolic import discourse
from leracs.planning.symbolic import goal_edits as edits
from leracs.planning.symbolic.context import CAPABILITIES
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.lexicon import (
    COLOUR_WORDS,
    DIRECTION_WORDS,
    KIND_WORDS,
    VERBS,
    WORDS,
    normalise,
    sentences,
    tokenize,
    word_tuple,
)
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.planning.symbolic.references import describe_id, list_objects
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

_ANSWER_LEADS = re.compile(r"^(?:" + "|".join(word_tuple("answers.LEADS")) + r")\b\s*,?\s*")
_BOTH = re.compile(r"^(?:" + "|".join(word_tuple("answers.ALL")) + r")$")


def planned(act: Act, understanding: Understanding, instruction: str, reply: str = "") -> Reading:
    """The reading that plans the goal *understanding* found in *instruction*; the objects
    of that goal become the focus."""
    return Reading(
        act=act,
        goal=understanding.goal,
        instruction=instruction,
        reply=reply,
        focus=edits.goal_ids(understanding.goal.literals),
    )


def can_do() -> str:
    """What the robot can do, as a sentence."""
    return CAPABILITIES[0].upper() + CAPABILITIES[1:] + "."


def pending_of(understanding: Understanding, instruction: str, environment: Environment) -> Pending | None:
    """The open question of a reading that asks (the first question), or None."""
    if understanding.goal.literals or not understanding.questions:
        return None
    question = understanding.questions[0]
    quoted = re.search(r'"([^"]+)"', question)
    options = list(dict.fromkeys(re.findall(r"\(marker (\d+)\)", question)))
    slot = "task"
    if options:
        from leracs.robot.symbolic import capacity

        entities = [environment.by_marker(m) for m in options]
        containers = all(e is not None and capacity(e) is not None for e in entities)
        slot = "destination" if containers else "object"
    phrase = quoted.group(1) if quoted else ""
    return Pending(question=question, slot=slot, phrase=phrase, options=options, instruction=instruction)


def numbered(parts: list[str], env: Environment) -> list[str]:
    """*parts* of a reply where a part that is only a number naming a marker on the table
    ("0", "4") stands for that marker ("#0")."""
    out = [f"#{p}" if p.isdigit() and env.by_marker(p) is not None else p for p in parts]
    # "holder #4, not 0", "not 0": a number after "not" names a marker as the whole part would
    return [
        _BARE_PLACE.sub(r"\1 the \2 one", _NOT_NUMBER.sub(lambda m: _marker_word(m, env), p))
        for p in out
    ]


_NOT_NUMBER = re.compile(
    r"\b(?:not|use|take|choose|pick|only|just|leave|keep|with|skip) (\d+)\b"
    r"(?!\s*(?:times|x|cm|mm|%|steps?|push|pushes|more|of)\b)(?!\.\d)"
)
#: "not middle", "use right": a place word alone names the one there.
_BARE_PLACE = re.compile(
    r"\b(not|use|take|only|just)\s+(" + "|".join(word_tuple("answers.BARE_PLACES")) + r")\b"
    r"(?!\s+(?:one|ones|of|side|holder|case|cube|block|rectangle)\b)"
)


_DEICTIC = re.compile(r"^(?:this|that)(?: one)?(?: (?:here|there|over there))?$|^(?:here|there)$")
_PLACE_ONLY = re.compile(r"^(?:on|at|in|to) the (?:far )?(?:" + "|".join(word_tuple("answers.BARE_PLACES")) + r")\b.*$")


def _marker_word(match: re.Match[str], env: Environment) -> str:
    number = match.group(1)
    return match.group(0).replace(number, f"#{number}") if env.by_marker(number) else match.group(0)


def _plain_answer(answer: str) -> str:
    """An answer without its remarks ("the right one, cause the middle one is our spare") and
    pointing words ("this one here, on the left": "the one on the left")."""
    pieces = [p.strip() for p in answer.split(",") if p.strip()]
    kept = [p for p in pieces if not discourse.is_remark(p) and not _DEICTIC.match(p)]
    if not kept or len(kept) == len(pieces):
        return answer
    return ", ".join(f"the one {p}" if _PLACE_ONLY.match(p) else p for p in kept)


#: A clause that says an object stays as it is ("holder 4 stays closed, correct?") names no answer.
_STAYS = _P["stays"]


_SAID_AGAIN = re.compile(r"\b(?:" + "|".join(word_tuple("answers.SELF_CORRECTION")) + r")\b[\s,.!]*")


def _last_said(answer: str) -> str:
    """What an answer that corrects itself says last ("the red no the blue one sorry the blue one")."""
    marks = [m for m in _SAID_AGAIN.finditer(answer) if m.start() > 0 and _names(answer[m.end() :])]
    return answer[marks[-1].end() :] if marks else answer


def _names(text: str) -> bool:
    """Whether *text* names an object: a colour, a kind, "one" or a number."""
    words = re.findall(r"[a-z]+|\d+", text)
    return any(w in COLOUR_WORDS or w in KIND_WORDS or w == "one" or w.isdigit() for w in words)


def answer(pending: Pending, parts: list[str], env: Environment, markers: MarkerMap | None) -> Reading | None:
    parts = [p for p in numbered(parts, env) if not _STAYS.search(p)] or parts
    answer = _plain_answer(_last_said(_ANSWER_LEADS.sub("", " ".join(parts)).strip(" ,")).strip(" ,"))
    if not answer or not pending.phrase or not pending.instruction:
        return _whole_answer(answer, env, markers) if answer else None
    chosen = _chosen_option(answer, pending, env, markers)
    if chosen is not None:
        reading = _with_option(pending, *chosen, env, markers)
        if reading is not None:
            return reading
    if re.fullmatch(r"[a-z]+", answer) and answer not in ("both", "all", "each", "either"):
        answer = f"the {answer} one"  # a colour alone: "red"
    elif re.fullmatch(r"the [a-z]+", answer):
        answer += " one"
    base, phrase = _read_forms(pending)
    other = _other_phrase(answer, pending, base, env, markers)
    phrase = other or phrase
    if not other and len(_SEGMENTS.split(answer)) == 1:
        answer = _with_head(answer, phrase)  # "the one on the left" of "the rectangle": "the rectangle on the left"
    found = _find(phrase, base)
    if found is None:
        return _whole_answer(answer, env, markers)
    before, after = base[: found.start()].rstrip(), base[found.end() :].split()
    said = answer
    if re.search(r"\b(?:in|into|inside|on|onto|to)$", before):
        said = re.sub(r"^(?:in|into|inside|on|onto|to|on top of)\s+", "", said)
    if _BOTH.match(said):
        said = "both " + re.sub(r"^(?:the|a|an|one of the)\s+", "", phrase) + ("" if phrase.endswith("s") else "s")
    partial: Reading | None = None
    for extra in range(0, min(3, len(after)) + 1):
        redone = f"{before} {said} {' '.join(after[extra:])}".strip()
        understanding = read_instruction(redone, env, markers)
        if understanding.goal.literals:
            return planned(Act.ANSWER, understanding, redone, reply=f"Understood: {redone}.")
        asked = pending_of(understanding, redone, env)
        if partial is None and asked is not None and asked.phrase and asked.phrase != phrase:
            partial = Reading(act=Act.ANSWER, instruction=redone, pending=asked)
    return _whole_answer(answer, env, markers) or partial


def _read_forms(pending: Pending) -> tuple[str, str]:
    """The question's instruction and quoted words as the reader's tokens write them."""
    base = " . ".join(" ".join(t.text for t in tokenize(s)) for s in sentences(normalise(pending.instruction)))
    return base, " ".join(t.text for t in tokenize(pending.phrase))


def _find(phrase: str, base: str) -> re.Match[str] | None:
    """Where *phrase* stands in *base* as whole words."""
    return re.search(rf"(?<![a-z#]){re.escape(phrase)}(?![a-z])", base)


_SEGMENTS = re.compile(r"\s*(?:,|;|\.|\band\b|\bthen\b)\s*")


def _chosen_option(
    answer: str, pending: Pending, env: Environment, markers: MarkerMap | None
) -> tuple[str, list[str]] | None:
    """(the option, the other segments) where exactly one segment of *answer* names exactly
    one of the options offered ("the blue cube, twice, if you would": marker 4 and "twice")."""
    if not pending.options:
        return None
    segments = [seg for seg in _SEGMENTS.split(answer) if seg]
    named = [edits.ids_of(_ANSWER_LEADS.sub("", seg), env, markers, pending.options) for seg in segments]
    hits = {i: ids[0] for i, ids in enumerate(named) if len(ids) == 1}
    if len(set(hits.values())) != 1 or any(len(ids) > 1 for ids in named):
        return None  # "right one. 4" names marker 4 twice: one option still
    (option,) = set(hits.values())
    return option, [seg for i, seg in enumerate(segments) if i not in hits]


def _with_option(
    pending: Pending, option: str, rest: list[str], env: Environment, markers: MarkerMap | None
) -> Reading | None:
    """The instruction read again with marker *option* for the words the question quoted,
    and with what else the answer said ("twice") at its end; None where that reads nothing."""
    base, phrase = _read_forms(pending)
    found = _find(phrase, base)
    if found is None:
        return None
    before, after = base[: found.start()], base[found.end() :]
    redone = f"{before}#{option}{after}".strip()
    said = " ".join(seg for seg in rest if seg not in _POLITE and _says_more(seg))
    alone = read_instruction(redone, env, markers)
    if not said:
        return _planned_with(alone, option, redone, env, None)
    # What else the answer said ("twice") goes beside the object, or at the end: the first
    # reading it changes is the one meant.
    for text in (f"{before}#{option} {said}{after}".strip(), f"{redone} {said}", f"{redone} . {said}"):
        reading = _planned_with(read_instruction(text, env, markers), option, text, env, alone)
        if reading is not None:
            return reading
    return None


def _says_more(segment: str) -> bool:
    """Whether a segment beside the answer's object says more than which object: an action,
    a direction or a count ("twice"), not a description again ("the long block", "the one in
    the middle")."""
    words = [t.text for t in tokenize(normalise(segment))]
    return any(w in VERBS or w in DIRECTION_WORDS or w in _MORE for w in words)


def _planned_with(
    understanding: Understanding, option: str, text: str, env: Environment, alone: Understanding | None
) -> Reading | None:
    """The answer's reading, where *understanding* plans a goal with *option* in it, without a
    question, and (with *alone*, the instruction read without the rest of the answer) another goal."""
    literals = understanding.goal.literals
    if not literals or understanding.questions or option not in edits.goal_ids(literals):
        return None
    if alone is not None and alone.goal.literals == literals:
        return None
    return planned(Act.ANSWER, understanding, text, reply=f"Understood: {describe_id(option, env)}.")


#: Words beside an answer's object that change the task ("twice", "two more times").
_MORE = WORDS["answers.SAYS_MORE"]
#: Segments of an answer that only say it politely ("please", "if you would").
_POLITE = frozenset(word_tuple("turns._CLOSERS")) | frozenset(word_tuple("answers.POLITE"))


def _other_phrase(answer: str, pending: Pending, base: str, env: Environment, markers: MarkerMap | None) -> str:
    """Where an answer names none of the options but one object of another kind that the
    instruction left open ("the red cube" when asked which case, for "put the cube in the
    case"), the words it stands for ("the cube"); "" otherwise."""
    named = edits.ids_of(answer, env, markers)
    if not pending.options or not named or set(named) & set(pending.options):
        return ""
    kinds = {e.kind for m in named if (e := env.by_marker(m)) is not None}
    if len(kinds) != 1:
        return ""
    phrase = f"the {kinds.pop()}"
    return phrase if _find(phrase, base) else ""


_ONE = re.compile(r"^(?:the|that|this)\s+(?:([a-z]+)\s+)?one\b")


def _with_head(answer: str, phrase: str) -> str:
    """*answer* with its "one" as the head noun of the phrase asked about ("the left one" for
    "the rectangle": "the left rectangle"), so a place it names ranks the options only."""
    words = phrase.split()
    if not words or words[-1] not in KIND_WORDS:
        return answer
    return _ONE.sub(lambda m: f"the {m.group(1) + ' ' if m.group(1) else ''}{words[-1]}", answer, count=1)


def _whole_answer(answer: str, env: Environment, markers: MarkerMap | None) -> Reading | None:
    """An answer that says the whole task ("marker 4 on marker 0")."""
    understanding = read_instruction(answer, env, markers)
    if not understanding.goal.literals:
        return None
    return planned(Act.ANSWER, understanding, answer)


def _options_text(pending: Pending, env: Environment) -> str:
    return list_objects(pending.options, env) if pending.options else ""


def _example(pending: Pending, env: Environment) -> str:
    if not pending.options:
        return "put the red cube in the blue case"
    entity = env.by_marker(pending.options[0])
    colour = entity.colour if entity is not None else None
    return f"the {colour} one" if colour else f"marker {pending.options[0]}"


def reask(pending: Pending, text: str, env: Environment) -> Reading:
    """The question again in other words, naming the options."""
    options = _options_text(pending, env)
    what = f'"{pending.phrase}"' if pending.phrase else "that"
    said = f'"{text.strip()}" does not tell me' if text.strip() else "I still need to know"
    if options:
        example = _example(pending, env)
        reply = f'{said} which one you mean by {what}: {options}. Say its colour or its marker, e.g. "{example}".'
    else:
        reply = f"{said} what to do. {can_do()} Say the task again in other words."
    return Reading(act=Act.ASK, reply=reply, pending=pending.model_copy(update={"asked": pending.asked + 1}))


def how_to_go_on(pending: Pending, env: Environment) -> Reading:
    """An empty line on an open question: how to go on (never the same line twice running)."""
    options = _options_text(pending, env)
    example = _example(pending, env)
    if pending.asked % 2:
        reply = (
            f'I am waiting for an answer to my question ({options or "what should I do"}): type e.g. "{example}", '
            "give a new instruction, or type q to quit."
        )
    else:
        reply = (
            f"To go on, answer with the object you mean{' (' + options + ')' if options else ''}, "
            "or say the whole task again in other words; q quits."
        )
    return Reading(act=Act.ASK, reply=reply, pending=pending.model_copy(update={"asked": pending.asked + 1}))
