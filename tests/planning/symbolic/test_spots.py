"""Pinned spots: a push goal planned again after someone moved its target keeps the spot
where the target stood when the goal was first planned."""

from __future__ import annotations

import dataclasses

import numpy as np

from leracs.planning.corpus.judge import scene_of
from leracs.planning.forward import predict
from leracs.planning.goal import AtPositionOf
from leracs.planning.symbolic import Goal, PlanHints, plan_from_goal
from leracs.robot.primitives import REGISTRY


def _end_xy(plan, markers, key: str) -> np.ndarray:  # type: ignore[no-untyped-def]
    calls = REGISTRY.parse_all(list(plan.task_cohesion.task_sequence))
    return predict(calls, markers, None).markers[key].position_m[:2]


def test_a_moved_target_keeps_its_first_spot_when_pinned() -> None:
    env, markers = scene_of("simple", 0)
    goal = Goal(literals=[AtPositionOf(object=["3"], target=["4"])])
    first_xy = markers["4"].position_m[:2].copy()
    moved = dict(markers)
    shifted = markers["4"].position_m + np.array([0.0, 0.10, 0.0])  # someone slid the blue cube 10 cm
    moved["4"] = dataclasses.replace(markers["4"], position_m=shifted)

    unpinned = plan_from_goal(goal, env, moved)
    pinned = plan_from_goal(goal, env, moved, PlanHints(spots={"4": (float(first_xy[0]), float(first_xy[1]))}))
    assert unpinned.task_cohesion.task_sequence and pinned.task_cohesion.task_sequence
    # Without the pin the red cube goes where the blue one stands now; with it, where it stood.
    assert np.max(np.abs(_end_xy(unpinned, moved, "3") - shifted[:2])) <= 0.025 + 1e-6
    assert np.max(np.abs(_end_xy(pinned, moved, "3") - first_xy)) <= 0.025 + 1e-6
