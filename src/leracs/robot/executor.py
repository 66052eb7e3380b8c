"""Run a task sequence on a Robot, step by step, with an event per step.

The executor stops at the first failed step and reports why (unknown marker, unreachable
pose, grasp failed, object dropped, collision, outside the workspace); it never lets an
exception trace escape for a failure it knows. It can be cancelled between steps.

After every step whose effect the sensors can check it checks it (:mod:`leracs.robot.checks`,
switched by :class:`EffectChecks`): a held object is still between the fingers after each
motion, a push moved its marker where intended, and, where asked, a look (``all_update()``)
finds the markers the rest of the plan uses where the plan assumed them. A failed check is
a failed step with a reason in :data:`RECOVERABLE_REASONS`, so a session can look again and
plan again (:mod:`leracs.session.recovery`).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from leracs.errors import LeracsError
from leracs.robot import hand_memory
from leracs.robot.base import RobotError
from leracs.robot.calls import Call
from leracs.robot.checks import EffectChecks, check_effect, markers_used
from leracs.robot.context import ExecutionContext
from leracs.robot.markers import MarkerError
from leracs.robot.primitives import REGISTRY
from leracs.robot.registry import PrimitiveRegistry

#: Failure reasons that mean the world disagrees with the plan: looking again and planning
#: again may fix them (a cancelled run, an invalid step or a dead controller are not).
RECOVERABLE_REASONS = frozenset(
    {
        "grasp_failed",
        "dropped",
        "moved",
        "push_missed",
        "collision",
        "unknown_marker",
        "hand_empty",
        "hand_full",
        "unreachable",
    }
)


class StepStatus(StrEnum):
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"
    CANCELLED = "cancelled"


@dataclass(frozen=True)
class StepEvent:
    """Progress of one step (index is 0-based, total the number of steps)."""

    index: int
    total: int
    call: str
    status: StepStatus
    duration_s: float = 0.0
    reason: str = ""
    message: str = ""


@dataclass
class ExecutionResult:
    events: list[StepEvent] = field(default_factory=list)
    completed: int = 0
    total: int = 0

    @property
    def ok(self) -> bool:
        return self.completed == self.total

    @property
    def failure(self) -> StepEvent | None:
        return next((e for e in self.events if e.status in (StepStatus.FAILED, StepStatus.CANCELLED)), None)


class Executor:
    """Runs calls on an ExecutionContext; ``cancel()`` stops before the next step."""

    def __init__(
        self,
        context: ExecutionContext,
        registry: PrimitiveRegistry = REGISTRY,
        checks: EffectChecks | None = None,
    ) -> None:
        self.context = context
        self.registry = registry
        self.checks = checks if checks is not None else EffectChecks()
        self._cancel = threading.Event()
        hand_memory.restore(context)  # still in the hand from the run before

    def cancel(self) -> None:
        self._cancel.set()

    def run(self, steps: Sequence[Call | str], on_event: Callable[[StepEvent], None] | None = None) -> ExecutionResult:
        emit = on_event or (lambda event: None)
        self._cancel.clear()
        result = ExecutionResult(total=len(steps))

        def record(event: StepEvent) -> None:
            result.events.append(event)
            emit(event)

        for index, step in enumerate(steps):
            label = step if isinstance(step, str) else str(step)
            rest = steps[index + 1 :]
            if self._cancel.is_set():
                record(
                    StepEvent(
                        index,
                        len(steps),
                        label,
                        StepStatus.CANCELLED,
                        reason="cancelled",
                        message="cancelled by the user",
                    )
                )
                break
            record(StepEvent(index, len(steps), label, StepStatus.RUNNING))
            start = time.perf_counter()
            try:
                call: Call = self.registry.parse(step) if isinstance(step, str) else step
                before = dict(self.context.markers)
                self.context.robot.surroundings = self.context.surroundings()
                self.registry.get(call.name).run(self.context, call)
                self._check_still_held()
                check_effect(self.context, call, before, self.checks, lambda: markers_used(rest, self.registry))  # noqa: B023
            except LeracsError as exc:
                record(
                    StepEvent(
                        index,
                        len(steps),
                        label,
                        StepStatus.FAILED,
                        time.perf_counter() - start,
                        _reason(exc),
                        str(exc),
                    )
                )
                break
            finally:
                hand_memory.keep(self.context)
            record(StepEvent(index, len(steps), label, StepStatus.DONE, time.perf_counter() - start))
            result.completed += 1
        return result

    def _check_still_held(self) -> None:
        ctx = self.context
        if ctx.held is not None and not ctx.robot.gripper_state().is_grasped:
            dropped = ctx.held
            ctx.held = None
            raise RobotError(f'object "{dropped}" was dropped on the way', reason="dropped")


def _reason(exc: LeracsError) -> str:
    if isinstance(exc, RobotError):
        return exc.reason
    if isinstance(exc, MarkerError):
        return "unknown_marker"
    return "invalid_step"
