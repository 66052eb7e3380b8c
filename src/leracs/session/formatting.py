"""How a chat session words things: plans, check results, step events, snapshots."""

from __future__ import annotations

import re
import time

from leracs.planning.plan import TaskPlan
from leracs.robot.executor import StepEvent, StepStatus
from leracs.session.components import Observation
from leracs.session.events import CheckSummary, StepEventModel


def format_plan(plan: TaskPlan) -> str:
    """The plan as the chat shows it: numbered calls with their step instructions."""
    summary = plan.instruction_summary.strip()
    lines = [f"Plan: {summary}" if summary else "Plan:"]
    width = max((len(c) for c in plan.task_cohesion.task_sequence), default=0)
    for i, (call, words) in enumerate(plan.steps, start=1):
        lines.append(f"{i:>2}. {call.ljust(width)}  {words}")
    if not plan.task_cohesion.task_sequence:
        lines.append("(no steps)")
    return "\n".join(lines)


def format_check(summary: CheckSummary) -> str:
    if not summary.ok:
        return "The plan fails the check: " + "; ".join(summary.issues)
    text = "The plan passes the check."
    if summary.differences:
        text += " The planner's environment_after differs from the checked prediction: " + "; ".join(
            summary.differences
        )
    return text


def step_model(run: int, event: StepEvent) -> StepEventModel:
    status = event.status.value if isinstance(event.status, StepStatus) else str(event.status)
    return StepEventModel.model_validate(
        {
            "run": run,
            "index": event.index,
            "total": event.total,
            "call": event.call,
            "status": status,
            "duration_s": round(float(event.duration_s), 4),
            "reason": event.reason,
            "message": event.message,
            "at": time.time(),
        }
    )


def marker_text(observation: Observation) -> str:
    known = sorted(observation.markers, key=marker_order)
    if observation.seen is None:
        return "markers " + (", ".join(known) or "none")
    seen = sorted(observation.seen, key=marker_order)
    text = "markers seen " + (", ".join(seen) or "none")
    hidden = [k for k in known if k not in seen]
    if hidden:
        text += "; remembered (covered or out of view): " + ", ".join(hidden)
    return text


def marker_order(key: str) -> tuple[int, str]:
    return (int(key), key) if key.isdigit() else (10**9, key)


def join_text(instruction: str, feedback: str) -> str:
    head = instruction.rstrip()
    if head and not re.search(r"[.!?]$", head):
        head += "."
    return f"{head} {feedback}".strip()
