"""What a persona sees and says: the views of each turn and the :class:`PersonaAgent` protocol.

The driver (:mod:`leracs.experiments.personas.driver`) shows a persona the same things a
person at the chat sees — the environment the robot made of the table, the plan with its
check, the robot's answers — and takes back what a person can do: approve, give
feedback, or give a (new) instruction. Each view also carries what a person standing at
the table knows without being told: the true environment (``truth``) and, for a plan,
whether it would reach the scenario's goal (``verdict``). A chat-model persona reads only
the text; an offline profile persona uses the rest to act like its category.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, Protocol

from leracs.experiments.human_feedback import FeedbackKind, Outcome
from leracs.experiments.personas.acceptance import AcceptanceRatings, Phase
from leracs.experiments.personas.models import Persona
from leracs.experiments.scenarios import Verdict
from leracs.planning.plan import TaskPlan
from leracs.scene.environment import Environment

Action = Literal["approve", "feedback", "instruction"]


@dataclass(frozen=True)
class TrialBrief:
    """One scenario as the persona is given it: the goal to reach, not the words to use."""

    setting: str
    scenario: int
    goal_instruction: str
    task_type: str | None = None
    seed: int = 0


@dataclass(frozen=True)
class EnvironmentView:
    """The environment under review.

    text: the environment as the chat shows it (thesis JSON); reply: the robot's answer to
    the previous feedback ("" the first time); table_text: what is on the table, in words.
    """

    text: str
    environment: Environment
    truth: Environment | None
    table_text: str
    reply: str = ""
    round: int = 0
    rounds_left: int = 4


@dataclass(frozen=True)
class InstructionView:
    """The moment the robot asks for the task (the environment was approved)."""

    brief: TrialBrief
    environment: Environment
    environment_text: str
    truth: Environment | None
    table_text: str
    prompt: str


@dataclass(frozen=True)
class PlanView:
    """The robot's answer to an instruction or feedback.

    text: what the chat shows (the plan, its check, a question or an error); approvable:
    the plan has steps and passes the check (approving anything else is refused);
    verdict: whether the plan would reach the goal (None when there is no plan to run).
    What a person at the table also knows: goal (the scenario's goal predicate), truth
    (the table as it is) and outcome (where the plan leaves the objects, in the table's
    names; None when there is no plan to run).
    """

    text: str
    plan: TaskPlan | None
    approvable: bool
    question: str
    error: str
    verdict: Verdict | None
    instruction: str
    environment: Environment
    round: int = 0
    rounds_left: int = 4
    goal: Any = None
    truth: Environment | None = None
    outcome: Outcome | None = None


@dataclass(frozen=True)
class Reply:
    """What the persona does: approve, give feedback (text) or give a new instruction (text).

    ``kind`` is the kind of move, where the persona knows it: the classification of
    :mod:`leracs.experiments.human_feedback` (answer, destination, ..., restate), as the
    validation experiment's simulated user records it; None for words it does not classify."""

    action: Action
    text: str = ""
    kind: FeedbackKind | None = None

    @classmethod
    def approve(cls) -> Reply:
        return cls("approve")

    @classmethod
    def feedback(cls, text: str, kind: FeedbackKind | None = None) -> Reply:
        return cls("feedback", text, kind)

    @classmethod
    def instruction(cls, text: str, kind: FeedbackKind | None = None) -> Reply:
        return cls("instruction", text, kind)


@dataclass(frozen=True)
class Experience:
    """How the scenario went, as the persona lived it (for the ratings afterwards)."""

    environment_ok: bool
    task_ok: bool
    environment_rounds: int
    task_rounds: int
    outcome_text: str = ""

    @property
    def rounds(self) -> int:
        return self.environment_rounds + self.task_rounds


class PersonaAgent(Protocol):
    """A simulated user: a chat model in the persona's role, or an offline profile."""

    persona: Persona

    @property
    def kind(self) -> str:
        """``profile`` or ``chat:<model name>``: which kind of persona speaks."""
        ...

    def begin(self, brief: TrialBrief) -> None:
        """Start the conversation of one scenario."""
        ...

    def rate(self, phase: Phase, experience: Experience | None = None) -> AcceptanceRatings:
        """Fill in the van der Laan scale before (no experience yet) or after the scenario."""
        ...

    def review_environment(self, view: EnvironmentView) -> Reply:
        """Approve the environment or give feedback on it."""
        ...

    def write_instruction(self, view: InstructionView) -> str:
        """The instruction for the scenario's goal, in the persona's own words."""
        ...

    def review_plan(self, view: PlanView) -> Reply:
        """Approve the plan, give feedback on it, or give a new instruction."""
        ...
