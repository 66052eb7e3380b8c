"""Plan feedback: the user's corrections read as changes to the previous goal.

The thesis's user reviews a plan and answers in plain language ("No, the blue block should
end in the blue case"). Joining that onto the instruction gives the parser two
contradictory goals; here each sentence of the feedback changes the goal the previous
plan was made for instead:

* a full restatement replaces the goal ("What I want: sort the blocks by colour",
  "instead, give me the red block", "start over: ...");
* a literal about an object the goal already moves replaces that object's literal ("the
  blue block should go in the blue case", "put the blue block in the blue case instead");
* another object is swapped in ("use the blue case instead of the red case", "not the
  red case but the blue case", "use marker 4", "I meant the blue cube");
* a step is added ("also give me the red cube", "first open the holder") or removed
  ("don't move the red cube", "skip the blue block", "leave the red cube where it is");
* an answer to the previous question fills the phrase it asked about ("which one do you
  mean by "the block"?" -- "the red one");
* a report of a failed try ("it failed at step 5 pick("3"): the arm was blocked by
  the rectangle with marker "5" ...") becomes a hint: move the yellow rectangle before picking
  marker 3.

:func:`revise_goal` gives the new goal with what changed, in words; the symbolic planner's
``revise`` plans it (:class:`leracs.planning.symbolic.planner.SymbolicPlanner`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from leracs.planning.goal import TERMINAL_LITERALS, Goal, GoalLiteral
from leracs.planning.symbolic import wording
from leracs.planning.symbolic.goal_edits.objects import goal_ids, terminal_last
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.lexicon import (
    EDIT_ADD_CUES,
    EDIT_OPENERS,
    EDIT_REPLACE_ALL,
    normalise,
    sentences,
    tokenize,
)
from leracs.planning.symbolic.lexicon import EDIT_PATTERNS as _P
from leracs.planning.symbolic.phrases import find_np, parse_np
from leracs.planning.symbolic.references import Role, describe_id, list_objects, resolve
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity
from leracs.scene.environment import Environment

#: How the feedback swaps one object for another ("use X instead of Y", "not Y but X").
_SWAPS = tuple(_P[name] for name in ("swap_instead_of", "swap_instead_of_first", "swap_not_but", "swap_comma_not"))


class _Help(Exception):
    """A sentence the reader cannot apply; the message says why (a question to the user)."""


@dataclass
class Revision:
    """The goal after the feedback, what changed (in words), and what to ask or tell."""

    goal: Goal
    understanding: Understanding
    changes: list[str] = field(default_factory=list)
    pick_after: dict[str, frozenset[str]] = field(default_factory=dict)
    place_after: dict[str, frozenset[str]] = field(default_factory=dict)
    instruction: str = ""
    agreed: bool = False  # the feedback only agreed ("yes, do it"): the plan stays


def failure_hints(feedback: str) -> tuple[dict[str, frozenset[str]], dict[str, frozenset[str]]]:
    """Blocked picks and places reported in *feedback*: (object -> what to move before
    picking it, target -> what to move before placing onto or into it), by marker id."""
    pick: dict[str, frozenset[str]] = {}
    place: dict[str, frozenset[str]] = {}
    for action, marker_id, blocker in _P["blocked"].findall(feedback):
        table = pick if action.lower() == "pick" else place
        table[marker_id] = table.get(marker_id, frozenset()) | {blocker}
    return pick, place


def revise_goal(
    feedback: str,
    previous: Goal,
    environment: Environment,
    markers: MarkerMap | None = None,
    instruction: str = "",
    question: str = "",
) -> Revision:
    """The goal *previous* changed by *feedback* (see the module doc).

    *instruction* and *question* are the previous plan's: an answer to the question is
    read into the instruction. The revision's ``understanding`` carries a question when a
    sentence could not be applied, and the goal is then the previous one.
    """
    pick, place = failure_hints(feedback)
    if _P["agree"].match(normalise(feedback)):
        understanding = Understanding(goal=previous)
        return Revision(previous, understanding, [], {}, {}, instruction, agreed=True)
    restated = _P["restate"].search(feedback)
    if restated:
        text = restated.group(1).strip()
        understanding = read_instruction(text, environment, markers)
        return Revision(understanding.goal, understanding, ["planned again for: " + text], pick, place, text)
    reader = _Reader(previous, environment, markers, instruction, question)
    for sentence in sentences(normalise(feedback)):
        try:
            reader.read(sentence)
        except _Help as exc:
            reader.questions.append(str(exc))
    if not reader.changed and not reader.questions and not pick and not place:
        reader.questions.append(
            'I did not see what to change in the plan; say for example "the blue block should go in the blue '
            'case", "also give me the red cube", "use marker 4 instead of marker 3", or the whole task again'
        )
    goal = previous.model_copy(update={"literals": reader.literals, "separate": reader.separate, "summary": ""})
    understanding = Understanding(goal=goal, notes=reader.notes, refusals=reader.refusals, questions=reader.questions)
    return Revision(goal, understanding, reader.changes(), pick, place, reader.instruction)


class _Reader:
    """Applies the sentences of one feedback to a goal, keeping track of what changed."""

    def __init__(
        self, previous: Goal, environment: Environment, markers: MarkerMap | None, instruction: str, question: str
    ) -> None:
        self.before = list(previous.literals)
        self.literals: list[GoalLiteral] = list(previous.literals)
        self.separate = [list(group) for group in previous.separate]
        self.environment = environment
        self.markers = markers
        self.instruction = instruction
        self.question = question
        self.notes: list[str] = []
        self.refusals: list[str] = []
        self.questions: list[str] = []
        self.changed = False

    # ---- one sentence -------------------------------------------------------------------
    def read(self, sentence: str) -> None:
        text = strip_openers(sentence)
        if not text:
            return
        replace_all = any(re.search(rf"\b{cue}\b", text) for cue in EDIT_REPLACE_ALL)
        text = re.sub(r"\b(?:start over|forget that|forget it|never mind|nevermind|scratch that)\b", " ", text)
        text = re.sub(r"\binstead\b(?!\s+of)", " ", text)
        text = re.sub(r"\s+", " ", text).strip(" ,")
        if not text:
            return
        if self.question and self._answer(text):
            return
        if self._swap(text) or self._remove(text):
            return
        statement = _as_instruction(text)
        first = bool(re.match(r"^(?:first|before that|before)\b", statement))
        added = bool(re.match(r"^(?:" + "|".join(EDIT_ADD_CUES) + r")\b", statement)) or statement.endswith(
            (" too", " as well")
        )
        statement = re.sub(r"^(?:first|before that|before|" + "|".join(EDIT_ADD_CUES) + r")\b\s*,?\s*", "", statement)
        statement = re.sub(r"\s+(?:too|as well)$", "", statement)
        understanding = read_instruction(statement, self.environment, self.markers)
        if understanding.questions:
            raise _Help(" ".join(understanding.questions))
        self.notes += [n for n in understanding.notes if n not in self.notes]
        self.refusals += [r for r in understanding.refusals if r not in self.refusals]
        self._merge(understanding.goal, replace_all and not added, first)

    def _merge(self, goal: Goal, replace_all: bool, first: bool) -> None:
        new = list(goal.literals)
        if not new:
            return
        moved = {m for lit in new for m in lit.slots().get("object", [])}
        overlap = any(set(lit.slots().get("object", [])) & moved for lit in self.literals)
        if replace_all and not overlap:
            self.literals, self.separate = [], []
        kept: list[GoalLiteral] = []
        slot: int | None = None
        for lit in self.literals:
            same_object = bool(set(lit.slots().get("object", [])) & moved) or any(
                n.type == lit.type and set(goal_ids([lit])) <= set(goal_ids([n])) for n in new
            )  # "red cube must be on the blue cube": the same tower, the other way round
            both_terminal = isinstance(lit, TERMINAL_LITERALS) and any(isinstance(n, TERMINAL_LITERALS) for n in new)
            if same_object or both_terminal:
                slot = len(kept) if slot is None else slot
                continue
            kept.append(lit)
        if slot is None:
            slot = 0 if first else len(kept)
        merged = kept[:slot] + new + kept[slot:]
        # What ends in the hand comes last, whatever the feedback's order.
        self.literals = terminal_last(merged)
        self.separate = [g for g in self.separate if not set(g) & moved] + [list(g) for g in goal.separate]
        self.changed = True

    # ---- swapping an object ---------------------------------------------------------------
    def _swap(self, text: str) -> bool:
        for pattern in _SWAPS:
            match = pattern.match(text)
            if match is None:
                continue
            new, old = self._object(match.group("new")), self._object(match.group("old"))
            if new is None or old is None:
                continue
            self._replace(old, new)
            return True
        match = _P["narrow_to"].match(text)
        bare = match.group("new") if match is not None else text  # "the blue case" alone
        new = self._object(bare)
        if new is not None:
            self._replace(self._counterpart(new), new)
            return True
        return False

    def _object(self, phrase: str) -> str | None:
        """The one object a bare noun phrase names, or None when the phrase is more than that."""
        tokens = tokenize(phrase.strip(" ,"))
        np, end = parse_np(tokens, 0)
        if np is None or end != len(tokens) or np.pronoun is not None:
            return None
        ref = resolve(np, Role.ANY, self.environment, self.markers)
        if ref.question:
            raise _Help(ref.question)
        if len(ref.ids) != 1:
            raise _Help(f'which one do you mean by "{np.text}": {list_objects(ref.ids, self.environment)}?')
        return ref.ids[0]

    def _counterpart(self, new: str) -> str:
        """The object of the goal that *new* stands in for ("use marker 4"): the only one of
        its role (container or not), else the only one of its kind."""
        entity = self.environment.by_marker(new)
        assert entity is not None
        container = capacity(entity) is not None
        ids = [
            m
            for lit in self.literals
            for name, slot in lit.slots().items()
            for m in slot
            if (name in ("container", "holder")) == container and m != new
        ]
        ids = list(dict.fromkeys(ids))
        if len(ids) > 1:
            same = [m for m in ids if (e := self.environment.by_marker(m)) is not None and e.kind == entity.kind]
            ids = same if len(same) == 1 else ids
        if len(ids) != 1:
            what = list_objects(ids, self.environment) if ids else "nothing of that kind in the plan"
            raise _Help(f"which object should {describe_id(new, self.environment)} replace: {what}?")
        return ids[0]

    def _replace(self, old: str, new: str) -> None:
        """*new* wherever the goal has *old*; a choice that holds *new* narrows to it."""
        found = False
        out: list[GoalLiteral] = []
        for lit in self.literals:
            update: dict[str, list[str]] = {}
            for name, slot in lit.slots().items():
                if old in slot:
                    update[name] = [new]
                    found = True
            out.append(lit.model_copy(update=update) if update else lit)
        if not found:
            raise _Help(
                f"the plan does not use {describe_id(old, self.environment)}; what should "
                f"{describe_id(new, self.environment)} do?"
            )
        self.literals = out
        self.separate = [[new if m == old else m for m in group] for group in self.separate]
        self.changed = True

    # ---- removing a step -------------------------------------------------------------------
    def _remove(self, text: str) -> bool:
        match = _P["leave"].match(text) or _P["remove"].match(text)
        if match is None:
            return False
        rest = match.group("what") if "what" in match.groupdict() else match.group("rest")
        target = self._object(rest)
        if target is None:
            # "don't move the red cube": the one object the clause is about
            tokens = tokenize(rest)
            np, _ = find_np(tokens, 0)
            ref = resolve(np, Role.ITEM, self.environment, self.markers) if np is not None else None
            if ref is None or len(ref.ids) != 1:
                return False
            target = ref.ids[0]
        kept = [lit for lit in self.literals if target not in lit.slots().get("object", [])]
        if len(kept) == len(self.literals):
            raise _Help(f"the plan does not move {describe_id(target, self.environment)}; what should I leave out?")
        self.literals = kept
        self.changed = True
        return True

    # ---- answering the question -------------------------------------------------------------
    def _answer(self, text: str) -> bool:
        """A noun phrase answering "which one do you mean by "the block"?": the instruction
        again, with that phrase in it replaced."""
        asked = re.search(r'"([^"]+)"', self.question or "")
        if asked is None or not self.instruction:
            return False
        tokens = tokenize(text)
        np, end = parse_np(tokens, 0)
        if np is None or end != len(tokens):
            return False
        phrase = re.escape(asked.group(1).strip())
        redone, count = re.subn(rf"\b{phrase}\b", text, normalise(self.instruction), count=1)
        if not count:
            return False
        understanding = read_instruction(redone, self.environment, self.markers)
        if understanding.questions:
            raise _Help(" ".join(understanding.questions))
        self.literals, self.separate = list(understanding.goal.literals), list(understanding.goal.separate)
        self.notes += understanding.notes
        self.instruction = redone
        self.changed = True
        return True

    # ---- what changed -------------------------------------------------------------------
    def changes(self) -> list[str]:
        gone = [lit for lit in self.before if lit not in self.literals]
        new = [lit for lit in self.literals if lit not in self.before]
        env = self.environment
        out = []
        if new:
            out.append("now: " + "; ".join(wording.literal_in_words(lit, env) for lit in new))
        if gone:
            out.append("no longer: " + "; ".join(wording.literal_in_words(lit, env) for lit in gone))
        return out


def strip_openers(sentence: str) -> str:
    """*sentence* without the openers that change nothing ("no, sorry, ...")."""
    text = sentence.strip(" ,.!?")
    changed = True
    while changed:
        changed = False
        for opener in EDIT_OPENERS:
            if re.match(rf"^{opener}\b\s*,?\s*", text) and text != opener:
                text = re.sub(rf"^{opener}\b\s*,?\s*", "", text, count=1)
                changed = True
    return "" if text in EDIT_OPENERS else text


def _as_instruction(text: str) -> str:
    """A statement of where something should be, as an instruction ("the blue block should
    end in the blue case" -> "put the blue block in the blue case")."""
    for pattern in (_P["state"], _P["belongs"], _P["want"]):
        match = pattern.match(text)
        if match is not None:
            where = re.sub(r"^up\s+", "", match.group("where"))
            return f"put {match.group('what')} {where}"
    return text
