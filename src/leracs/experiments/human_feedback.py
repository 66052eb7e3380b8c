"""Feedback as a person gives it: a short answer or a short edit, not the goal said again.

:class:`HumanFeedback` knows what the person at the table knows: the scenario's intended
goal (a :mod:`leracs.experiments.scenarios` predicate) and the table as it is. Shown a
plan, it compares the plan's outcome (where each object ends up) with that goal and says
the one thing that differs:

- ``destination``: an object goes to the wrong place ("no, into the blue case");
- ``object``: the wrong object is moved ("the other cube", "not the red one, the blue one");
- ``add``: a part of the goal is missing ("also the green rectangle into the red case");
- ``remove``: an object is moved that should stay ("leave the yellow rectangle where it is");
- ``answer``: the robot asked which object or which place ("the blue one", "marker 4",
  "into the red case", "both", "by colour");
- ``approve``: the plan is right ("looks good", "yes, go ahead").

The edit is found by trying each single change of the plan's outcome (then each pair, of
which the first is said) and keeping one under which the goal holds. Where no short move
fits, :meth:`HumanFeedback.correction` gives None and the caller restates the goal. The
words come from ``data/feedback_phrases.json``, drawn with the trial's seeded RNG.
"""

from __future__ import annotations

import json
import random
import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any, Literal

from leracs.errors import LeracsError
from leracs.experiments import scenarios as sc
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment

FeedbackKind = Literal["approve", "answer", "destination", "object", "reverse", "add", "remove", "restate"]
#: Kinds of short move (everything but approval and the restatement).
SHORT_KINDS: tuple[FeedbackKind, ...] = ("answer", "destination", "object", "reverse", "add", "remove")
#: Entity kinds an object can be put into (others are stacked on).
CONTAINER_KINDS = ("case", "fuse_holder")
#: Entity kinds that can be picked and placed.
MOVABLE_KINDS = ("cube", "rectangle", "dummy_fuse")


class FeedbackPhraseError(LeracsError):
    """The feedback phrases cannot be read."""


@cache
def feedback_phrases() -> dict[str, tuple[str, ...]]:
    """The templates of each move (``data/feedback_phrases.json``)."""
    try:
        text = resources.files("leracs.experiments").joinpath("data/feedback_phrases.json").read_text("utf-8")
        data: dict[str, Any] = json.loads(text)
    except (OSError, ValueError) as exc:
        raise FeedbackPhraseError(f"cannot read the feedback phrases: {exc}") from None
    return {k: tuple(v) for k, v in data.items() if not k.startswith("_")}


@dataclass(frozen=True)
class Move:
    """What the user says, and which kind of move it is."""

    kind: FeedbackKind
    text: str


@dataclass(frozen=True)
class Outcome:
    """Where the objects end up after a plan (symbolic states) and what is handed over."""

    environment: Environment
    handed: str | None = None


@dataclass(frozen=True)
class _Edit:
    kind: FeedbackKind
    obj: Entity
    other: Entity | None  # the destination (destination, add) or the object meant instead (object)
    result: Outcome
    #: a destination edit for every object that went to the same place
    group: bool = False


def _words(entity: Entity) -> str:
    return entity.name.replace("_", " ")


class HumanFeedback:
    """Short answers and edits toward *goal* on the table *truth* (see the module doc)."""

    def __init__(self, goal: Any, truth: Environment, rng: random.Random) -> None:
        self.goal = goal
        self.truth = truth
        self.rng = rng
        self.phrases = feedback_phrases()
        self.marked = [o for o in truth.objects if o.marker_id is not None]

    # ---- words ------------------------------------------------------------------------------
    def _say(self, move: str, **slots: str) -> str:
        return self.rng.choice(self.phrases[move]).format(**slots)

    def name(self, entity: Entity) -> str:
        """``the red cube`` (``the red cube (marker 3)`` where two share the name)."""
        same = [o for o in self.marked if o.name == entity.name]
        words = _words(entity)
        if entity.kind == "cube" and self.rng.random() < 0.3:
            words = words.replace("cube", "block")
        return f"the {words} (marker {entity.marker_id})" if len(same) > 1 else f"the {words}"

    def _task(self, obj: Entity, dest: Entity | None) -> str:
        if dest is None:
            return self._say("task_hand", obj=self.name(obj))
        move = "task_inside" if dest.kind in CONTAINER_KINDS else "task_on"
        return self._say(move, obj=self.name(obj), dest=self.name(dest))

    # ---- judging an outcome -------------------------------------------------------------------
    def holds(self, outcome: Outcome) -> bool:
        """Whether the goal holds in *outcome* (symbolic states only: no positions)."""
        world = sc.WorldOutcome(
            environment=outcome.environment, positions_m={}, initial_positions_m={}, handed=outcome.handed
        )
        return bool(self.goal.check(world).ok)

    def approval(self) -> Move:
        return Move("approve", self._say("approve"))

    # ---- corrections --------------------------------------------------------------------------
    def correction(self, outcome: Outcome) -> Move | None:
        """The short edit that brings *outcome* to the goal, or the first of two (None: none fits,
        or the outcome already reaches the goal)."""
        if self.holds(outcome):
            return None
        singles = list(self._edits(outcome))
        chosen = next((e for e in singles if self.holds(e.result)), None)
        if chosen is None:
            chosen = next((e for e in singles for f in self._edits(e.result) if self.holds(f.result)), None)
        return None if chosen is None else self._edit_words(chosen, outcome)

    def _edit_words(self, edit: _Edit, outcome: Outcome) -> Move:
        obj, other = edit.obj, edit.other
        if edit.kind == "destination" and other is not None:
            move = "destination_inside" if other.kind in CONTAINER_KINDS else "destination_on"
            wrong = outcome.environment.state_of(obj)
            if wrong is not None and wrong.target is not None and (edit.group or self.rng.random() < 0.3):
                move = "destination_named"  # "not the red case, the blue case" (said for all that went there)
            wrong_dest = self.name(wrong.target) if wrong is not None and wrong.target is not None else ""
            text = self._say(move, dest=self.name(other), wrong_dest=wrong_dest)
            return Move("destination", text)
        if edit.kind == "reverse":
            return Move("reverse", self._say("reverse"))
        if edit.kind == "object" and other is not None:
            options = ["object_named"]
            kin = [o for o in self.marked if o.kind == obj.kind]
            if len(kin) == 2 and other in kin:
                options.append("object_other")
            colours = [o.colour for o in kin]
            if other.kind == obj.kind and other.colour and obj.colour and colours.count(other.colour) == 1:
                options.append("object_colour")
            move = self.rng.choice(options)
            noun = "block" if obj.kind == "cube" and self.rng.random() < 0.3 else _words(obj).split()[-1]
            text = self._say(
                move, wrong=self.name(obj), right=self.name(other), noun=noun,
                colour=other.colour or "", wrong_colour=obj.colour or "",
            )
            return Move("object", text)
        if edit.kind == "add":
            return Move("add", self._say("add", task=self._task(obj, other)))
        return Move("remove", self._say("remove", obj=self.name(obj)))

    def _edits(self, outcome: Outcome) -> Iterator[_Edit]:
        """Every single change of *outcome*, in the order a person would try them: another
        object, an object left where it is, another destination, the other way round, an addition."""
        env = outcome.environment
        moved = [o for o in self.marked if str(env.state_of(o)) != str(self.truth.state_of(o))]
        still = [o for o in self.marked if o not in moved and o.kind in MOVABLE_KINDS]
        places = [o for o in self.marked if o.kind in CONTAINER_KINDS or o.kind in MOVABLE_KINDS]
        for m in moved:
            for o in still:
                if m.kind in MOVABLE_KINDS:
                    yield _Edit("object", m, o, self._swap(outcome, m, o))
        for m in moved:  # leaving an object where it is comes before moving it elsewhere
            yield _Edit("remove", m, None, self._back(outcome, m))
        for m in moved:
            state = env.state_of(m)
            if state is None or state.target is None or state.target.marker_id is None:
                continue
            there = [o for o in moved if (s := env.state_of(o)) is not None and s.target == state.target]
            for place in places:
                if place in (m, state.target):
                    continue
                if len(there) > 1:
                    result = outcome
                    for o in there:
                        result = self._put(result, o, place)
                    yield _Edit("destination", m, place, result, group=True)
                yield _Edit("destination", m, place, self._put(outcome, m, place))
            if state.target.kind in MOVABLE_KINDS and state.kind is StateKind.ON_SOMETHING:
                base = state.target
                flipped = self._back(outcome, m)
                yield _Edit("reverse", m, base, self._put(flipped, base, m))
        for o in still:
            for place in places:
                if place != o:
                    yield _Edit("add", o, place, self._put(outcome, o, place))
            if outcome.handed is None:
                hand = Outcome(env.with_states({o: State(kind=StateKind.INSIDE_HAND)}), o.marker_id)
                yield _Edit("add", o, None, hand)

    def _put(self, outcome: Outcome, obj: Entity, place: Entity) -> Outcome:
        """*obj* into or onto *place*; an impossible put (onto an occupied block, or onto
        what stands on *obj*) leaves an outcome that reaches no goal (*obj* in the hand, unhanded)."""
        env = outcome.environment
        handed = None if outcome.handed == obj.marker_id else outcome.handed
        if place.kind not in CONTAINER_KINDS and not self._clear(env, obj, place):
            return Outcome(env.with_states({obj: State(kind=StateKind.INSIDE_HAND)}), "")
        state = State.inside(place) if place.kind in CONTAINER_KINDS else State.on(place)
        return Outcome(env.with_states({obj: state}), handed)

    def _clear(self, env: Environment, obj: Entity, place: Entity) -> bool:
        """Whether *obj* can stand on *place*: nothing else on it, and *place* not on *obj*."""
        if any((s := env.state_of(o)) is not None and s.target == place for o in self.marked if o != obj):
            return False
        below: Entity | None = place
        for _ in range(len(self.marked)):
            state = env.state_of(below) if below is not None else None
            below = state.target if state is not None else None
            if below is None:
                return True
            if below == obj:
                return False
        return True

    def _back(self, outcome: Outcome, obj: Entity) -> Outcome:
        before = self.truth.state_of(obj)
        changes = {obj: before} if before is not None else {}
        handed = None if outcome.handed == obj.marker_id else outcome.handed
        return Outcome(outcome.environment.with_states(changes), handed)

    def _swap(self, outcome: Outcome, wrong: Entity, right: Entity) -> Outcome:
        """*right* ends where *wrong* ended; *wrong* stays where it was."""
        after = outcome.environment.state_of(wrong)
        before = self.truth.state_of(wrong)
        changes = {e: s for e, s in ((right, after), (wrong, before)) if s is not None}
        handed = right.marker_id if outcome.handed == wrong.marker_id else outcome.handed
        return Outcome(outcome.environment.with_states(changes), handed)

    # ---- answers ------------------------------------------------------------------------------
    def answer(self, question: str, slot: str = "", options: Sequence[str] = ()) -> Move | None:
        """A short answer to the robot's *question* about *slot* (``object``, ``destination``,
        ``task``), choosing among the marker ids *options* (read from the question when
        empty); None when no short answer fits the goal."""
        text = question.lower()
        offered = [m for m in (options or re.findall(r"marker (\d+)", question)) if self._entity(m) is not None]
        if isinstance(self.goal, sc.SortedByColour) and re.search(r"\bhow\b|\bsort|colou?r|order", text):
            return Move("answer", self._say("answer_by_colour"))
        where = slot == "destination" or (not slot and re.search(r"\bwhere\b|\binto\b|\bwhich case\b", text))
        if slot == "task":
            return self._task_answer()
        picks = self._picks(("container", "bottom", "target") if where else ("object", "top"))
        fitting = [m for m in dict.fromkeys(offered) if m in picks] if offered else list(picks)
        if not fitting and offered:
            # The question is about another part of the goal than its slot says ("on the rectangle").
            every = self._picks(("object", "top", "container", "bottom", "target", "holder"))
            fitting = [m for m in dict.fromkeys(offered) if m in every]
            places = self._picks(("container", "bottom", "target"))
            where = bool(fitting) and all(m in places for m in fitting)
        if not fitting:
            return None
        if len(fitting) > 1 and not where and self._wants_all():
            return Move("answer", self._say("answer_all"))
        entity = self._entity(self.rng.choice(fitting) if len(fitting) > 1 else fitting[0])
        assert entity is not None
        marker = str(entity.marker_id)
        if where and marker in self._picks(("container",)):
            return Move("answer", self._say("answer_inside", dest=self.name(entity)))
        if where and marker in self._picks(("bottom",)):
            return Move("answer", self._say("answer_on", dest=self.name(entity)))
        return Move("answer", self._object_answer(entity))  # an object, or the one whose place is meant

    def _object_answer(self, entity: Entity) -> str:
        moves = ["answer_object", "answer_marker"]
        kin = [o for o in self.marked if o.kind == entity.kind]
        if entity.colour and [o.colour for o in kin].count(entity.colour) == 1:
            moves.append("answer_colour")
        noun = _words(entity).split()[-1]
        return self._say(
            self.rng.choice(moves), obj=self.name(entity), marker=str(entity.marker_id),
            colour=entity.colour or "", noun=noun,
        )

    def _task_answer(self) -> Move | None:
        for outcome in self._one_step_outcomes():
            if self.holds(outcome.result):
                return Move("answer", self._say("answer_task", task=self._task(outcome.obj, outcome.other)))
        return None

    def _one_step_outcomes(self) -> Iterator[_Edit]:
        start = Outcome(self.truth)
        return (e for e in self._edits(start) if e.kind == "add")

    def _entity(self, marker_id: str) -> Entity | None:
        return self.truth.by_marker(marker_id)

    def _selectors(self, goal: Any, names: Sequence[str]) -> list[sc.Selector]:
        if isinstance(goal, sc.AllOf):
            return [s for part in goal.parts for s in self._selectors(part, names)]
        found = (getattr(goal, n, None) for n in names)
        return [s for s in found if isinstance(s, sc.Selector)]

    def _picks(self, names: Sequence[str]) -> list[str]:
        out: list[str] = []
        for selector in self._selectors(self.goal, names):
            out += [str(e.marker_id) for e in selector.pick(self.truth) if str(e.marker_id) not in out]
        return out

    def _wants_all(self) -> bool:
        parts = self.goal.parts if isinstance(self.goal, sc.AllOf) else [self.goal]
        every: Callable[[Any], bool] = lambda p: (  # noqa: E731
            isinstance(p, sc.SortedByColour | sc.SeparateContainers)
            or (isinstance(p, sc.Inside) and p.quantifier == "all")
        )
        return any(every(p) for p in parts)


__all__ = ["SHORT_KINDS", "FeedbackKind", "HumanFeedback", "Move", "Outcome", "feedback_phrases"]
