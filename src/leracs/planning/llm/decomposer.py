"""Task decomposition: Environment + instruction -> a checked TaskPlan, through a chat model.

The decomposer holds one incremental conversation (:mod:`leracs.planning.conversation`):
five set-up turns, then the query with the environment and the instruction. Every reply
is parsed (:func:`leracs.planning.plan.parse_task_plan`) and checked
(:func:`leracs.planning.check.check_plan`); a reply that cannot be read or fails the check
goes back to the model with the reason, for at most ``max_repairs`` automatic repairs.
The user's feedback continues the same conversation, at most ``max_feedback_rounds``
times per instruction (4 in the thesis). A plan is only handed out as ``checked_plan``,
whose ``environment_after`` is the checker's prediction.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Unpack

from leracs.errors import LeracsError, UsageError
from leracs.planning import prompts
from leracs.planning.chat.base import ChatModel, ChatReply
from leracs.planning.chat.registry import make_chat_model
from leracs.planning.check import CheckResult, PlanCheckError, check_plan
from leracs.planning.conversation import MAX_REPAIRS, TurnKind
from leracs.planning.dialogue import DialogueOptions, RepairingDialogue, RoundOutcome, repairs_text
from leracs.planning.plan import TaskCohesion, TaskPlan, parse_task_plan, task_plan_json_schema
from leracs.robot.primitives import REGISTRY
from leracs.robot.registry import PrimitiveRegistry
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.planning.registry import PlannerOptions

#: Question texts that models write when they mean "no question".
_NO_QUESTION = frozenset({"", "none", "no", "n/a", "na", "null", "-", "no question"})


@dataclass(frozen=True, kw_only=True)
class PlanOutcome(RoundOutcome):
    """What one decomposition (or feedback) round produced.

    ``plan`` and ``check`` belong to the model's last reply (None when it could not be
    read); ``question`` is what to ask the user when there is no usable plan.
    """

    plan: TaskPlan | None
    check: CheckResult | None

    @property
    def ok(self) -> bool:
        return self.plan is not None and self.check is not None and self.check.ok and not self.question

    @property
    def checked_plan(self) -> TaskPlan:
        """The plan with the checker's predicted environment_after; raises when not ok."""
        if self.plan is None or self.check is None:
            raise PlanCheckError(self.question or "no plan was made")
        if self.question:
            raise PlanCheckError(f"the model asks a question instead: {self.question}")
        return self.check.checked_plan(self.plan)


def asks_user(plan: TaskPlan) -> bool:
    """True when the plan's question is a real question (not "", "none", ...)."""
    return plan.question.strip().strip(".").lower() not in _NO_QUESTION


class Decomposer(RepairingDialogue[tuple[TaskPlan, CheckResult]]):
    """Turns instructions into checked plans with a chat model."""

    subject, first = "plan", "give an instruction first"
    per, start_again = "instruction", "give the instruction again, rephrased"

    def __init__(
        self, model: ChatModel, *, registry: PrimitiveRegistry = REGISTRY, **options: Unpack[DialogueOptions]
    ) -> None:
        self.registry = registry
        super().__init__(model, **options)
        self.environment: Environment | None = None
        self.markers: frozenset[str] | None = None

    def _setup(self) -> list[str]:
        return prompts.decomposer_setup(self.registry)

    def _system(self) -> str:
        return prompts.decomposer_system()

    def _schema(self) -> tuple[str, dict[str, Any]]:
        return "task_plan", task_plan_json_schema()

    def decompose(
        self, instruction: str, environment: Environment, markers: Iterable[str] | None = None
    ) -> PlanOutcome:
        """Plan *instruction* in *environment*; *markers* are the ids the robot can address."""
        if not instruction.strip():
            raise UsageError("the instruction is empty; say what the robot should do")
        self.environment = environment
        self.markers = None if markers is None else frozenset(str(m) for m in markers)
        self.feedback_rounds = 0
        return self._round(prompts.decomposer_query(environment, instruction), TurnKind.QUERY)

    def feedback(self, text: str) -> PlanOutcome:
        """Revise the last plan with the user's feedback (same conversation)."""
        self._count_feedback(text)
        return self._round(prompts.decomposer_feedback(text), TurnKind.FEEDBACK)

    # ---- one round ------------------------------------------------------------------
    def _started(self) -> bool:
        return self.environment is not None

    def _repair_prompt(self, problem: str) -> str:
        return prompts.decomposer_repair(problem)

    def _round(self, text: str, kind: TurnKind) -> PlanOutcome:
        exchange = self._exchange(text, kind)
        plan, check = exchange.value if exchange.value is not None else (None, None)
        question = ""
        if plan is not None and asks_user(plan):
            question = plan.question.strip()
        elif not exchange.accepted:
            last = exchange.problems[-1] if exchange.problems else "no reply"
            question = (
                f"No plan passed the check after {repairs_text(exchange.repairs)}: {_one_line(last)}. "
                "Please rephrase the instruction or give feedback."
            )
        return PlanOutcome(plan=plan, check=check, question=question, **self._report(exchange))

    def _evaluate(self, reply: ChatReply) -> tuple[tuple[TaskPlan, CheckResult] | None, str | None]:
        assert self.environment is not None
        try:
            plan = parse_task_plan(reply.text)
        except LeracsError as exc:
            return None, f"it is not a readable plan dictionary: {exc}"
        check = check_plan(plan, self.environment, self.registry, self.markers)
        if asks_user(plan) or check.ok:
            return (plan, check), None
        return (plan, check), check.problem_text()


def _one_line(text: str) -> str:
    return "; ".join(line.strip("- ").strip() for line in text.splitlines() if line.strip())


class LLMPlanner:
    """The :class:`~leracs.planning.registry.Planner` of the LLM path.

    :meth:`plan` starts a new conversation per instruction; :meth:`revise` continues it
    with the user's feedback (the session's RevisingPlanner). ``last_outcome`` keeps the
    last round (the model's plan, its check, the problems of rejected replies).
    """

    def __init__(
        self, model: ChatModel, *, registry: PrimitiveRegistry = REGISTRY, max_repairs: int = MAX_REPAIRS
    ) -> None:
        self.model = model
        self.name = model.name
        self.registry = registry
        self.max_repairs = max_repairs
        self.decomposer: Decomposer | None = None
        self.last_outcome: PlanOutcome | None = None

    def plan(self, instruction: str, environment: Environment, markers: Mapping[str, object] | None = None) -> TaskPlan:
        self.decomposer = Decomposer(self.model, registry=self.registry, max_repairs=self.max_repairs)
        ids = None if markers is None else list(markers)
        return self._result(self.decomposer.decompose(instruction, environment, ids), instruction, environment)

    def revise(
        self,
        feedback: str,
        plan: TaskPlan | None,
        environment: Environment,
        markers: Mapping[str, object] | None = None,
    ) -> TaskPlan:
        """The plan revised with *feedback*, in the same conversation as the last plan."""
        decomposer = self.decomposer
        if decomposer is None or decomposer.environment != environment:
            summary = plan.instruction_summary if plan is not None else ""
            return self.plan(f"{summary}\n{feedback}".strip(), environment, markers)
        return self._result(decomposer.feedback(feedback), feedback, environment)

    def _result(self, outcome: PlanOutcome, instruction: str, environment: Environment) -> TaskPlan:
        self.last_outcome = outcome
        if outcome.ok:
            return outcome.checked_plan
        if outcome.plan is not None:
            return outcome.plan.model_copy(update={"question": outcome.question})
        return question_plan(instruction, environment, outcome.question)


def question_plan(instruction: str, environment: Environment, question: str) -> TaskPlan:
    """A plan with no steps that asks the user *question* (when no plan could be made)."""
    return TaskPlan(
        task_cohesion=TaskCohesion(task_sequence=[], step_instructions=[], object_name=[]),
        environment_before=environment,
        environment_after=environment,
        instruction_summary=instruction.strip(),
        question=question or "No plan could be made. Please rephrase the instruction.",
    )


def openai_planner(options: PlannerOptions) -> LLMPlanner:
    """Registry factory for ``--planner openai``."""
    return LLMPlanner(make_chat_model("openai", options.chat), max_repairs=options.max_repairs)


def llamacpp_planner(options: PlannerOptions) -> LLMPlanner:
    """Registry factory for ``--planner llamacpp``."""
    return LLMPlanner(make_chat_model("llamacpp", options.chat), max_repairs=options.max_repairs)
