"""The goal planner (``--planner goal``): a chat model fills a Goal, the symbolic planner plans it.

This is the LLM+P pattern (Liu et al., 2023): the model brings its understanding of
language, the plans stay correct by construction. Any
:class:`~leracs.planning.chat.base.ChatModel` works (an OpenAI-compatible server or
llama.cpp in process). One instruction goes like this:

1. The model gets the task, few-shot examples from the corpus dev split, the environment
   and the instruction (:mod:`.prompting`), and replies with a Goal, constrained by the
   environment's reply schema where the backend takes one.
2. The reply is read and checked (:func:`~leracs.planning.symbolic.goal_problems`); a goal
   that does not validate, names absent objects or cannot be reached goes back to the model
   with the reason, for at most ``max_repairs`` repair rounds.
3. A goal with a question sends the model's question to the user; otherwise the symbolic
   planner plans it (:meth:`~leracs.planning.symbolic.SymbolicPlanner.plan_goal`).
4. When no round gives a usable goal (or the model fails: timeout, server down) the
   grammar parser (the ``symbolic`` planner) plans the instruction instead.

:data:`DEFAULT_ORDER` says whether the model runs first (``model_first``) or only when the
grammar parser asks a question (``grammar_first``); it was chosen by measurement, see
:data:`DEFAULT_ORDER` and ``bench/llm_goals.py``.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

from leracs.errors import LeracsError, UsageError
from leracs.planning.chat.base import ChatError, ChatMessage, ChatModel, ReplyFormat
from leracs.planning.chat.registry import make_chat_model
from leracs.planning.goal import Goal, GoalError, Spots, goal_problems, parse_goal
from leracs.planning.llm import goal_prompting as prompting
from leracs.planning.llm.goal_prompting import GoalExample
from leracs.planning.plan import TaskPlan
from leracs.planning.symbolic import SymbolicPlanner
from leracs.registry import UnknownNameError
from leracs.robot.markers import MarkerMap
from leracs.scene import jsonish
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.planning.registry import PlannerOptions

logger = logging.getLogger(__name__)

GoalOrder = Literal["model_first", "grammar_first"]
ORDERS: tuple[GoalOrder, ...] = ("model_first", "grammar_first")
#: Which side runs first. Chosen on the corpus dev split (661 lines; `bench/llm_goals.py
#: --split dev`, whose few-shot examples are never worded as the line they serve): the
#: grammar parser is right on 0.994 of the lines and asks a question on 0.054, of which
#: 0.006 are wrong. Grammar-first puts at risk only the 0.048 it answers right with a
#: question (refusals, real ambiguity) and can gain up to 0.006; model-first puts the
#: 0.994 at risk, so it pays only for a model more accurate than the grammar itself. The
#: test split (0.924 right, 0.098 asked, 0.067 asked and wrong) gives the same order.
DEFAULT_ORDER: GoalOrder = "grammar_first"
#: Repair rounds after a goal that cannot be used (so at most 1 + this many model calls).
DEFAULT_REPAIRS = 2


@dataclass
class GoalTrace:
    """What the last instruction went through: where the goal came from and why.

    ``source`` is ``"model"`` (the model's goal was planned, or its question asked),
    ``"grammar"`` (the grammar parser's plan) or ``"none"`` (nothing planned yet).
    """

    source: str = "none"
    goal: Goal | None = None
    model_calls: int = 0
    problems: list[str] = field(default_factory=list)
    error: str = ""


@dataclass(frozen=True)
class _ModelAnswer:
    goal: Goal | None
    plan: TaskPlan | None


class GoalPlanner:
    """The goal planner: a chat model fills the Goal, the symbolic planner plans it.

    ``symbolic`` is the grammar parser and planner (made when not given); ``examples`` the
    few-shot pool (the corpus dev split when None). Its plans carry their goal, whichever
    side filled it, so :meth:`revise` reads feedback as a change of that goal.
    """

    def __init__(
        self,
        model: ChatModel,
        *,
        symbolic: SymbolicPlanner | None = None,
        examples: Sequence[GoalExample] | None = None,
        example_count: int = prompting.EXAMPLE_COUNT,
        max_repairs: int = DEFAULT_REPAIRS,
        order: GoalOrder = DEFAULT_ORDER,
        structured: bool = True,
    ) -> None:
        if max_repairs < 0 or example_count < 0:
            raise UsageError("repairs and the example count must be 0 or more")
        if order not in ORDERS:
            raise UnknownNameError("goal order", order, list(ORDERS))
        self.model = model
        self.name = f"goal:{model.name}"
        self.symbolic = symbolic or SymbolicPlanner()
        self._examples = examples
        self.example_count = example_count
        self.max_repairs = max_repairs
        self.order = order
        self.structured = structured
        self.trace = GoalTrace()

    @property
    def examples(self) -> Sequence[GoalExample]:
        if self._examples is None:
            self._examples = prompting.corpus_examples()
        return self._examples

    # ---- the Planner protocol -----------------------------------------------------------
    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        """A verified plan for *instruction*, or a plan whose question asks the user."""
        if not instruction.strip():
            raise UsageError("the instruction is empty; say what the robot should do")
        self.trace = GoalTrace()
        if self.order == "grammar_first":
            grammar_plan = self._grammar(instruction, environment, markers)
            if not grammar_plan.question.strip():
                return grammar_plan
            answer = self._ask_model(instruction, environment, markers)
            if answer.plan is not None:
                return answer.plan
            self.trace.source = "grammar"
            return grammar_plan
        answer = self._ask_model(instruction, environment, markers)
        if answer.plan is not None:
            return answer.plan
        return self._grammar(instruction, environment, markers)

    def revise(
        self, feedback: str, plan: TaskPlan | None, environment: Environment, markers: MarkerMap | None = None
    ) -> TaskPlan:
        """The plan changed by *feedback*: the symbolic planner revises the goal *plan* was made for."""
        revised = self.symbolic.revise(feedback, plan, environment, markers)
        self.trace = GoalTrace(source="grammar", goal=revised.goal)
        return revised

    def plan_goal(
        self, goal: Goal, environment: Environment, markers: MarkerMap | None = None, spots: Spots | None = None
    ) -> TaskPlan:
        """A plan for *goal* (a re-plan toward the goal of an earlier plan), by the symbolic planner."""
        return self.symbolic.plan_goal(goal, environment, markers, spots)

    def warm_up(self) -> None:
        self.symbolic.warm_up()

    # ---- the two sides -----------------------------------------------------------------
    def _grammar(self, instruction: str, environment: Environment, markers: MarkerMap | None) -> TaskPlan:
        plan = self.symbolic.plan(instruction, environment, markers)
        self.trace.source = "grammar"
        self.trace.goal = plan.goal
        return plan

    def _ask_model(self, instruction: str, environment: Environment, markers: MarkerMap | None) -> _ModelAnswer:
        """The model's goal and its plan, after repairs; (None, None) when none is usable."""
        examples = prompting.pick_examples(instruction, environment, self.examples, self.example_count)
        conversation = prompting.messages(instruction, environment, examples, markers)
        schema = prompting.reply_schema(environment)
        reply_format = ReplyFormat.json_object("goal", schema) if self.structured else ReplyFormat.json_object("goal")
        for round_number in range(self.max_repairs + 1):
            try:
                reply = self.model.complete(conversation, reply_format=reply_format)
            except ChatError as exc:
                logger.warning("%s failed, the grammar parser plans instead: %s", self.model.name, exc)
                self.trace.error = str(exc)
                return _ModelAnswer(None, None)
            self.trace.model_calls += 1
            goal, problem = self._read(reply.text, environment)
            plan = None
            if goal is not None and problem is None:
                plan, problem = self._plan(goal, instruction, environment, markers)
            if problem is None and goal is not None and plan is not None:
                self.trace.source = "model"
                self.trace.goal = goal
                return _ModelAnswer(goal, plan)
            assert problem is not None
            self.trace.problems.append(problem)
            logger.info("goal round %d of %s refused: %s", round_number + 1, self.model.name, problem)
            conversation = [
                *conversation,
                ChatMessage.assistant(reply.text),
                ChatMessage.user(prompting.repair_text(problem)),
            ]
        return _ModelAnswer(None, None)

    @staticmethod
    def _read(text: str, environment: Environment) -> tuple[Goal | None, str | None]:
        """The goal in a reply, or why there is none usable."""
        try:
            data = jsonish.loads(text)
        except LeracsError as exc:
            return None, f"the reply is not a JSON object ({exc})"
        if not isinstance(data, dict):
            return None, "the reply must be one JSON object with literals, separate and question"
        try:
            goal = parse_goal(data)
        except GoalError as exc:
            return None, str(exc)
        if goal.question.strip():
            return goal, None
        if not goal.literals:
            return goal, "the goal has no literals and no question"
        problems = goal_problems(goal, environment)
        return goal, ("; ".join(problems) if problems else None)

    def _plan(
        self, goal: Goal, instruction: str, environment: Environment, markers: MarkerMap | None
    ) -> tuple[TaskPlan | None, str | None]:
        """The symbolic plan of a checked goal; the model's question goes to the user as is."""
        if not goal.summary:
            goal = goal.model_copy(update={"summary": " ".join(instruction.split())})
        plan = self.symbolic.plan_goal(goal, environment, markers)
        if goal.question.strip() or not plan.question.strip() or plan.task_cohesion.task_sequence:
            return plan, None
        return None, f"the planner cannot reach it: {plan.question.strip()}"


def goal_planner(options: PlannerOptions) -> GoalPlanner:
    """Registry factory for ``--planner goal``.

    The backend follows the model: a ``.gguf`` file (``--model`` or LERACS_MODEL) with no
    ``--base-url`` runs in process through llama.cpp, anything else is a model name on an
    OpenAI-compatible server (OPENAI_BASE_URL, or api.openai.com).
    """
    chat = options.chat
    model = chat.model or os.environ.get("LERACS_MODEL") or ""
    base_url = chat.base_url or os.environ.get("OPENAI_BASE_URL")
    backend = "llamacpp" if model.lower().endswith(".gguf") and not base_url else "openai"
    return GoalPlanner(make_chat_model(backend, chat), max_repairs=options.max_repairs)
