"""Planning again toward the same goal, through the planners' public functions.

The symbolic planner plans instruction -> Goal -> plan and remembers the goal of each plan
it made; a re-plan keeps that Goal (not the words) and plans it on what is observed now
(:func:`leracs.planning.symbolic.plan_from_goal`). A planner without goals (an LLM) gets
the original instruction again with a note of what changed.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from leracs.planning.goal import AtPositionOf, PushToward
from leracs.planning.plan import TaskPlan
from leracs.planning.symbolic import Goal, PlanHints, goal_problems, plan_from_goal
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.session.components import Planner

log = logging.getLogger(__name__)


@runtime_checkable
class GoalPlanner(Protocol):
    """A planner that plans a Goal directly (the symbolic planner's ``plan_goal``)."""

    def plan_goal(
        self, goal: Goal, environment: Environment, markers: MarkerMap | None = None, hints: PlanHints | None = None
    ) -> TaskPlan: ...


def goal_of(planner: Planner, plan: TaskPlan) -> Goal | None:
    """The Goal *planner* made *plan* for, where it remembers one (None otherwise)."""
    memory: Any = getattr(planner, "memory", None)
    recall = getattr(memory, "recall", None)
    if not callable(recall):
        return None
    remembered = recall(plan)
    goal = getattr(remembered, "goal", None)
    return goal if isinstance(goal, Goal) else None


def plan_goal(
    planner: Planner,
    goal: Goal,
    environment: Environment,
    markers: MarkerMap | None,
    spots: dict[str, tuple[float, float]] | None = None,
) -> TaskPlan:
    """Plan *goal* on *environment* (through the planner where it plans goals, so it
    remembers), with the push targets' *spots* pinned where they stood at first."""
    hints = PlanHints(spots=dict(spots)) if spots else None
    if isinstance(planner, GoalPlanner):
        return planner.plan_goal(goal, environment, markers, hints)
    return plan_from_goal(goal, environment, markers, hints)


def target_spots(goal: Goal | None, markers: MarkerMap) -> dict[str, tuple[float, float]]:
    """Where the targets of *goal*'s positional literals ("to where X stood") stand in
    *markers* (x, y in m): the spots a re-plan keeps when someone has moved a target since."""
    if goal is None:
        return {}
    out: dict[str, tuple[float, float]] = {}
    for literal in goal.literals:
        if isinstance(literal, AtPositionOf | PushToward):
            for key in literal.target:
                if key in markers:
                    x, y = markers[key].position_m[:2]
                    out[key] = (float(x), float(y))
    return out


def unreachable(goal: Goal, environment: Environment) -> list[str]:
    """Why *goal* cannot be reached on *environment* (objects gone, wrong kinds); empty if it can."""
    return goal_problems(goal, environment)


def note_for(instruction: str, what_happened: str) -> str:
    """The instruction again for a planner without goals, with what changed."""
    head = instruction.strip()
    if head and head[-1] not in ".!?":
        head += "."
    return (
        f"{head} (Note: during the execution {what_happened.rstrip('.')}; I looked at the table again: plan from the "
        "environment as it is now, toward the same result, without repeating what is already done.)"
    )


def without_markers(environment: Environment, marker_ids: set[str]) -> Environment:
    """*environment* without the objects of *marker_ids* (objects that are gone from the table)."""
    if not marker_ids:
        return environment
    gone = {str(o) for o in environment.objects if o.marker_id in marker_ids}
    data = environment.to_thesis_dict()
    data["objects"] = [o for o in data["objects"] if o not in gone]
    data["object_states"] = {
        k: v for k, v in data["object_states"].items() if k not in gone and not any(g in str(v) for g in gone)
    }
    return Environment.model_validate(data)
