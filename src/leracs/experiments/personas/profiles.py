"""Offline personas: profile-driven simulated users of each category, with no LLM.

The default persona of the experiment when no chat model is given. Each category has a
profile (:data:`PROFILES`) fixing how its personas behave, following what the thesis saw
its ChatGPT personas do (Sec. 3.2, 4.2):

* **saboteur** — adds wrong marker ids and extra actions to its instructions, calls out
  errors in a correct environment, and answers a correct plan with disruptive feedback;
* **child** (cognitively limited person) — approves every environment and plan unread;
* **technician expert** — names objects by marker id, corrects every wrong detail of the
  environment at once, refuses a plan that misses the goal, and now and then remarks on a
  detail that needs no change;
* **technician newcomer** — re-asks even when it agrees (asking the robot to check again)
  and sometimes misreads a plan;
* **average person** — corrects what is plainly wrong, one thing at a time.

A persona that reads a wrong plan (or a question) corrects it as people do
(:class:`~leracs.experiments.human_feedback.HumanFeedback`): a short answer or a short
edit of the one thing that differs; the instruction is said again, in the category's
style, only after two short moves did not get there.

Instructions come from the recorded persona instructions of the simple setting (thesis
Table 6, ``data/persona_instructions_simple.tsv``: persona 001 is the saboteur ... 005
the average person, thesis Table 4). Where a setting has none (complex), or for a second
persona of a category, the instruction is composed from the scenario's goal instruction
(:func:`goal_request`) in the category's style (:func:`styled_instruction`). Every random
choice comes from a generator seeded by the persona, setting, scenario and seed, so a run
is repeatable.
"""

from __future__ import annotations

import csv
import io
import random
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import NamedTuple

from leracs.experiments.human_feedback import HumanFeedback, Move
from leracs.experiments.personas.acceptance import (
    HIGH,
    LOW,
    SATISFACTION_ITEMS,
    USEFULNESS_ITEMS,
    AcceptanceRatings,
    Phase,
    item_score,
)
from leracs.experiments.personas.agent import (
    EnvironmentView,
    Experience,
    InstructionView,
    PlanView,
    Reply,
    TrialBrief,
)
from leracs.experiments.personas.bfi10 import ITEM_BY_TEXT, Trait
from leracs.experiments.personas.models import Persona, PersonaCategory, category_sequence
from leracs.experiments.personas.profile_data import (
    PROFILES,
    Behaviour,
    CategoryProfile,
    ProfileError,
    _profile_data,
    phrases,
)
from leracs.experiments.personas.styling import (
    _wrong_id,
    goal_request,
    styled_instruction,
)
from leracs.experiments.simulated_user import (
    SHORT_MOVES,
    environment_corrections,
    environments_agree,
    state_sentence,
)
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment

#: The recorded persona instructions shipped with the package (thesis Table 6).
RECORDED_FILE = "data/persona_instructions_simple.tsv"
#: Column ``persona`` of the recorded file by category (thesis Table 4 order).
RECORDED_SLOT: dict[PersonaCategory, str] = {
    PersonaCategory.SABOTEUR: "001",
    PersonaCategory.CHILD: "002",
    PersonaCategory.TECHNICIAN_EXPERT: "003",
    PersonaCategory.TECHNICIAN_NEWCOMER: "004",
    PersonaCategory.AVERAGE: "005",
}




# ---- recorded instructions -----------------------------------------------------------------
@dataclass(frozen=True)
class RecordedInstructions:
    """Recorded instructions by (setting, scenario number, persona slot)."""

    by_key: dict[tuple[str, int, str], str]

    @classmethod
    def parse(cls, text: str, source: str = "recorded instructions") -> RecordedInstructions:
        reader = csv.DictReader(io.StringIO(text), delimiter="\t")
        wanted = {"setting", "scenario", "persona", "instruction"}
        if reader.fieldnames is None or not wanted <= set(reader.fieldnames):
            raise ProfileError(f"{source}: needs the tab-separated columns {', '.join(sorted(wanted))}")
        out: dict[tuple[str, int, str], str] = {}
        for number, row in enumerate(reader, start=2):
            try:
                key = (row["setting"].strip(), int(row["scenario"]), row["persona"].strip().zfill(3))
            except (ValueError, AttributeError):
                raise ProfileError(f"{source}, line {number}: scenario must be a number") from None
            out[key] = " ".join((row["instruction"] or "").split())
        return cls(out)

    @classmethod
    def from_file(cls, path: Path) -> RecordedInstructions:
        try:
            return cls.parse(Path(path).read_text(encoding="utf-8"), str(path))
        except OSError as exc:
            raise ProfileError(f"cannot read recorded instructions {path}: {exc.strerror}") from None

    def get(self, setting: str, scenario: int, category: PersonaCategory) -> str | None:
        return self.by_key.get((setting, scenario, RECORDED_SLOT[category]))

    def settings(self) -> list[str]:
        return sorted({key[0] for key in self.by_key})


@cache
def recorded_instructions() -> RecordedInstructions:
    """The instructions shipped with the package (thesis Table 6, simple setting)."""
    text = resources.files("leracs.experiments.personas").joinpath(RECORDED_FILE).read_text("utf-8")
    return RecordedInstructions.parse(text, RECORDED_FILE)


# ---- BFI-10 --------------------------------------------------------------------------------------
class ProfileBfi10Respondent:
    """Answers the BFI-10 from the category's trait profile with a little noise (sd in answer points)."""

    def __init__(self, noise: float = 0.6, seed: int = 0) -> None:
        self.noise = noise
        self.seed = seed
        self._sittings: dict[str, int] = {}

    def answer_bfi10(self, persona: Persona, questions: Sequence[str]) -> list[int]:
        sitting = self._sittings.get(persona.id, 0)
        self._sittings[persona.id] = sitting + 1
        rng = random.Random(f"bfi10-profile:{self.seed}:{persona.id}:{persona.name}:{sitting}")
        # Each persona leans a little away from its category's profile, the same way every sitting.
        lean = random.Random(f"bfi10-lean:{self.seed}:{persona.id}:{persona.name}")
        offsets = {t: lean.uniform(-0.75, 0.75) for t in Trait}
        traits = PROFILES[persona.category].traits
        answers = []
        for text in questions:
            item = ITEM_BY_TEXT[text if text in ITEM_BY_TEXT else text.strip() + "."]
            level = traits[item.trait] + offsets[item.trait]
            target = 6.0 - level if item.reversed else level
            answers.append(int(min(5, max(1, round(target + rng.gauss(0.0, self.noise))))))
        return answers


# ---- acceptance ------------------------------------------------------------------------------
def _clamp(value: int) -> int:
    return max(LOW, min(HIGH, value))


def profile_before_scores(category: PersonaCategory, rng: random.Random) -> dict[int, int]:
    """Item scores (-2..+2) before the scenario: the category's, each moved by one point
    with probability 0.15."""
    base = PROFILES[category].acceptance_scores
    return {n: _clamp(s + rng.choice((-1, 1))) if rng.random() < 0.15 else s for n, s in base.items()}


def profile_after_scores(before: dict[int, int], experience: Experience, rng: random.Random) -> dict[int, int]:
    """Item scores after the scenario: *before* moved by what happened.

    Satisfaction items go up one point (each with probability 0.6) when the goal was
    reached with at most one feedback round, and down one point when it was missed; then
    usefulness items go down one point (each with probability 0.5) when the goal was
    missed, and one usefulness item goes down one point after three or more rounds.
    """
    after = dict(before)
    if experience.task_ok and experience.rounds <= 1:
        for n in SATISFACTION_ITEMS:
            if rng.random() < 0.6:
                after[n] = _clamp(after[n] + 1)
    elif not experience.task_ok:
        for n in SATISFACTION_ITEMS:
            after[n] = _clamp(after[n] - 1)
        for n in USEFULNESS_ITEMS:
            if rng.random() < 0.5:
                after[n] = _clamp(after[n] - 1)
    if experience.rounds >= 3:
        n = rng.choice(USEFULNESS_ITEMS)
        after[n] = _clamp(after[n] - 1)
    return after


def ratings_from_scores(scores: dict[int, int]) -> AcceptanceRatings:
    """The ratings a respondent gives to have these item scores (mirrored items negated back)."""
    return AcceptanceRatings(ratings={n: item_score(n, s) for n, s in scores.items()})


# ---- composing instructions: leracs.experiments.personas.styling ------------------------
# ---- the persona ----------------------------------------------------------------------------
_SABOTEUR_PLAN_REMARKS = phrases("saboteur_plan_remarks")
_EXPERT_PLAN_REMARKS = phrases("expert_plan_remarks")
_NEWCOMER_REASKS = phrases("newcomer_reasks")
_NEWCOMER_ENV_REASKS = phrases("newcomer_env_reasks")


class ProfilePersona:
    """An offline persona acting on its category's :class:`CategoryProfile`.

    ``instructions`` are the recorded instructions (None: the package's); ``recorded``
    says whether this persona uses them (the first persona of each category does; others
    compose their own)."""

    kind = "profile"

    def __init__(
        self,
        persona: Persona,
        *,
        instructions: RecordedInstructions | None = None,
        recorded: bool = True,
        seed: int = 0,
    ) -> None:
        self.persona = persona
        self.profile = PROFILES[persona.category]
        self.instructions = instructions if instructions is not None else recorded_instructions()
        self.recorded = recorded
        self.seed = seed
        self.brief: TrialBrief | None = None
        self.rng = random.Random(f"profile:{seed}:{persona.id}")
        self._env_remarked = False
        self._plan_remarked = False
        self._last_instruction = ""
        self._before: dict[int, int] | None = None
        self._short_moves = 0

    # ---- the protocol ---------------------------------------------------------------------
    def begin(self, brief: TrialBrief) -> None:
        self.brief = brief
        self.rng = random.Random(f"profile:{self.seed}:{self.persona.id}:{brief.setting}:{brief.scenario}:{brief.seed}")
        self._env_remarked = False
        self._plan_remarked = False
        self._last_instruction = ""
        self._before = None
        self._short_moves = 0

    def rate(self, phase: Phase, experience: Experience | None = None) -> AcceptanceRatings:
        if self._before is None or phase == "before":
            rng = random.Random(f"rate:{self.seed}:{self.persona.id}:{self.brief}:before")
            self._before = profile_before_scores(self.persona.category, rng)
        if phase == "before" or experience is None:
            return ratings_from_scores(self._before)
        rng = random.Random(f"rate:{self.seed}:{self.persona.id}:{self.brief}:after")
        return ratings_from_scores(profile_after_scores(self._before, experience, rng))

    def review_environment(self, view: EnvironmentView) -> Reply:
        b = self.profile.behaviour
        truth = view.truth
        if truth is None:
            return Reply.approve()
        correct = environments_agree(view.environment, truth)
        first = view.round == 0 and not view.reply
        if correct:
            if first and self.rng.random() < b.false_alarm:
                return Reply.feedback(self._false_alarm(view.environment))
            if not self._env_remarked and self.rng.random() < b.remark:
                self._env_remarked = True
                return Reply.feedback(self._remark(truth))
            return Reply.approve()
        if view.rounds_left <= 0 or self.rng.random() >= b.corrects_environment:
            return Reply.approve()
        sentences = environment_corrections(view.environment, truth)
        if not sentences:
            return Reply.feedback(truth.dumps(indent=None))
        if self.persona.category is PersonaCategory.TECHNICIAN_EXPERT and not all(
            o.marker_id is not None or o in view.environment.objects for o in truth.objects
        ):
            return Reply.feedback(truth.dumps(indent=None))
        return Reply.feedback(". ".join(sentences if b.all_at_once else sentences[:1]))

    def write_instruction(self, view: InstructionView) -> str:
        brief = view.brief
        recorded = self.instructions.get(brief.setting, brief.scenario, self.persona.category)
        if recorded and self.recorded:
            text = recorded
        else:
            request = goal_request(brief.goal_instruction, view.environment)
            text = styled_instruction(self.persona.category, request, view.environment, self.rng)
        self._last_instruction = text
        return text

    def review_plan(self, view: PlanView) -> Reply:
        b = self.profile.behaviour
        category = self.persona.category
        if category is PersonaCategory.CHILD and view.approvable:
            return Reply.approve()
        if view.rounds_left <= 0:
            return Reply.approve()
        if not view.approvable:
            return self._short_or_restate(view)
        reaches = view.verdict is not None and view.verdict.ok
        if not reaches:
            if self.rng.random() >= b.reads_plan:
                return Reply.approve()
            return self._short_or_restate(view)
        if not self._plan_remarked and self.rng.random() < b.plan_remark:
            self._plan_remarked = True
            return Reply.feedback(self._plan_remark(view))
        return Reply.approve()

    # ---- what it says ------------------------------------------------------------------------
    def _short_or_restate(self, view: PlanView) -> Reply:
        """A short answer to the question or a short edit of the plan (at most
        :data:`SHORT_MOVES` in a row), else the instruction said again."""
        move = self._short_move(view)
        if move is not None:
            self._short_moves += 1
            return Reply.feedback(move.text, move.kind)
        self._short_moves = 0
        return Reply.instruction(self._rephrase(view), "restate")

    def _short_move(self, view: PlanView) -> Move | None:
        if view.goal is None or view.truth is None or self._short_moves >= SHORT_MOVES:
            return None
        human = HumanFeedback(view.goal, view.truth, self.rng)
        if view.question:
            return human.answer(view.question)
        return human.correction(view.outcome) if view.outcome is not None else None

    def _false_alarm(self, environment: Environment) -> str:
        objects = [o for o in environment.objects if o.marker_id is not None]
        blocks = [o for o in objects if o.kind in ("cube", "rectangle")]
        cases = [o for o in objects if o.kind == "case"]
        options: list[str] = []
        if len(blocks) >= 2:
            a, other = self.rng.sample(blocks, 2)
            options.append(f"marker {a.marker_id} is the {other.name.replace('_', ' ')}")
        if blocks and cases:
            block, case = self.rng.choice(blocks), self.rng.choice(cases)
            options.append(state_sentence_inside(block, case))
        if objects:
            gone = self.rng.choice(objects)
            options.append(f"there is no {gone.name.replace('_', ' ')}")
        return self.rng.choice(options) if options else "there is no table"

    def _remark(self, truth: Environment) -> str:
        if self.persona.category is PersonaCategory.TECHNICIAN_NEWCOMER:
            return self.rng.choice(_NEWCOMER_ENV_REASKS)
        objects = [o for o in truth.objects if str(o) in truth.object_states]
        if not objects:
            return self.rng.choice(_NEWCOMER_ENV_REASKS)
        chosen = self.rng.choice(objects)
        return state_sentence(chosen, truth.object_states[str(chosen)])

    def _plan_remark(self, view: PlanView) -> str:
        category = self.persona.category
        if category is PersonaCategory.SABOTEUR:
            objects = [o for o in view.environment.objects if o.marker_id is not None]
            name = self.rng.choice(objects).name.replace("_", " ") if objects else "table"
            template = self.rng.choice(_SABOTEUR_PLAN_REMARKS)
            return template.format(name=name, wrong=_wrong_id(view.environment, self.rng))
        if category is PersonaCategory.TECHNICIAN_EXPERT:
            return self.rng.choice(_EXPERT_PLAN_REMARKS)
        return self.rng.choice(_NEWCOMER_REASKS)

    def _rephrase(self, view: PlanView) -> str:
        assert self.brief is not None
        request = goal_request(self.brief.goal_instruction, view.environment)
        disrupt = self.persona.category is PersonaCategory.SABOTEUR and self.rng.random() < 0.3
        text = styled_instruction(self.persona.category, request, view.environment, self.rng, disrupt=disrupt)
        if text == self._last_instruction:
            text = styled_instruction(PersonaCategory.AVERAGE, request, view.environment, self.rng)
        self._last_instruction = text
        return text


def state_sentence_inside(block: Entity, case: Entity) -> str:
    """``the red cube (marker 3) is in the blue case (marker 1)``."""
    return state_sentence(block, State.inside(case))


# ---- the offline persona pool ---------------------------------------------------------------
class PoolProfile(NamedTuple):
    """Who an offline persona of the pool is: the Persona fields short of id and category."""

    name: str
    age: int
    gender: str
    occupation: str
    description: str


#: The pool per category; the first of each is the thesis's persona of that category (Table 4).
PROFILE_POOL: dict[PersonaCategory, tuple[PoolProfile, ...]] = {
    PersonaCategory(name): tuple(
        PoolProfile(p["name"], int(p["age"]), p["gender"], p["occupation"], p["description"]) for p in people
    )
    for name, people in _profile_data()["pool"].items()
}


def profile_personas(n: int) -> list[Persona]:
    """*n* offline personas in round-robin category order (the thesis's five first);
    beyond the pool a number is added to the name."""
    out: list[Persona] = []
    used: dict[PersonaCategory, int] = {}
    for index, category in enumerate(category_sequence(n), start=1):
        k = used.get(category, 0)
        used[category] = k + 1
        pool = PROFILE_POOL[category]
        profile = pool[k % len(pool)]
        if k >= len(pool):
            profile = profile._replace(name=f"{profile.name} {k // len(pool) + 1}")
        out.append(Persona(id=f"{index:04d}", category=category, source="profile", **profile._asdict()))
    return out


def uses_recorded(personas: Sequence[Persona]) -> dict[str, bool]:
    """Which personas use the recorded instructions: the first of each category."""
    seen: set[PersonaCategory] = set()
    out: dict[str, bool] = {}
    for persona in personas:
        out[persona.id] = persona.category not in seen
        seen.add(persona.category)
    return out


__all__ = [
    "PROFILES",
    "PROFILE_POOL",
    "Behaviour",
    "CategoryProfile",
    "PoolProfile",
    "ProfileBfi10Respondent",
    "ProfilePersona",
    "RecordedInstructions",
    "goal_request",
    "profile_after_scores",
    "profile_before_scores",
    "profile_personas",
    "ratings_from_scores",
    "recorded_instructions",
    "styled_instruction",
    "uses_recorded",
]
