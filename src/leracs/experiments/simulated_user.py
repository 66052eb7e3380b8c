"""The simulated user: plays the human of the validation experiment (thesis Sec. 2.2.2).

It does what the person at the table did in each trial:

1. **Environment interpretation (EI).** Compare the interpreted Environment with the
   truth (the simulator's) and, while they differ, give corrective feedback in plain
   language — ``marker 3 is the red cube``, ``there is also a blue case with marker 1``,
   ``there is no marker 5``, ``the red cube (marker 3) is in the red case (marker 2)`` —
   which the interpreter turns into a corrected Environment
   (:mod:`leracs.experiments.environment_words`).
2. **Task sequence generation (TSG).** Judge each proposed plan as a person reads it
   (:func:`leracs.experiments.validation.judge.judge_plan`: the steps run in the
   symbolic model from the true table, and the plan's predicted environment after); if
   it is wrong, say in words what is wrong and what is wanted, and ask for a new plan.
   A question from the planner is answered by saying the goal again in other words.

The user talks to a :class:`~leracs.session.chat.ChatSession` through the calls the
terminal and the web page make (``feedback``, ``approve``, ``instruction``).

Each review allows :data:`MAX_FEEDBACK_ROUNDS` rounds. A review that ends successful after
*r* rounds scores ``1 - 0.25 r`` (the thesis's penalty), one that does not scores 0 and
counts all its rounds, so that ``tries = 1 + env rounds + task rounds`` as in the
thesis's data. The sentences are the ones :mod:`leracs.session.corrections` reads, so the
offline interpreter can take them; an interpreter with its own ``revise`` gets them too.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

from leracs.errors import UsageError
from leracs.experiments.environment_words import (
    TABLE,
    environment_corrections,
    environments_agree,
    expressible,
    mention,
    object_words,
    state_sentence,
)
from leracs.experiments.human_feedback import HumanFeedback, Move, Outcome
from leracs.planning.plan import TaskPlan
from leracs.scene.environment import Environment
from leracs.session.events import Role, Turn, TurnKind

logger = logging.getLogger(__name__)

#: Feedback rounds allowed per review (thesis: four chances).
MAX_FEEDBACK_ROUNDS = 4
#: Short answers or edits in a row before the human-like user says the whole goal again.
SHORT_MOVES = 2
#: Draws of other words for a short move whose words were already said in this review.
REDRAWS = 6
#: Score lost per feedback round.
ROUND_PENALTY = 0.25


def review_score(success: bool, rounds: int) -> float:
    """``1 - 0.25 * rounds`` for a successful review (not below 0), else 0."""
    return max(0.0, 1.0 - ROUND_PENALTY * rounds) if success else 0.0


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
Stage = Literal["planner", "question", "check", "symbolic", "goal", "prediction", "approved"]


@dataclass(frozen=True)
class PlanJudgement:
    """The user's verdict on one proposed plan.

    ``stage`` is where it stopped: ``planner`` (no plan came), ``question`` (the planner
    asks instead of planning), ``check`` (a step is not a primitive call), ``symbolic``
    (a step's preconditions fail when the plan is run in the symbolic model from the true
    environment), ``goal`` (that run ends and the goal does not hold), ``prediction`` (the
    plan's own environment_after disagrees with that run) or ``approved``.
    """

    stage: Stage
    details: tuple[str, ...] = ()
    #: Where the plan's steps leave the objects, run from the true table (None: they cannot run)
    outcome: Outcome | None = None

    @property
    def ok(self) -> bool:
        return self.stage == "approved"


@dataclass
class PlanProposal:
    """One plan the planner proposed (None when it raised), with its judgement."""

    plan: TaskPlan | None
    judgement: PlanJudgement
    feedback: str = ""
    #: the kind of what the user said about it (approve, answer, destination, ..., restate)
    kind: str = ""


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

    @property
    def tries(self) -> int:
        """Plans shown until the approved one (all of them when none was approved)."""
        return len(self.proposals)

    @property
    def kinds(self) -> list[str]:
        """What kind of feedback each proposal got, in order."""
        return [p.kind for p in self.proposals if p.kind]


class ChatLike(Protocol):
    """The calls of :class:`~leracs.session.chat.ChatSession` a user makes (terminal, web, here)."""

    environment: Environment | None
    plan: TaskPlan | None

    def feedback(self, text: str) -> list[Turn]: ...

    def approve(self) -> list[Turn]: ...

    def instruction(self, text: str) -> list[Turn]: ...


Rephrase = Callable[[str, int], str]


def restate_goal(goal_text: str, attempt: int) -> str:
    """The goal said again (the local fallback of :func:`leracs.experiments.rephrase.rephrase`)."""
    goal = goal_text.strip().rstrip(".")
    return f"What I want: {goal}." if goal else ""


def _robot_reply(turns: list[Turn]) -> str:
    texts = [t.text for t in turns if t.role is Role.ROBOT and t.kind in (TurnKind.TEXT, TurnKind.ERROR)]
    return " ".join(texts)[:400]


class SimulatedUser:
    """The human of the experiment: compares, judges and gives feedback, at most *max_rounds* times.

    It talks to a chat session through the calls the terminal and the web page make.
    *rephrase(goal, attempt)* says the goal again in other words when the planner asks a
    question or gives no plan.
    """

    def __init__(
        self,
        max_rounds: int = MAX_FEEDBACK_ROUNDS,
        rephrase: Rephrase | None = None,
        human: HumanFeedback | None = None,
    ) -> None:
        if max_rounds < 0:
            raise UsageError(f"max_rounds must be 0 or more, got {max_rounds}")
        self.max_rounds = max_rounds
        self.rephrase = rephrase or restate_goal
        #: short answers and edits (None: the goal is restated on every wrong plan)
        self.human = human

    # ---- environment ----------------------------------------------------------------
    def environment_feedback(self, interpreted: Environment, truth: Environment) -> str:
        """What the user says about *interpreted*: ``""`` when it is right.

        Several corrections are joined with ``. ``; where sentences cannot say it (an
        unmarked object is missing) the user pastes the right environment as JSON.
        """
        if environments_agree(interpreted, truth):
            return ""
        if not expressible(interpreted, truth):
            return truth.dumps(indent=None)
        return ". ".join(environment_corrections(interpreted, truth))

    def review_environment(self, session: ChatLike, truth: Environment) -> EnvironmentReview:
        """Give feedback on the session's environment until it agrees with *truth* or the
        rounds run out, then approve it (the trial goes on with what it has). Sentences
        that changed nothing are not said twice: the user gives the whole environment
        as JSON instead, as a person would write it out."""
        assert session.environment is not None, "take a snapshot first"
        review = EnvironmentReview(session.environment, success=False)
        while True:
            current = session.environment
            assert current is not None
            feedback = self.environment_feedback(current, truth)
            if not feedback:
                review.success = True
                break
            if len(review.rounds) >= self.max_rounds:
                break
            if review.rounds and review.rounds[-1].feedback == feedback:
                # Not understood last time (nothing changed): spell the whole table out instead.
                feedback = truth.dumps(indent=None)
            turns = session.feedback(feedback)
            review.rounds.append(FeedbackRound(feedback, _robot_reply(turns)))
        review.environment = session.environment or review.environment
        session.approve()
        return review

    # ---- plans ----------------------------------------------------------------------
    def plan_feedback(self, judgement: PlanJudgement, goal_text: str, attempt: int = 0) -> str:
        """What the user says about a plan that was not approved (``""`` if it was)."""
        if judgement.ok:
            return ""
        if judgement.stage in ("question", "planner"):
            return self.rephrase(goal_text, attempt)
        first = "; ".join(judgement.details[:3])
        restate = f"What I want: {goal_text.strip().rstrip('.')}." if goal_text.strip() else ""
        opening = {
            "check": f"Those steps are not robot actions: {first}." if first else "Those are not robot actions.",
            "symbolic": f"That cannot work on this table: {first}." if first else "That cannot work on this table.",
            "goal": f"That is not what I asked: {first}." if first else "That does not do what I asked.",
            "prediction": (
                f"Your environment after the plan is wrong: {first}." if first else "Your environment after is wrong."
            ),
        }.get(judgement.stage, first)
        return " ".join(part for part in (opening, restate) if part)

    def plan_move(self, session: ChatLike, plan: TaskPlan | None, judgement: PlanJudgement, short: int) -> Move | None:
        """The human-like user's short move on a wrong *plan* (None: restate the goal instead).

        *short* counts the short moves since the goal was last said in full."""
        if self.human is None or plan is None or short >= SHORT_MOVES:
            return None
        if judgement.stage == "question":
            pending = _pending(session)
            question = pending.question if pending is not None else plan.question
            slot = pending.slot if pending is not None else ""
            options = list(pending.options) if pending is not None else []
            return self.human.answer(question, slot, options)
        outcome = judgement.outcome or _predicted(plan)
        return self.human.correction(outcome)

    def approve_plan(self, session: ChatLike, proposal: PlanProposal) -> None:
        """Approve the plan shown: in words where the session reads turns, else as the button does."""
        plan_id = getattr(session, "plan_id", None)
        if self.human is not None:
            proposal.kind = "approve"
        if self.human is not None and _reads_turns(session):
            move = self.human.approval()
            proposal.feedback, proposal.kind = move.text, move.kind
            session.feedback(move.text)
            if _approved(session) or getattr(session, "plan_id", None) != plan_id:
                return
            logger.info("approval in words %r was not read as one; approving", move.text)
        session.approve()

    def review_plans(
        self,
        session: ChatLike,
        instruction: str,
        judge: Callable[[TaskPlan | None, str], PlanJudgement],
        goal_text: str,
    ) -> PlanReview:
        """Give *instruction*, judge each plan the session shows, and give feedback until
        one is approved (then approve it in the session) or the rounds run out.

        *judge(plan, error)* is the verdict; *plan* is None when the planner failed and
        *error* is what the chat said."""
        review = PlanReview(approved=None)
        turns = session.instruction(instruction)
        short = restated = 0
        while True:
            plan = session.plan
            judgement = judge(plan, _robot_reply(turns) if plan is None else "")
            proposal = PlanProposal(plan, judgement)
            review.proposals.append(proposal)
            if judgement.ok:
                plan_id = getattr(session, "plan_id", None)
                self.approve_plan(session, proposal)
                if getattr(session, "plan_id", None) == plan_id:
                    review.approved = plan
                    return review
                if review.rounds >= self.max_rounds:
                    return review
                turns = []  # the words were read as something else: the new plan is judged
                continue
            if review.rounds >= self.max_rounds:
                return review
            move = self.plan_move(session, plan, judgement, short)
            said = {p.feedback for p in review.proposals}
            for _ in range(REDRAWS):  # not understood the first time: said in other words
                if move is None or move.text not in said:
                    break
                move = self.plan_move(session, plan, judgement, short)
            if move is None:
                # The human-like user says the goal again in its own words, as a person would
                # (not the check's findings); the restating user says what is wrong, then the goal.
                restatement = self.rephrase(goal_text, restated) if self.human is not None else ""
                move = Move("restate", restatement or self.plan_feedback(judgement, goal_text, restated))
                short, restated = 0, restated + 1
            else:
                short += 1
            proposal.feedback, proposal.kind = move.text, move.kind
            # Nothing to revise without a plan: the goal is said anew, as an instruction.
            turns = session.instruction(move.text) if plan is None else session.feedback(move.text)


def _pending(session: ChatLike) -> Any:
    """The robot's open question as the session holds it (None: none, or no such state)."""
    dialogue = getattr(getattr(session, "state", None), "dialogue", None)
    return getattr(dialogue, "pending", None)


def _reads_turns(session: ChatLike) -> bool:
    conversation = getattr(session, "conversation", None)
    return bool(conversation is not None and conversation.reads())


def _approved(session: ChatLike) -> bool:
    machine = getattr(session, "machine", None)
    state = getattr(getattr(machine, "state", None), "value", "")
    return str(state) == "plan_approved"


def _predicted(plan: TaskPlan) -> Outcome:
    """The plan's own prediction of the table after it (what the chat shows)."""
    after = plan.environment_after
    steps = list(plan.task_cohesion.task_sequence)
    held = after.held()
    handed = held.marker_id if held is not None and steps and steps[-1].startswith("hand_over") else None
    return Outcome(after, handed)


__all__ = [
    "MAX_FEEDBACK_ROUNDS",
    "ROUND_PENALTY",
    "SHORT_MOVES",
    "TABLE",
    "ChatLike",
    "EnvironmentReview",
    "FeedbackRound",
    "PlanJudgement",
    "PlanProposal",
    "PlanReview",
    "SimulatedUser",
    "environment_corrections",
    "environments_agree",
    "mention",
    "object_words",
    "review_score",
    "state_sentence",
]
