"""Run a task sequence on the symbolic state only: preconditions and effects, no motion."""

from __future__ import annotations

from dataclasses import dataclass, field

from leracs.robot.calls import Call
from leracs.robot.registry import PrimitiveRegistry
from leracs.robot.symbolic import SymbolicState
from leracs.scene.environment import Environment


@dataclass(frozen=True)
class StepIssue:
    """A precondition a step violates (1-based step index)."""

    step: int
    call: str
    message: str

    def __str__(self) -> str:
        return f"step {self.step} {self.call}: {self.message}"


@dataclass
class DryRun:
    issues: list[StepIssue] = field(default_factory=list)
    final: SymbolicState | None = None

    @property
    def ok(self) -> bool:
        return not self.issues

    @property
    def environment_after(self) -> Environment | None:
        return None if self.final is None else self.final.environment_now()


def dry_run(calls: list[Call], environment: Environment, registry: PrimitiveRegistry) -> DryRun:
    """Check every call's preconditions in order and apply its effects; a step whose
    preconditions fail changes nothing, and checking goes on so later issues are found."""
    state = SymbolicState.start(environment)
    result = DryRun()
    for index, call in enumerate(calls, start=1):
        primitive = registry.get(call.name)
        messages = primitive.preconditions(state, call)
        result.issues.extend(StepIssue(index, str(call), message) for message in messages)
        if not messages:
            primitive.effects(state, call)
        state.previous = "grasp_close" if call.name == "grasp" and call.args == ("close",) else call.name
    result.final = state
    return result
