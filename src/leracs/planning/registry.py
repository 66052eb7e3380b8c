"""Planners by name: ``--planner symbolic|openai|llamacpp|goal``.

A :class:`Planner` turns an instruction and the Environment (plus the robot's marker map)
into a :class:`~leracs.planning.plan.TaskPlan`. When it cannot, it returns a plan with a
``question`` for the user (the thesis's convention), with no steps or with the steps that
failed. Callers check every plan with :func:`leracs.planning.check.check_plan` before it
is executed.

Built-in planners are registered as ``"module:function"`` and imported on first use, so
naming one never imports another's dependencies (``openai``, ``llama_cpp``, a classical
planner). The function takes :class:`PlannerOptions` and returns the planner.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from leracs.errors import UsageError
from leracs.planning.chat.registry import ChatOptions
from leracs.planning.plan import TaskPlan
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment


@runtime_checkable
class Planner(Protocol):
    """Instruction + environment (+ marker map) -> TaskPlan."""

    name: str

    def plan(self, instruction: str, environment: Environment, markers: MarkerMap | None = None) -> TaskPlan:
        """A plan for *instruction*, or a plan whose ``question`` asks the user to rephrase."""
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


class PlannerRegistry:
    """Planner factories by name, in registration order."""

    def __init__(self) -> None:
        self._factories: dict[str, PlannerFactory | str] = {}

    def register(self, name: str, factory: PlannerFactory | str) -> None:
        """Add *factory* (a callable, or its ``"module:function"`` path) as *name*."""
        if name in self._factories:
            raise UsageError(f"planner {name!r} is registered twice")
        self._factories[name] = factory

    def names(self) -> list[str]:
        return list(self._factories)

    def __contains__(self, name: object) -> bool:
        return name in self._factories

    def create(self, name: str, options: PlannerOptions | None = None) -> Planner:
        """The planner registered as *name*, made with *options*."""
        factory = self._factories.get(name)
        if factory is None:
            raise UsageError(f"unknown planner {name!r}; choose one of: {', '.join(self._factories)}")
        if isinstance(factory, str):
            module_name, _, attribute = factory.partition(":")
            factory = getattr(importlib.import_module(module_name), attribute)
            self._factories[name] = factory
        return factory(options or PlannerOptions())


#: The registered planners; ``symbolic`` (the offline planner) is every command's default.
PLANNERS = PlannerRegistry()
PLANNERS.register("symbolic", "leracs.planning.offline.planner:symbolic_planner")
PLANNERS.register("openai", "leracs.planning.decomposer:openai_planner")
PLANNERS.register("llamacpp", "leracs.planning.decomposer:llamacpp_planner")
PLANNERS.register("goal", "leracs.planning.goal.planner:goal_planner")


def planner_names() -> list[str]:
    return PLANNERS.names()


def make_planner(name: str, options: PlannerOptions | None = None) -> Planner:
    return PLANNERS.create(name, options)
