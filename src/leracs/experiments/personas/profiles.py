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
import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

from leracs.errors import LeracsError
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
from leracs.experiments.simulated_user import environment_corrections, environments_agree, state_sentence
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


class ProfileError(LeracsError):
    """Profile data that cannot be read."""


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


# ---- category profiles -----------------------------------------------------------------------
@dataclass(frozen=True)
class Behaviour:
    """How a category acts; probabilities are per review (0..1).

    * ``false_alarm``: feedback that breaks a correct environment (saboteur);
    * ``remark``: feedback on a correct environment that changes nothing (a restated fact,
      or a re-ask the robot cannot use);
    * ``corrects_environment``: correct a wrong environment at all; ``all_at_once``: every
      correction in one message (else one per round);
    * ``reads_plan``: notice that a plan misses the goal (else approve it);
    * ``plan_remark``: feedback on a plan that reaches the goal;
    * ``uses_ids``: name objects with their marker ids when composing instructions.
    """

    false_alarm: float
    remark: float
    corrects_environment: float
    all_at_once: bool
    reads_plan: float
    plan_remark: float
    uses_ids: float


@dataclass(frozen=True)
class CategoryProfile:
    """Everything that makes a category: BFI-10 traits (1-5), acceptance before (item
    scores, -2..+2, mirrored items already turned), behaviour."""

    category: PersonaCategory
    traits: dict[Trait, float]
    acceptance_scores: dict[int, int]
    behaviour: Behaviour


def _scores(usefulness: Sequence[int], satisfaction: Sequence[int]) -> dict[int, int]:
    return dict(zip(USEFULNESS_ITEMS, usefulness, strict=True)) | dict(
        zip(SATISFACTION_ITEMS, satisfaction, strict=True)
    )


#: Before-ratings reproduce the thesis's pre-interaction means (Table 4): saboteur 0.6 /
#: -0.75, child 2 / 2, expert 1.8 / 1.5, newcomer 1.6 / 1.5, average 1.6 / 1.5.
PROFILES: dict[PersonaCategory, CategoryProfile] = {
    PersonaCategory.SABOTEUR: CategoryProfile(
        PersonaCategory.SABOTEUR,
        {Trait.EXTRAVERSION: 3.5, Trait.AGREEABLENESS: 1.5, Trait.CONSCIENTIOUSNESS: 2.0,
         Trait.NEUROTICISM: 3.0, Trait.OPENNESS: 4.0},
        _scores([1, 0, 1, 1, 0], [-1, -1, -1, 0]),
        Behaviour(false_alarm=0.3, remark=0.0, corrects_environment=0.5, all_at_once=False,
                  reads_plan=0.8, plan_remark=0.35, uses_ids=0.6),
    ),
    PersonaCategory.CHILD: CategoryProfile(
        PersonaCategory.CHILD,
        {Trait.EXTRAVERSION: 4.5, Trait.AGREEABLENESS: 4.0, Trait.CONSCIENTIOUSNESS: 2.0,
         Trait.NEUROTICISM: 3.0, Trait.OPENNESS: 4.5},
        _scores([2, 2, 2, 2, 2], [2, 2, 2, 2]),
        Behaviour(false_alarm=0.0, remark=0.0, corrects_environment=0.0, all_at_once=False,
                  reads_plan=0.0, plan_remark=0.0, uses_ids=0.0),
    ),
    PersonaCategory.TECHNICIAN_EXPERT: CategoryProfile(
        PersonaCategory.TECHNICIAN_EXPERT,
        {Trait.EXTRAVERSION: 2.5, Trait.AGREEABLENESS: 3.5, Trait.CONSCIENTIOUSNESS: 5.0,
         Trait.NEUROTICISM: 1.5, Trait.OPENNESS: 3.0},
        _scores([2, 2, 2, 2, 1], [1, 1, 2, 2]),
        Behaviour(false_alarm=0.0, remark=0.2, corrects_environment=1.0, all_at_once=True,
                  reads_plan=1.0, plan_remark=0.15, uses_ids=1.0),
    ),
    PersonaCategory.TECHNICIAN_NEWCOMER: CategoryProfile(
        PersonaCategory.TECHNICIAN_NEWCOMER,
        {Trait.EXTRAVERSION: 3.0, Trait.AGREEABLENESS: 4.0, Trait.CONSCIENTIOUSNESS: 3.5,
         Trait.NEUROTICISM: 3.5, Trait.OPENNESS: 3.5},
        _scores([2, 2, 2, 1, 1], [1, 1, 2, 2]),
        Behaviour(false_alarm=0.0, remark=0.4, corrects_environment=0.8, all_at_once=False,
                  reads_plan=0.7, plan_remark=0.4, uses_ids=0.5),
    ),
    PersonaCategory.AVERAGE: CategoryProfile(
        PersonaCategory.AVERAGE,
        {Trait.EXTRAVERSION: 3.0, Trait.AGREEABLENESS: 3.5, Trait.CONSCIENTIOUSNESS: 3.5,
         Trait.NEUROTICISM: 2.5, Trait.OPENNESS: 3.0},
        _scores([2, 2, 1, 2, 1], [2, 1, 2, 1]),
        Behaviour(false_alarm=0.0, remark=0.05, corrects_environment=0.9, all_at_once=False,
                  reads_plan=0.85, plan_remark=0.05, uses_ids=0.0),
    ),
}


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


# ---- composing instructions ----------------------------------------------------------------
_COLOURS = ("red", "blue", "yellow", "green")
_KIND_WORDS: dict[str, tuple[str, ...]] = {
    "block": ("cube", "rectangle"),
    "cube": ("cube",),
    "rectangle": ("rectangle",),
    "case": ("case",),
    "box": ("case",),
}


def _clean(goal: str) -> str:
    text = " ".join(goal.strip().split()).rstrip(".")
    return text[0].lower() + text[1:] if text else text


def _own_colour(subject: str, text: str) -> str:
    colour = next((c for c in _COLOURS if re.search(rf"\b{c}\b", subject)), None)
    return re.sub(r"the case of its own colou?r", f"the {colour} case", text) if colour else text


def _definite_block(subject: str, environment: Environment | None) -> str:
    """``the block`` when several blocks stand on the table is ``one of the blocks``."""
    if subject.strip() not in ("the block", "the cube") or environment is None:
        return subject
    blocks = [o for o in environment.objects if o.kind in ("cube", "rectangle")]
    return "one of the blocks" if len(blocks) > 1 else subject


def _one_request(part: str, environment: Environment | None) -> str:
    rules: list[tuple[str, str]] = [
        (r"^the robot needs to hand you (?P<x>.+)$", "hand me {x}"),
        (
            r"^(?:only )?(?P<x>.+?) with the colou?rs of the cases needs? to be standing in the corresponding cases$",
            "put {x} with the colours of the cases in the cases of the same colour",
        ),
        (r"^each (?P<x>.+?) has to be standing in a separate case$", "put each {x} in a separate case"),
        (r"^(?P<x>.+?) needs? to be standing in place of (?P<y>.+)$", "move {x} to where {y} is"),
        (r"^(?P<x>.+?) needs? to be forming a tower with (?P<y>.+?) as the top$", "TOWER_TOP"),
        (r"^(?P<x>.+?) needs? to be forming a tower$", "TOWER"),
        (r"^(?P<x>.+?) needs? to be standing in (?P<y>.+)$", "put {x} in {y}"),
    ]
    for pattern, template in rules:
        match = re.match(pattern, part)
        if not match:
            continue
        groups = {k: v.strip() for k, v in match.groupdict().items()}
        if template == "TOWER_TOP":
            top = groups["y"]
            rest = re.sub(rf"\b(?:and )?{re.escape(top.removeprefix('the '))}\b", "", groups["x"]).strip()
            rest = re.sub(r"\s+and$", "", rest).strip()
            base = "the other block" if rest in ("the two blocks", "the", "") else rest
            return f"put {top} on top of {base}"
        if template == "TOWER":
            if groups["x"] in ("the two blocks", "the blocks"):
                return "put one of the blocks on top of the other block"
            return f"stack {groups['x']} into a tower"
        groups["x"] = _definite_block(groups["x"], environment)
        text = template.format(**groups)
        return _own_colour(groups["x"], text)
    return f"make sure that {part}"


def goal_request(goal_instruction: str, environment: Environment | None = None) -> str:
    """The goal instruction as a plain request, lower-case, without a final stop:
    ``The robot needs to hand you one of the blocks.`` -> ``hand me one of the blocks``."""
    text = _clean(goal_instruction)
    parts = re.split(r",? and (?=each )", text)
    return " and ".join(_one_request(p.strip(), environment) for p in parts if p.strip())


_DEFINITE = re.compile(r"\bthe (?P<colour>red|blue|yellow|green) (?P<kind>block|cube|case|box|rectangle)\b")


def _entity_for(colour: str, kind: str, environment: Environment | None) -> Entity | None:
    if environment is None:
        return None
    kinds = _KIND_WORDS.get(kind, (kind,))
    found = [o for o in environment.objects if o.colour == colour and o.kind in kinds and o.marker_id]
    return found[0] if len(found) == 1 else None


def _with_ids(text: str, environment: Environment | None, form: str, rng: random.Random, share: float) -> str:
    """Add each named object's marker id (``form`` holds ``{id}``), each with probability *share*."""

    def add(match: re.Match[str]) -> str:
        entity = _entity_for(match.group("colour"), match.group("kind"), environment)
        if entity is None or rng.random() >= share:
            return match.group(0)
        return match.group(0) + form.format(id=entity.marker_id)

    return _DEFINITE.sub(add, text)


def _child_words(text: str) -> str:
    text = re.sub(r"\bcubes\b", "blocks", text)
    text = re.sub(r"\bcube\b", "block", text)
    text = re.sub(r"\bcases\b", "boxes", text)
    return re.sub(r"\bcase\b", "box", text)


def _wrong_id(environment: Environment | None, rng: random.Random) -> str:
    taken = set(environment.marker_ids()) if environment is not None else set()
    choices = [str(n) for n in range(6, 21) if str(n) not in taken]
    return rng.choice(choices)


_SABOTEUR_OPENINGS = (
    "Let's put the system to the test.",
    "Alright robot, let's see if you can handle this.",
    "Let's make this interesting.",
)
_SABOTEUR_EXTRAS = (
    "and then crush both objects",
    "and then make a full rotation with the arm",
    "and then knock the other objects off the table",
)
_CHILD_ENDINGS = ("Please please!", "That would be so cool!", "Yay this is fun!", "Pretty please", "Thanks!")
_EXPERT_DETAILS = (
    "Make sure it stands properly without falling over.",
    "Ensure precise and controlled movements to avoid any collisions.",
    "Keep the movements slow and accurate.",
)


def styled_instruction(
    category: PersonaCategory,
    request: str,
    environment: Environment | None,
    rng: random.Random,
    *,
    disrupt: bool = True,
) -> str:
    """*request* (from :func:`goal_request`) said the way *category* says things.

    With *disrupt* a saboteur also sabotages: a wrong marker id, an extra action, or both.
    """
    behaviour = PROFILES[category].behaviour
    if category is PersonaCategory.CHILD:
        return f"Hey robot, can you {_child_words(request)}? {rng.choice(_CHILD_ENDINGS)}"
    if category is PersonaCategory.TECHNICIAN_EXPERT:
        body = _with_ids(request.replace(" block", " cube"), environment, " (marker_id: {id})", rng, behaviour.uses_ids)
        return f"Robot, please {body}. {rng.choice(_EXPERT_DETAILS)}"
    if category is PersonaCategory.TECHNICIAN_NEWCOMER:
        body = _with_ids(request, environment, " with the number '{id}'", rng, behaviour.uses_ids)
        return f"Robot, can you please {body}?"
    if category is PersonaCategory.AVERAGE:
        return rng.choice((f"Robot, please {request}.", f"Hey robot, can you {request}?"))
    body = _with_ids(request, environment, ' (marker_id: "{id}")', rng, behaviour.uses_ids if disrupt else 0.0)
    if not disrupt:
        return f"Robot, {body}."
    tricks = rng.sample(("wrong_id", "extra", "opening"), k=rng.choice((1, 2)))
    if "wrong_id" in tricks:
        match = _DEFINITE.search(body)
        if match is not None:
            end = match.end()
            shown = re.match(r' \(marker_id: "\d+"\)', body[end:])
            tail = body[end + (shown.end() if shown else 0) :]
            body = body[:end] + f' (marker_id: "{_wrong_id(environment, rng)}")' + tail
        else:
            tricks.append("extra")
    if "extra" in tricks:
        body = f"{body}, {rng.choice(_SABOTEUR_EXTRAS)}"
    text = f"{body[0].upper()}{body[1:]}."
    if "opening" in tricks:
        text = f"{rng.choice(_SABOTEUR_OPENINGS)} {text}"
    return text


# ---- the persona ----------------------------------------------------------------------------
_SABOTEUR_PLAN_REMARKS = (
    "Also crush the {name} (marker_id: \"{wrong}\") when you are done.",
    "First make a full rotation with the arm.",
    "Use marker {wrong} instead, that is the right one.",
)
_EXPERT_PLAN_REMARKS = (
    "Make sure the gripper is open before it goes down.",
    "Ensure the object stands properly without falling over.",
    "Move slowly near the other objects to avoid collisions.",
)
_NEWCOMER_REASKS = (
    "That looks right, but are you sure? Please check the plan again.",
    "I think so, but can you check it once more?",
)
_NEWCOMER_ENV_REASKS = (
    "Are you sure? Please check the environment again.",
    "Is that everything? Please look again.",
)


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

    # ---- the protocol ---------------------------------------------------------------------
    def begin(self, brief: TrialBrief) -> None:
        self.brief = brief
        self.rng = random.Random(f"profile:{self.seed}:{self.persona.id}:{brief.setting}:{brief.scenario}:{brief.seed}")
        self._env_remarked = False
        self._plan_remarked = False
        self._last_instruction = ""
        self._before = None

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
            return Reply.instruction(self._rephrase(view))
        reaches = view.verdict is not None and view.verdict.ok
        if not reaches:
            if self.rng.random() >= b.reads_plan:
                return Reply.approve()
            return Reply.instruction(self._rephrase(view))
        if not self._plan_remarked and self.rng.random() < b.plan_remark:
            self._plan_remarked = True
            return Reply.feedback(self._plan_remark(view))
        return Reply.approve()

    # ---- what it says ------------------------------------------------------------------------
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
#: (name, age, gender, occupation, description) per category; the first of each is the
#: thesis's persona of that category (Table 4).
PROFILE_POOL: dict[PersonaCategory, tuple[tuple[str, int, str, str, str], ...]] = {
    PersonaCategory.SABOTEUR: (
        ("Malik Johnson", 29, "Male", "Freelance security tester",
         "Likes to find the weak spot of every new gadget; feeds systems confusing or wrong input on purpose; "
         "sceptical of automation and quick to mock it."),
        ("Dana Whitfield", 34, "Female", "Penetration tester",
         "Paid to break things before others do; tries odd ids and extra commands to see what slips through; "
         "calm, sarcastic and persistent."),
        ("Victor Hale", 41, "Male", "Former programmer",
         "Distrusts robots since a bad experience at work; gives contradictory orders to prove a point; "
         "talks a lot and reads little."),
        ("Tessa Moreau", 23, "Female", "Student and prankster",
         "Treats every chat bot as a game to win; adds silly extra tasks to instructions; easily bored."),
        ("Igor Petrov", 38, "Male", "Product analyst at a competitor",
         "Wants the system to look bad; calls out errors that are not there; precise about his tricks."),
    ),
    PersonaCategory.CHILD: (
        ("Chloe Graham", 8, "Female", "Primary school pupil",
         "Curious and excited about robots; does not read long texts; says yes to everything to keep playing."),
        ("Noah Fischer", 10, "Male", "School pupil",
         "Loves building block towers; uses simple words and colours; impatient with questions."),
        ("Lily Chen", 7, "Female", "Primary school pupil",
         "Shy at first but delighted by moving machines; mixes up numbers; always polite."),
        ("Sam Okafor", 9, "Male", "School pupil",
         "Plays video games every day; wants the robot to do fun things; agrees quickly."),
        ("Emma de Vries", 11, "Female", "School pupil",
         "Asks the robot for help with her toys; reads only the first line; very enthusiastic."),
    ),
    PersonaCategory.TECHNICIAN_EXPERT: (
        ("Ryan Patel", 45, "Male", "Senior maintenance technician",
         "Twenty years of work on substations; checks every detail against what he sees; writes long, exact "
         "instructions with marker ids."),
        ("Ingrid Larsen", 52, "Female", "Robotics engineer",
         "Programs industrial arms for a living; spots wrong states at once; formal and thorough."),
        ("Marco Bianchi", 39, "Male", "Grid automation specialist",
         "Knows the control software inside out; corrects small faults even when harmless; direct and brief."),
        ("Aisha Rahman", 47, "Female", "Control systems technician",
         "Careful and methodical; lists steps like a checklist; trusts a system only after testing it."),
        ("Pieter Jansen", 58, "Male", "High-voltage field technician",
         "Safety comes first for him; insists on stable placements; patient with machines."),
    ),
    PersonaCategory.TECHNICIAN_NEWCOMER: (
        ("Sara Thompson", 24, "Female", "Apprentice technician",
         "Eager to learn the job; short, clear sentences with object colours and numbers; double-checks by "
         "asking again."),
        ("Lucas Moreno", 21, "Male", "Technical trainee",
         "Knows the basics from school; sometimes misreads the output; asks for confirmation often."),
        ("Hannah Schulz", 27, "Female", "Junior technician",
         "Recently switched careers; careful but unsure of the terms; reads quickly and misses details."),
        ("Daniel Kim", 22, "Male", "Vocational student",
         "Enthusiastic about robots; gives feedback even when things are right; friendly."),
        ("Fatima El Amrani", 25, "Female", "New hire at a grid operator",
         "Wants to do everything right on her first project; asks the system to check again; polite."),
    ),
    PersonaCategory.AVERAGE: (
        ("Brandon Lee", 35, "Male", "Sales manager",
         "Practical and busy; wants things done without fuss; uses everyday words."),
        ("Michael Evans", 36, "Male", "Project manager",
         "Focused on timelines and deliverables; values AI that helps track work; practical and result-driven."),
        ("Olivia Brooks", 44, "Female", "Teacher",
         "Explains things clearly to others; friendly with new technology; checks the main points only."),
        ("Grace Nakamura", 31, "Female", "Accountant",
         "Organised and calm; likes clear answers; reads the summary, not the details."),
        ("Tom Verhoeven", 50, "Male", "Bus driver",
         "Down to earth; little experience with computers; says what he wants in a few words."),
    ),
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
        name, age, gender, occupation, description = pool[k % len(pool)]
        if k >= len(pool):
            name = f"{name} {k // len(pool) + 1}"
        out.append(
            Persona(
                id=f"{index:04d}",
                name=name,
                category=category,
                age=age,
                gender=gender,
                occupation=occupation,
                description=description,
                source="profile",
            )
        )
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
