"""Closed-loop recovery: what a session does when the world disagrees with the plan.

:class:`RecoveryPolicy` is the typed switch a session receives through
:attr:`leracs.session.components.Components.recovery` (the chat's default: recover, and
ask the user to approve the new plan; experiments set ``auto_approve=True``).

The rest is what a session uses on a mismatch: :func:`failure_mismatch` and
:func:`placement_mismatch` say what disagreed, :func:`plan_again` plans from the new
look toward the same goal (:mod:`leracs.session.replan`) or says why the goal is out of
reach, and the ``*_text`` functions word it for the chat.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError
from leracs.planning.goal import Goal
from leracs.planning.plan import TaskPlan
from leracs.robot.base import Workspace
from leracs.robot.checks import markers_used
from leracs.robot.executor import RECOVERABLE_REASONS, ExecutionResult, StepStatus
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.robot.registry import PrimitiveRegistry
from leracs.scene.entities import State
from leracs.scene.environment import Environment
from leracs.session import replan

if TYPE_CHECKING:
    from leracs.session.components import Observation, Planner

log = logging.getLogger(__name__)


class RecoveryPolicy(BaseModel):
    """How a session reacts to a checked step whose effect did not happen.

    enabled: look again and plan again toward the same goal (False: stop at the mismatch,
    the open-loop behaviour). auto_approve: run the new plan without asking the user (the
    experiments); False makes the chat show the new plan for approval. max_recoveries:
    the most re-plans in one execution (bounded: never a loop)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    enabled: bool = True
    auto_approve: bool = False
    max_recoveries: int = Field(default=2, ge=0, le=10)


# ---- what disagreed --------------------------------------------------------------------
@dataclass(frozen=True)
class Mismatch:
    """Something the world did not do as the plan said.

    kind: the failed step's reason (``grasp_failed``, ``dropped``, ``moved``,
    ``push_missed``, ...) or ``placement`` (the look after the run disagrees about an
    object the plan moved); marker_ids: the markers concerned."""

    kind: str
    text: str
    marker_ids: tuple[str, ...] = ()

    def data(self) -> dict[str, Any]:
        return {"kind": self.kind, "text": self.text, "markers": list(self.marker_ids)}


def failure_mismatch(result: ExecutionResult, registry: PrimitiveRegistry = REGISTRY) -> Mismatch | None:
    """The failed step of *result* as a Mismatch, when looking again may fix it."""
    failure = result.failure
    if failure is None or failure.status is not StepStatus.FAILED or failure.reason not in RECOVERABLE_REASONS:
        return None
    markers = sorted(markers_used([failure.call], registry))
    if failure.reason == "moved":
        markers = sorted(set(markers) | set(re.findall(r'marker "([^"]+)" moved', failure.message)))
    text = f"step {failure.index + 1} {failure.call} failed ({failure.reason}): {failure.message}"
    return Mismatch(failure.reason, text, tuple(markers))


def placement_mismatch(
    steps_done: Sequence[str], predicted: Environment, observed: Environment, registry: PrimitiveRegistry = REGISTRY
) -> Mismatch | None:
    """The look after a run does not confirm where the plan put the objects it moved."""
    moved: set[str] = set()
    for step in steps_done:
        try:
            call = registry.parse(step)
        except LeracsError:
            continue
        if call.name in ("pick", "push") and call.args and isinstance(call.args[0], str):
            moved.add(call.args[0])
    names = {str(e): key for key in moved if (e := predicted.by_marker(key)) is not None}
    differences = [d for d in predicted.differences(observed) if any(d.startswith(n) for n in names)]
    if not differences:
        return None
    concerned = sorted({key for name, key in names.items() if any(d.startswith(name) for d in differences)})
    text = "the look after the execution does not confirm the plan: " + "; ".join(differences)
    return Mismatch("placement", text, tuple(concerned))


# ---- what the hand feels -------------------------------------------------------------------
def with_held(observation: Observation, held: str | None, known: Environment | None, markers: MarkerMap) -> Observation:
    """*observation* with the object the hand holds, which no camera may see (between the
    fingers, held out to the user): the gripper still closes on it, so it is in the hand.

    *held* is the marker id the executor holds (checked against the gripper width after
    every step), *known* an environment that names its entity (the plan's prediction),
    *markers* the executor's stored markers."""
    if held is None or known is None or (entity := known.by_marker(held)) is None:
        return observation
    environment = observation.environment
    seen = environment.by_marker(held)
    entity = seen if seen is not None else entity
    objects = list(environment.objects) if seen is not None else [*environment.objects, entity]
    states = {k: v for k, v in environment.object_states.items() if k != str(entity)}
    states[str(entity)] = State.held()
    environment = environment.model_copy(update={"objects": objects, "object_states": states})
    found = dict(observation.markers)
    if held not in found and held in markers:
        found[held] = markers[held]
    seen_ids = None if observation.seen is None else sorted({*observation.seen, held}, key=str)
    return replace(observation, environment=environment, markers=found, seen=seen_ids)


# ---- planning again --------------------------------------------------------------------
#: Kinds of mismatch after which a marker that no look can find is taken to be gone: the
#: hand found nothing where it was stored, or lost it on the way.
_GONE_AFTER = frozenset({"grasp_failed", "dropped", "unknown_marker", "moved", "placement"})


def gone_markers(mismatch: Mismatch, observation: Observation) -> set[str]:
    """Markers of *mismatch* that the new look did not see anywhere (taken away)."""
    if mismatch.kind not in _GONE_AFTER or observation.seen is None:
        return set()
    seen = set(observation.seen)
    return {key for key in mismatch.marker_ids if key not in seen}


@dataclass
class Replanned:
    """A new plan toward the same goal, or why there is none (``reason``)."""

    plan: TaskPlan | None
    environment: Environment
    markers: MarkerMap
    reason: str = ""
    gone: set[str] = field(default_factory=set)


def out_of_reach(mismatch: Mismatch, markers: MarkerMap, workspace: Workspace | None) -> list[str]:
    """Markers of *mismatch* that the new look sees where the hand cannot go (outside the
    workspace's x/y range: someone put the object down out of the arm's reach)."""
    if workspace is None:
        return []
    out = []
    for key in sorted(mismatch.marker_ids):
        info = markers.get(key)
        if info is not None and not workspace.contains_xy(info.position_m):
            x, y = info.position_m[:2]
            out.append(f'marker "{key}" is out of the arm\'s reach at ({x:.2f}, {y:.2f}) m')
    return out


def plan_again(
    planner: Planner,
    goal: Goal | None,
    instruction: str,
    observation: Observation,
    mismatch: Mismatch,
    workspace: Workspace | None = None,
    spots: dict[str, tuple[float, float]] | None = None,
) -> Replanned:
    """Plan from *observation* toward *goal* (or *instruction* with a note, without a goal)."""
    gone = gone_markers(mismatch, observation)
    environment = replan.without_markers(observation.environment, gone)
    markers = {k: v for k, v in observation.markers.items() if k not in gone}
    gone_text = ", ".join(f'marker "{key}"' for key in sorted(gone))
    far = out_of_reach(mismatch, markers, workspace)
    if far:
        return Replanned(None, environment, markers, f"the goal can no longer be reached: {'; '.join(far)}", gone)
    if goal is not None:
        problems = replan.unreachable(goal, environment)
        if problems:
            why = "; ".join(problems)
            if gone:
                why = f"{gone_text} is no longer on the table ({why})"
            return Replanned(None, environment, markers, f"the goal can no longer be reached: {why}", gone)
    try:
        if goal is not None:
            plan = replan.plan_goal(planner, goal, environment, markers, spots)
        else:
            plan = planner.plan(replan.note_for(instruction, mismatch.text), environment, markers)
    except Exception as exc:  # a planner is a plug-in: its failure ends the recovery, not the session
        log.warning("re-planning failed: %s", exc)
        return Replanned(None, environment, markers, f"planning again failed ({type(exc).__name__}: {exc})", gone)
    if plan.asks_user or not plan.task_cohesion.task_sequence:
        question = plan.question.strip() or "the planner returned no steps"
        head = f"{gone_text} is no longer on the table; " if gone else ""
        return Replanned(None, environment, markers, f"the goal can no longer be reached: {head}{question}", gone)
    return Replanned(plan, environment, markers, "", gone)


# ---- the chat lines ----------------------------------------------------------------------
def noticed_text(mismatch: Mismatch, number: int, policy: RecoveryPolicy) -> str:
    return (
        f"Something is not as planned: {mismatch.text}. I stop and look at the table again "
        f"(recovery {number} of at most {policy.max_recoveries})."
    )


def new_plan_text(policy: RecoveryPolicy) -> str:
    if policy.auto_approve:
        return "This is the new plan toward the same goal; I go on with it on my own."
    return "This is the new plan toward the same goal. Provide feedback, or press Enter to approve and execute it."


def exhausted_text(mismatch: Mismatch, policy: RecoveryPolicy) -> str:
    return (
        f"I stop here: {mismatch.text}, and I already planned again {policy.max_recoveries} "
        f"time{'s' if policy.max_recoveries != 1 else ''} (the most allowed). "
        "Take a new snapshot or give a new instruction."
    )


def unreachable_text(reason: str) -> str:
    return f"I stop here: {reason}. Take a new snapshot or give a new instruction."
