"""The simulated user: plays the human of the validation experiment (thesis Sec. 2.2.2).

It does what the person at the table did in each trial:

1. **Environment interpretation (EI).** Compare the interpreted Environment with the
   truth (the simulator's) and, while they differ, give corrective feedback in plain
   language — ``marker 3 is the red cube``, ``there is also a blue case with marker 1``,
   ``there is no marker 5``, ``the red cube (marker 3) is in the red case (marker 2)`` —
   which the interpreter turns into a corrected Environment.
2. **Task sequence generation (TSG).** Judge each proposed plan: does it pass the plan
   check, and does a dry run of it in a copy of the world reach the goal? If not, say
   what went wrong and what should hold instead, and ask for a new plan.

Each review allows :data:`MAX_FEEDBACK_ROUNDS` rounds. A review that ends successful after
*r* rounds scores ``1 - 0.25 r`` (the thesis's penalty), one that does not scores 0 and
counts all its rounds, so that ``tries = 1 + env rounds + task rounds`` as in the
thesis's data. The sentences are the ones :mod:`leracs.session.corrections` reads, so the
offline interpreter can take them; an interpreter with its own ``revise`` gets them too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

from leracs.errors import LeracsError, UsageError
from leracs.planning.plan import TaskPlan
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment

#: Feedback rounds allowed per review (thesis: four chances).
MAX_FEEDBACK_ROUNDS = 4
#: Score lost per feedback round.
ROUND_PENALTY = 0.25
#: The table, where an object added by its marker starts.
TABLE = Entity(name="table")


def review_score(success: bool, rounds: int) -> float:
    """``1 - 0.25 * rounds`` for a successful review (not below 0), else 0."""
    return max(0.0, 1.0 - ROUND_PENALTY * rounds) if success else 0.0


# ---- words --------------------------------------------------------------------------
def object_words(entity: Entity) -> str:
    """``red cube`` for ``<red_cube(marker_id:"3")>``."""
    return entity.name.replace("_", " ")


def mention(entity: Entity) -> str:
    """How the user names an object: ``the red cube (marker 3)``, ``the table``."""
    if entity.marker_id is None:
        return f"the {object_words(entity)}"
    return f"the {object_words(entity)} (marker {entity.marker_id})"


def state_sentence(entity: Entity, state: State) -> str:
    """A sentence that puts *entity* in *state*: ``the red cube (marker 3) is on the table``."""
    subject = mention(entity)
    if state.kind is StateKind.INSIDE_SOMETHING and state.target is not None:
        return f"{subject} is in {mention(state.target)}"
    if state.kind is StateKind.ON_SOMETHING and state.target is not None:
        return f"{subject} is on {mention(state.target)}"
    if state.kind is StateKind.INSIDE_HAND:
        return f"{subject} is in the hand"
    return f"{subject} is {state.kind.value}"


def _same_state(a: State | None, b: State | None) -> bool:
    if a is None or b is None:
        return a is b
    if a.kind is b.kind and a.target == b.target:
        return True
    # The thesis writes on_something(<case>) for a block in a case: the same place.
    targets = a.target is not None and a.target == b.target and a.target.kind.endswith("case")
    kinds = {a.kind, b.kind} == {StateKind.ON_SOMETHING, StateKind.INSIDE_SOMETHING}
    return targets and kinds


def environment_corrections(interpreted: Environment, truth: Environment) -> list[str]:
    """The sentences that turn *interpreted* into *truth* (empty when they agree).

    Objects are fixed first (renamed by their marker, added, removed), then states, in
    the truth's words, so each sentence names objects the way the previous ones left them.
    """
    sentences: list[str] = []
    seen_by_marker = {o.marker_id: o for o in interpreted.objects if o.marker_id is not None}
    true_markers = {o.marker_id for o in truth.objects if o.marker_id is not None}
    unmarked_seen = {o for o in interpreted.objects if o.marker_id is None}
    for obj in truth.objects:
        if obj.marker_id is None:
            continue
        seen = seen_by_marker.get(obj.marker_id)
        if seen is None:
            sentences.append(f"there is also a {object_words(obj)} with marker {obj.marker_id}")
        elif seen.name != obj.name:
            sentences.append(f"marker {obj.marker_id} is the {object_words(obj)}")
    for marker_id in sorted(seen_by_marker):
        if marker_id not in true_markers:
            sentences.append(f"there is no marker {marker_id}")
    for seen in sorted(unmarked_seen - set(truth.objects)):
        sentences.append(f"there is no {object_words(seen)}")
    for obj in truth.objects:
        wanted = truth.object_states.get(str(obj))
        if wanted is None:
            continue
        if obj not in interpreted.objects:
            # An object added by marker starts on the table; say where else it is.
            if not (wanted.kind is StateKind.ON_SOMETHING and wanted.target == TABLE):
                sentences.append(state_sentence(obj, wanted))
        elif not _same_state(interpreted.object_states.get(str(obj)), wanted):
            sentences.append(state_sentence(obj, wanted))
    return sentences


def _expressible(interpreted: Environment, truth: Environment) -> bool:
    """Whether the sentences can describe every fix (unmarked objects cannot be added)."""
    return all(o.marker_id is not None or o in interpreted.objects for o in truth.objects)


def environments_agree(interpreted: Environment, truth: Environment) -> bool:
    """Same objects (name and marker) in the same states; a block on or in a case is the same."""
    if set(interpreted.objects) != set(truth.objects):
        return False
    return all(
        _same_state(interpreted.object_states.get(str(o)), truth.object_states.get(str(o))) for o in truth.objects
    )


# ---- reviews ------------------------------------------------------------------------
@dataclass(frozen=True)
class FeedbackRound:
    """One round: what the user said, and what came back (the changes, or the error)."""

    feedback: str
    reply: str = ""


@dataclass
class EnvironmentReview:
    """The outcome of reviewing an interpretation: the environment the trial goes on with."""

    environment: Environment
    success: bool
    rounds: list[FeedbackRound] = field(default_factory=list)

    @property
    def score(self) -> float:
        return review_score(self.success, len(self.rounds))


#: Where the judgement of a plan stopped (see :class:`PlanJudgement`).
Stage = Literal["planner", "question", "check", "dry_run", "goal", "approved"]


@dataclass(frozen=True)
class PlanJudgement:
    """The user's verdict on one proposed plan.

    ``stage`` is where it stopped: ``planner`` (no plan came), ``question`` (the planner
    asks instead of planning), ``check`` (the plan checker refused it), ``dry_run`` (a
    step failed in the copy of the world), ``goal`` (the dry run ended, the goal does not
    hold) or ``approved``.
    """

    stage: Stage
    details: tuple[str, ...] = ()
    sim_time_s: float = 0.0

    @property
    def ok(self) -> bool:
        return self.stage == "approved"


@dataclass
class PlanProposal:
    """One plan the planner proposed (None when it raised), with its judgement."""

    plan: TaskPlan | None
    judgement: PlanJudgement
    feedback: str = ""


@dataclass
class PlanReview:
    """The outcome of reviewing plans: the approved plan, if any, and every proposal."""

    approved: TaskPlan | None
    proposals: list[PlanProposal] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.approved is not None

    @property
    def rounds(self) -> int:
        """Feedback rounds given: one per proposal after the first."""
        return max(0, len(self.proposals) - 1)

    @property
    def score(self) -> float:
        return review_score(self.success, self.rounds)


class SimulatedUser:
    """The human of the experiment: compares, judges and gives feedback, at most *max_rounds* times."""

    def __init__(self, max_rounds: int = MAX_FEEDBACK_ROUNDS) -> None:
        if max_rounds < 0:
            raise UsageError(f"max_rounds must be 0 or more, got {max_rounds}")
        self.max_rounds = max_rounds

    # ---- environment ----------------------------------------------------------------
    def environment_feedback(self, interpreted: Environment, truth: Environment) -> str:
        """What the user says about *interpreted*: ``""`` when it is right.

        Several corrections are joined with ``. ``; where sentences cannot say it (an
        unmarked object is missing) the user pastes the right environment as JSON.
        """
        if environments_agree(interpreted, truth):
            return ""
        if not _expressible(interpreted, truth):
            return truth.dumps(indent=None)
        return ". ".join(environment_corrections(interpreted, truth))

    def review_environment(
        self,
        interpreted: Environment,
        truth: Environment,
        revise: Callable[[Environment, str], Environment],
    ) -> EnvironmentReview:
        """Give feedback until *interpreted* agrees with *truth* or the rounds run out.

        *revise* is the interpreter's correction (environment, feedback) -> environment; a
        LeracsError from it is its reply, and the round counts.
        """
        review = EnvironmentReview(interpreted, success=False)
        current = interpreted
        while True:
            feedback = self.environment_feedback(current, truth)
            if not feedback:
                review.environment, review.success = current, True
                return review
            if len(review.rounds) >= self.max_rounds:
                review.environment = current
                return review
            try:
                revised = revise(current, feedback)
            except LeracsError as exc:
                review.rounds.append(FeedbackRound(feedback, f"error: {exc}"))
                continue
            changes = "; ".join(environment_corrections(current, revised)) or "nothing changed"
            review.rounds.append(FeedbackRound(feedback, changes))
            current = revised

    # ---- plans ----------------------------------------------------------------------
    def plan_feedback(self, judgement: PlanJudgement, goal_text: str) -> str:
        """What the user says about a plan that was not approved (``""`` if it was)."""
        if judgement.ok:
            return ""
        first = "; ".join(judgement.details[:3])
        restate = f"What I want: {goal_text}." if goal_text else ""
        opening = {
            "planner": f"I got no plan ({first})." if first else "I got no plan.",
            "question": f"You asked: {first}." if first else "You asked a question instead of planning.",
            "check": f"The plan does not pass the check: {first}." if first else "The plan does not pass the check.",
            "dry_run": f"Trying the plan, it failed at {first}." if first else "Trying the plan, a step failed.",
            "goal": f"After the plan, {first}." if first else "After the plan, the task is not done.",
        }.get(judgement.stage, first)
        return " ".join(part for part in (opening, restate) if part)

    def review_plans(
        self,
        propose: Callable[[str | None], TaskPlan],
        judge: Callable[[TaskPlan], PlanJudgement],
        goal_text: str,
    ) -> PlanReview:
        """Ask for plans and judge them until one is approved or the rounds run out.

        *propose(None)* gives the first plan, *propose(feedback)* the next one after the
        user's feedback; a LeracsError from it is a failed proposal (the round counts).
        """
        review = PlanReview(approved=None)
        feedback: str | None = None
        while True:
            plan: TaskPlan | None
            try:
                plan = propose(feedback)
            except LeracsError as exc:
                plan, judgement = None, PlanJudgement("planner", (str(exc).splitlines()[0],))
            else:
                judgement = judge(plan)
            proposal = PlanProposal(plan, judgement)
            review.proposals.append(proposal)
            if judgement.ok:
                review.approved = plan
                return review
            if review.rounds >= self.max_rounds:
                return review
            feedback = self.plan_feedback(judgement, goal_text)
            proposal.feedback = feedback
