"""Judging a plan against a corpus line's expected goal (the language benchmark's test).

A line is right when the goal the planner read equals the expected one (ids compared as
sets, literals in any order), or when the plan made from it reaches the expected goal in
the symbolic model: the registry's dry run gives the final states, the push geometry
(:func:`leracs.planning.forward.predict_plan`, the forward model) the final marker positions. A line
that expects a question is right when the planner asks and plans nothing.
"""

from __future__ import annotations

import numpy as np

from leracs.planning import forward
from leracs.planning import goal as goals
from leracs.planning.plan import TaskPlan
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import DIRECTION_VECTORS
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment

#: How far (m) a pushed object may end from where it should, per axis (5 cm pushes).
PUSH_TOLERANCE_M = 0.03


def canonical(goal: goals.Goal) -> tuple[frozenset[str], frozenset[frozenset[str]]]:
    """A goal as comparable sets: its literals (ids sorted) and its separate groups."""
    literals = set()
    for literal in goal.literals:
        data = literal.model_dump()
        for slot in literal.slots():
            data[slot] = sorted(data[slot])
        literals.add(repr(sorted(data.items())))
    return frozenset(literals), frozenset(frozenset(g) for g in goal.separate)


def same_goal(a: goals.Goal, b: goals.Goal) -> bool:
    return bool(a.literals) and canonical(a) == canonical(b)


class Outcome:
    """The end of a plan in the symbolic model: final environment and marker positions."""

    def __init__(self, plan: TaskPlan, markers: MarkerMap) -> None:
        world = forward.predict_plan(plan, markers)
        steps = plan.task_cohesion.task_sequence
        self.environment: Environment = plan.environment_after
        self.start = markers
        self.end = world.markers
        self.handed = world.handed if steps and steps[-1].startswith("hand_over") else None

    def target_of(self, marker_id: str) -> str | None:
        entity = self.environment.by_marker(marker_id)
        state = self.environment.state_of(entity) if entity is not None else None
        if state is None or state.target is None:
            return None
        return state.target.marker_id if state.target.marker_id is not None else state.target.name

    def kind_of(self, marker_id: str) -> StateKind | None:
        entity = self.environment.by_marker(marker_id)
        state = self.environment.state_of(entity) if entity is not None else None
        return state.kind if state is not None else None

    def moved_m(self, marker_id: str) -> np.ndarray | None:
        if marker_id not in self.start or marker_id not in self.end:
            return None
        return np.asarray(self.end[marker_id].position_m[:2]) - np.asarray(self.start[marker_id].position_m[:2])


def _holds(literal: goals.GoalLiteral, out: Outcome) -> bool:
    if isinstance(literal, goals.HandOver):
        return out.handed in literal.object
    if isinstance(literal, goals.Hold):
        return out.handed is None and any(out.kind_of(m) is StateKind.INSIDE_HAND for m in literal.object)
    if isinstance(literal, goals.Inside):
        return any(out.target_of(m) in literal.container for m in literal.object)
    if isinstance(literal, goals.OnTop):
        return any(
            out.kind_of(m) is StateKind.ON_SOMETHING and out.target_of(m) in literal.support and out.target_of(m) != m
            for m in literal.object
        )
    if isinstance(literal, goals.OnTable):
        return any(out.target_of(m) == "table" for m in literal.object)
    if isinstance(literal, goals.DrawerOpen):
        return any(out.kind_of(m) is StateKind.OPEN for m in literal.holder)
    if isinstance(literal, goals.AtPositionOf):
        for m in literal.object:
            for t in literal.target:
                if m == t or m not in out.end or t not in out.start or out.target_of(m) != "table":
                    continue
                offset = np.asarray(out.end[m].position_m[:2]) - np.asarray(out.start[t].position_m[:2])
                if float(np.max(np.abs(offset))) <= PUSH_TOLERANCE_M:
                    return True
        return False
    if isinstance(literal, goals.Push):
        wanted = 0.05 * sum((DIRECTION_VECTORS[d] for d in literal.directions), np.zeros(2))
        moved = [out.moved_m(m) for m in literal.object]
        return any(v is not None and float(np.max(np.abs(v - wanted))) <= PUSH_TOLERANCE_M for v in moved)
    if isinstance(literal, goals.Beside | goals.PushToward):
        moved = [out.moved_m(m) for m in literal.object]
        return any(v is not None and float(np.linalg.norm(v)) > 0.02 for v in moved)
    return False  # pragma: no cover


def reaches(goal: goals.Goal, plan: TaskPlan, markers: MarkerMap) -> bool:
    """Whether *plan* (from the marker map *markers*) reaches every literal of *goal*."""
    if not plan.task_cohesion.task_sequence or not goal.literals:
        return False
    out = Outcome(plan, markers)
    if not all(_holds(literal, out) for literal in goal.literals):
        return False
    for group in goal.separate:
        boxes = [out.target_of(m) for m in group]
        if len(set(boxes)) < len(boxes):
            return False
    return True


def judge(expected: goals.Goal, produced: goals.Goal | None, plan: TaskPlan, markers: MarkerMap) -> bool:
    """Whether the planner's answer to a line is right (see the module docstring)."""
    asked = bool(plan.question.strip()) and not plan.task_cohesion.task_sequence
    if not expected.literals:
        return asked
    if asked:
        return False
    if produced is not None and same_goal(expected, produced):
        return True
    return reaches(expected, plan, markers)


def scene_of(setting: str, seed: int = 0) -> tuple[Environment, MarkerMap]:
    """The ground-truth Environment and marker map of a setting's layout: everything on
    the table, fuse holders closed, the bus bars on their rail."""
    from leracs.scene.entities import Entity, State
    from leracs.scene.environment import table_environment
    from leracs.scene.settings import make_layout

    layout = make_layout(setting, seed)
    states: dict[Entity, State] = {}
    rail = next((s.entity for s in layout.objects if s.name == "fuse_rail"), None)
    for spec in layout.objects:
        if spec.name == "fuse_holder":
            states[spec.entity] = State(kind=StateKind.CLOSED)
        elif spec.name == "bus_bars" and rail is not None:
            states[spec.entity] = State.on(rail)
    env = table_environment([spec.entity for spec in layout.objects], states)
    return env, forward.markers_from_layout(layout)
