"""Planners by name: ``--planner symbolic|openai|llamacpp|goal`` (see :func:`planner_names`).

A :class:`Planner` turns an instruction and the Environment (plus the robot's marker map)
into a :class:`~leracs.planning.plan.TaskPlan`. When it cannot, it returns a plan with a
``question`` for the user (the thesis's convention), with no steps or with the steps that
failed. Callers check every plan with :func:`leracs.planning.check.check_plan` before it
is executed.

Built-in planners are registered in the generic :class:`~leracs.registry.Registry` as
``"module:function"`` and imported on first use, so naming one never imports another's
dependencies (``openai``, ``llama_cpp``, a classical planner). The function takes
:class:`PlannerOptions` and returns the planner.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from leracs.planning.chat.registry import ChatOptions
from leracs.planning.goal import Goal, Spots
from leracs.planning.plan import TaskPlan
from leracs.registry import Registry
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment


@runtime_checkable
class Planner(Protocol):
    """Instruction + environment (+ marker map) -> TaskPlan."""

    name: str

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        """A plan for *instruction*, or a plan whose ``question`` asks the user to rephrase."""
        ...


@runtime_checkable
class GoalPlanning(Protocol):
    """A planner that plans from goals: its plans carry their :class:`~leracs.planning.goal.Intent`
    (``TaskPlan.intent``), and it plans a given Goal again (a re-plan toward the same goal).

    Planners that write whole plans (the LLM decomposer) give plans with no intent and
    do not plan goals; a session then re-plans from the instruction."""

    def plan_goal(
        self, goal: Goal, environment: Environment, markers: MarkerMap | None = None, spots: Spots | None = None
    ) -> TaskPlan:
        """A plan for *goal*; *spots* pin where push targets stood (x, y in m) when it was first planned."""
        ...


@dataclass(frozen=True)
class PlannerOptions:
    """Options a planner may read; the LLM planners use ``chat`` and ``max_repairs``.

    The chat options left None fall back to the environment (OPENAI_BASE_URL,
    OPENAI_API_KEY, LERACS_MODEL) when the planner is made.
    """

    chat: ChatOptions = field(default_factory=ChatOptions)
    max_repairs: int = 2


PlannerFactory = Callable[[PlannerOptions], Planner]

#: The registered planners; ``symbolic`` (the offline planner) is every command's default.
PLANNERS: Registry[Planner] = Registry("planner", config=PlannerOptions)
PLANNERS.register("symbolic", "leracs.planning.symbolic.planner:symbolic_planner")
PLANNERS.register("openai", "leracs.planning.llm.decomposer:openai_planner")
PLANNERS.register("llamacpp", "leracs.planning.llm.decomposer:llamacpp_planner")
PLANNERS.register("goal", "leracs.planning.llm.goal_planner:goal_planner")


def planner_names() -> list[str]:
    return PLANNERS.names()


def make_planner(name: str, options: PlannerOptions | None = None) -> Planner:
    return PLANNERS.create(name, options or PlannerOptions())
