"""Answers to the robot's open question (:class:`~leracs.planning.dialogue_state.Pending`):
the answer stands for the words the question quoted, and the instruction is read again
("the blue one" for "the cube" in "put the cube in the red case"); an answer that fills
nothing gets the question again in other words, naming the options on the table; an
empty line says how to go on (never the same line twice running).
"""

from __future__ import annotations

import re

from leracs.planning.dialogue_state import Act, Pending, Reading
from leracs.planning.symbolic import goal_edits as edits
from leracs.planning.symbolic.context import CAPABILITIES
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.lexicon import normalise, sentences, tokenize
from leracs.planning.symbolic.references import list_objects
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

_ANSWER_LEADS = re.compile(
    r"^(?:i mean|i meant|i said|i want|i would like|it is|it was|that is|the one i mean is|use|take|choose|"
    r"pick|go with|yes|well)\b\s*,?\s*"
)
_BOTH = re.compile(r"^(?:both|all|all of them|both of them|each|every one)$")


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


def answer(pending: Pending, parts: list[str], env: Environment, markers: MarkerMap | None) -> Reading | None:
    answer = _ANSWER_LEADS.sub("", " ".join(parts)).strip(" ,")
    if not answer or not pending.phrase or not pending.instruction:
        return _whole_answer(answer, env, markers) if answer else None
    if re.fullmatch(r"[a-z]+", answer) and answer not in ("both", "all", "each", "either"):
        answer = f"the {answer} one"  # a colour alone: "red"
    elif re.fullmatch(r"the [a-z]+", answer):
        answer += " one"
    base = " . ".join(" ".join(t.text for t in tokenize(s)) for s in sentences(normalise(pending.instruction)))
    phrase = " ".join(t.text for t in tokenize(pending.phrase))
    phrase = _other_phrase(answer, pending, base, env, markers) or phrase
    found = re.search(rf"(?<![a-z#]){re.escape(phrase)}(?![a-z])", base)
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
    return phrase if re.search(rf"(?<![a-z#]){re.escape(phrase)}(?![a-z])", base) else ""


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
