"""Planning again toward the same goal, through the planning contract.

A plan from a planner that plans goals carries its Goal (``TaskPlan.intent``); a re-plan
keeps that Goal (not the words) and plans it on what is observed now, through the
planner's ``plan_goal`` (:class:`leracs.planning.registry.GoalPlanning`). A planner that
writes whole plans (an LLM) gets the original instruction again with a note of what changed.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

from leracs.planning.goal import AtPositionOf, Goal, PushToward, goal_problems
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import GoalPlanning
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.session.components import Planner

log = logging.getLogger(__name__)


def goal_to_keep(planner: Planner, plan: TaskPlan) -> Goal | None:
    """The Goal a re-plan of *plan* keeps: the one it was made for, where *planner* plans
    goals (None for a planner that writes whole plans, or a plan made for no goal)."""
    return plan.goal if isinstance(planner, GoalPlanning) else None


def plan_goal(
    planner: Planner,
    goal: Goal,
    environment: Environment,
    markers: MarkerMap | None,
    spots: dict[str, tuple[float, float]] | None = None,
) -> TaskPlan:
    """Plan *goal* on *environment* through *planner* (a :class:`GoalPlanning` planner),
    with the push targets' *spots* pinned where they stood at first."""
    if not isinstance(planner, GoalPlanning):
        raise TypeError(f"the planner {getattr(planner, 'name', planner)!r} does not plan goals")
    return planner.plan_goal(goal, environment, markers, spots or None)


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
    return Environment(
        assets=list(environment.assets),
        asset_states=dict(environment.asset_states),
        objects=[o for o in environment.objects if str(o) not in gone],
        object_states={
            key: state
            for key, state in environment.object_states.items()
            if key not in gone and (state.target is None or str(state.target) not in gone)
        },
    )
