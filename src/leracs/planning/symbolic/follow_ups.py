"""Follow-ups after a plan ran: the next task about what it moved ("now give it to me", "do
the same with the blue one", "again", "the other one too, same case", "now open the other
holder"); "put it back" says what the primitives allow instead.
"""

from __future__ import annotations

import re

from leracs.planning.dialogue_state import Act, DialogueState, Reading
from leracs.planning.goal import Goal, GoalLiteral, Push
from leracs.planning.symbolic import answers, discourse
from leracs.planning.symbolic import goal_edits as edits
from leracs.planning.symbolic.context import CAPABILITIES
from leracs.planning.symbolic.language import read_instruction
from leracs.planning.symbolic.lexicon import KIND_WORDS, word_tuple
from leracs.planning.symbolic.references import describe_id
from leracs.planning.symbolic.wording import literal_in_words
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import opposite_direction
from leracs.scene.environment import Environment

_BACK = re.compile("|".join(word_tuple("follow_ups.BACK")))
_AGAIN = re.compile("|".join(word_tuple("follow_ups.AGAIN")))

_OTHER = re.compile(r"\bthe other (?P<what>[a-z]+)\b")


def other_than(text: str, talked_about: list[str], env: Environment) -> str:
    """*text* with "the other X" ("the other holder", "the other one") written as the one
    object of X's kind (for "one": of the kinds of the movable objects talked about) that the
    last task did not name; as written where that is not exactly one object."""

    def one(match: re.Match[str]) -> str:
        word = match.group("what")
        if word in ("one", "ones"):
            kinds = {e.kind for m in talked_about if (e := env.by_marker(m)) is not None and e.kind != "case"}
        elif word in KIND_WORDS or word.rstrip("s") in KIND_WORDS:
            kinds = {KIND_WORDS.get(word) or KIND_WORDS[word.rstrip("s")]}
        else:
            return match.group(0)
        others = [
            str(e.marker_id)
            for e in env.objects
            if e.kind in kinds and e.marker_id is not None and str(e.marker_id) not in talked_about
        ]
        return f"#{others[0]}" if len(others) == 1 else match.group(0)

    return _OTHER.sub(one, text)

def _pushed_back(
    literals: list[GoalLiteral], focus: list[str], text: str, env: Environment
) -> list[GoalLiteral] | None:
    """ "push it back (to where it was)" after pushes by steps: the same steps reversed (None
    when the turn is no push, or the last task pushed nothing by steps)."""
    pushes = [lit for lit in literals if isinstance(lit, Push) and (not focus or lit.object[0] in focus)]
    only_pushed = len(pushes) == len(literals)  # "put it back" after a push is a push back
    if len(pushes) != 1 or not (only_pushed or re.search(r"\b(?:push|move|slide|shove|nudge)\b", text)):
        return None
    back = [opposite_direction(d) for d in reversed(pushes[0].directions)]
    return [Push(object=list(pushes[0].object), directions=back)]


#: Words that say "as before" for another object ("4 same", "the red one, same box", "in with it").
_SAME = re.compile(
    r"\b(?:(?:in|into|on|onto|to)\s+)?(?:(?:the\s+)?same(?:\s+(?:" + "|".join(word_tuple("follow_ups.SAME_NOUNS"))
    + r"))?|in there|there|in with (?:it|them)|with (?:it|them))\b|\b(?:too|as well|also)\b"
)
_LEAD = re.compile(r"^(?:(?:" + "|".join(word_tuple("follow_ups.SAME_LEAD")) + r")\b\s*,?\s*)+")


def _same_for(
    text: str, literals: list[GoalLiteral], env: Environment, markers: MarkerMap | None
) -> list[GoalLiteral] | None:
    """ "4 same", "now the red one, same box", "put the yellow one in with it": the last task
    again for the object named (None unless a piece of the turn names one)."""
    pieces = [p.strip() for p in text.split(",")]
    if not any(_SAME.search(p) for p in pieces):
        return None
    for piece in reversed(pieces):
        phrase = _LEAD.sub("", re.sub(r"\s+|\s*-+>\s*", " ", _SAME.sub(" ", piece)).strip(" ,"))  # "0 -> same"
        phrase = answers.numbered([phrase], env)[0]  # "4 same": marker 4
        if phrase and phrase not in ("it", "this one", "that one", "this", "that"):
            found = edits.again_for(phrase + " too", literals, env, markers)
            if found:
                return found
    return None


def follow_up(
    state: DialogueState, current: Goal, text: str, env: Environment, markers: MarkerMap | None
) -> Reading | None:
    """*text* as the next task after the plan for *current* ran, about what it moved, or None."""
    focus = state.moved or state.focus or edits.goal_ids(current.literals)
    if _BACK.search(text):
        undone = _pushed_back(list(current.literals), focus, text, env)
        if undone is not None:  # "now push it back": the same pushes the other way
            said = "; ".join(literal_in_words(lit, env) for lit in undone)
            return Reading(act=Act.FOLLOW_UP, goal=Goal(literals=undone), reply=f"Next: {said}.", focus=focus)
        reply = (
            "I cannot put things back where they stood: "
            + CAPABILITIES[0].lower()
            + CAPABILITIES[1:]
            + '. Say where it should go instead, e.g. "put it in the blue case" or "give it to me".'
        )
        return Reading(act=Act.ASK, reply=reply)
    if _AGAIN.match(text) or all(_AGAIN.match(p.strip()) for p in re.split(r"[.,;!]+|\s+and\s+", text) if p.strip()):
        return Reading(act=Act.FOLLOW_UP, goal=current, reply="The same task again.", focus=focus)
    same = edits.again_for(text, list(current.literals), env, markers) or _same_for(
        text, list(current.literals), env, markers
    )
    if same:
        goal = Goal(literals=same)
        said = "; ".join(literal_in_words(lit, env) for lit in same)
        return Reading(act=Act.FOLLOW_UP, goal=goal, reply=f"Next: {said}.", focus=edits.goal_ids(same))
    placed = discourse.with_places(text, list(current.literals), env)
    if placed != text:  # "now put the blue cube in the same case", "the holder you just opened"
        understanding = read_instruction(placed, env, markers)
        if understanding.goal.literals and not understanding.questions:
            said = "; ".join(literal_in_words(lit, env) for lit in understanding.goal.literals)
            return answers.planned(Act.FOLLOW_UP, understanding, placed, reply=f"Next: {said}.")
    if not re.search(r"\b(?:it|them|that one|this one|those|that)\b", text):
        return None
    placed_in = re.search(r"\b(?:in|into|inside|on|onto)\s+(?:it|them)\b", text) is not None  # "it" is a place
    opens = re.search(r"\bopen\b", text) is not None  # "now open it": a holder; else what is carried
    kinds = {m: e.kind for m in focus if (e := env.by_marker(m)) is not None and e.kind != "case"}
    movable = [m for m, kind in kinds.items() if placed_in or (kind == "fuse_holder") == opens]
    subject = movable[:1] if len(movable) >= 1 and not re.search(r"\bthem\b", text) else movable
    resolved = edits.with_focus(re.sub(r"\bback to me\b", "to me", text), subject, env)
    understanding = read_instruction(resolved, env, markers)
    if not understanding.goal.literals:
        return None
    said = "; ".join(literal_in_words(lit, env) for lit in understanding.goal.literals)
    focus_words = ", ".join(describe_id(m, env) for m in subject)
    return answers.planned(Act.FOLLOW_UP, understanding, resolved, reply=f"Next ({focus_words}): {said}.")
