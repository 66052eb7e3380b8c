"""What the simulated user knows and how it judges a plan: only what a person sees.

The person at the table sees where the objects stand (the simulator's true state at the
snapshot: the Environment and the marker centres) and the plan as the chat shows it:
its steps and the environment it predicts afterwards. :func:`judge_plan` runs the plan
in the symbolic model (the primitive registry's preconditions and effects, no physics)
from the *true* environment, moves the markers the way the steps say
(:func:`leracs.planning.forward.predict`, for positional goals such as "in
place of"), and approves the plan when

1. that run reaches the scenario's goal, and
2. the plan's own ``environment_after`` agrees with it.

Nothing is simulated physically: whether the plan works on the table is what the
execution (TSE) finds out, once. :class:`GoalCheck` judges the goal on the world after
the execution.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from leracs.errors import LeracsError
from leracs.experiments.conditions import task_environment
from leracs.experiments.human_feedback import Outcome
from leracs.experiments.simulated_user import PlanJudgement, environments_agree, state_sentence

if TYPE_CHECKING:
    from leracs.experiments.scenarios import WorldOutcome
    from leracs.planning.plan import TaskPlan
    from leracs.robot.markers import MarkerMap
    from leracs.scene.environment import Environment
    from leracs.sim.world import World

#: How close (m) the TCP must be to the hand-over pose for a held object to count as handed over.
HAND_OVER_TOLERANCE_M = 0.05


def world_outcome(world: World, initial_positions_m: dict[str, tuple[float, float, float]]) -> WorldOutcome:
    """The scenario predicates' view of *world*: its ground-truth environment (task objects),
    the marker centres now and at the start (m, base frame), and what is held out at the
    hand-over pose."""
    from leracs.experiments.scenarios import WorldOutcome, positions_of
    from leracs.robot.context import MotionConfig
    from leracs.robot.markers import GroundTruthMarkers

    world.forward()
    environment = task_environment(world.ground_truth_environment())
    held = environment.held()
    handed = None
    if held is not None:
        tcp_m, _ = world.tcp_pose()
        gap_m = float(np.linalg.norm(tcp_m - np.asarray(MotionConfig().hand_over, float)))
        handed = held.marker_id if gap_m <= HAND_OVER_TOLERANCE_M else None
    return WorldOutcome(
        environment=environment,
        positions_m=positions_of(GroundTruthMarkers(world).markers()),
        initial_positions_m=initial_positions_m,
        handed=handed,
    )


class TableView:
    """What the person sees of the table at the snapshot: the true environment and markers."""

    def __init__(self, world: World) -> None:
        from leracs.experiments.scenarios import positions_of
        from leracs.robot.markers import GroundTruthMarkers

        world.forward()
        self.environment: Environment = task_environment(world.ground_truth_environment())
        self.markers: MarkerMap = GroundTruthMarkers(world).markers()
        self.positions_m = positions_of(self.markers)


class GoalCheck:
    """A scenario predicate judged on a world, against the marker positions at the trial's start."""

    def __init__(self, predicate: Any, start: TableView) -> None:
        self._predicate = predicate
        self._initial = start.positions_m

    def __call__(self, world: World) -> tuple[bool, str]:
        verdict = self._predicate.check(world_outcome(world, self._initial))
        return bool(verdict.ok), str(verdict.reason)


def _moved_sentences(before: Environment, after: Environment) -> list[str]:
    """Where the objects the plan moves end up, in the user's words."""
    out = []
    for obj in after.objects:
        state = after.object_states.get(str(obj))
        if state is not None and str(state) != str(before.object_states.get(str(obj))):
            out.append(state_sentence(obj, state))
    return out


def judge_plan(plan: TaskPlan | None, table: TableView, predicate: Any, error: str = "") -> PlanJudgement:
    """The user's verdict on *plan* (None: the planner gave none, *error* says why)."""
    from leracs.experiments.scenarios import WorldOutcome, positions_of
    from leracs.planning.forward import predict
    from leracs.robot.dryrun import dry_run
    from leracs.robot.primitives import REGISTRY

    if plan is None:
        return PlanJudgement("planner", (error,) if error else ())
    steps = list(plan.task_cohesion.task_sequence)
    if not steps:
        question = plan.question.strip()
        return PlanJudgement("question", (question,) if question else ("the plan has no steps",))
    try:
        calls = REGISTRY.parse_all(steps)
    except LeracsError as exc:
        return PlanJudgement("check", (str(exc).splitlines()[0],))
    run = dry_run(calls, table.environment, REGISTRY)
    if not run.ok or run.environment_after is None:
        return PlanJudgement("symbolic", tuple(str(issue) for issue in run.issues[:3]))
    after = run.environment_after
    held = table.environment.held()
    predicted = predict(calls, table.markers, held.marker_id if held is not None else None)
    handed = predicted.handed if calls[-1].name == "hand_over" else None
    outcome = WorldOutcome(
        environment=after,
        positions_m=positions_of(predicted.markers),
        initial_positions_m=table.positions_m,
        handed=handed,
    )
    verdict = predicate.check(outcome)
    ran = Outcome(after, handed)
    if not verdict.ok:
        where = _moved_sentences(table.environment, after)
        details = (str(verdict.reason), *(["after it " + "; ".join(where)] if where else []))
        return PlanJudgement("goal", details, ran)
    if not environments_agree(plan.environment_after, after):
        differences = after.differences(plan.environment_after)
        details = tuple(differences[:3]) or ("its environment_after is not what the steps do",)
        return PlanJudgement("prediction", details, ran)
    return PlanJudgement("approved", outcome=ran)
