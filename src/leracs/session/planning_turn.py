"""The planning turn of a chat session: an instruction or plan feedback -> a checked, stored plan.

The planner is a plug-in behind :class:`~leracs.planning.registry.Planner`. Its plan is
checked on the reviewed environment, stored with what it was made for (its Intent, where
the planner gave one) and shown with its check; a planner that fails says so in the chat
and the session goes on.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from leracs.errors import LeracsError, UsageError
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import GoalPlanning
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session.components import CheckReport
from leracs.session.events import Role, Turn, TurnKind
from leracs.session.formatting import format_check, format_plan, join_text
from leracs.session.machine import Action, SessionStateError
from leracs.session.parts import SessionParts

log = logging.getLogger(__name__)

PROMPT_PLAN = "Provide feedback for the instructions, or press Enter to approve."
PROMPT_REPHRASE = "Rephrase the instruction as feedback, or give a new one."


@runtime_checkable
class RevisingPlanner(Protocol):
    """A planner that continues its conversation with the user's feedback (LLM planners)."""

    def revise(
        self, feedback: str, plan: TaskPlan | None, environment: Environment, markers: MarkerMap | None
    ) -> TaskPlan: ...


class NothingToApproveError(SessionStateError, UsageError):
    """Approve while the plan under review cannot be executed (none, a question, failed check)."""


class PlanningTurn(SessionParts):
    """Plans for a session: its instruction, the user's feedback on and approval of the
    plan under review, and storing the plans a recovery makes."""

    def instruction(self, instruction: str) -> list[Turn]:
        """Plan *instruction* on the approved environment (the machine allows it)."""
        state, transcript = self.state, self.transcript
        assert state.environment is not None
        turns = [transcript.say(Role.USER, TurnKind.INSTRUCTION, instruction)]
        state.instruction_text = instruction
        state.recoveries, state.goal, state.spots = 0, None, {}
        transcript.move(Action.INSTRUCTION)
        environment, markers, planner = state.environment, state.markers, self.components.planner
        turns += self.make(lambda: planner.plan(instruction, environment, markers))
        if state.plan is not None and state.plan.task_cohesion.task_sequence:
            self._title_from(instruction)
        return turns

    def _title_from(self, instruction: str) -> None:
        """The first instruction that was planned names the session (one line, <= 60 characters)."""
        store, session_id = self.transcript.store, self.transcript.session_id
        if not store.session(session_id).title.startswith("session "):
            return
        line = " ".join(instruction.split())
        store.update_session(session_id, title=line if len(line) <= 60 else line[:59].rstrip() + "…")

    def feedback(self, feedback: str) -> list[Turn]:
        """Plan again with the user's *feedback* on the plan under review."""
        state, transcript = self.state, self.transcript
        assert state.environment is not None
        turns = [transcript.say(Role.USER, TurnKind.FEEDBACK, feedback, {"on": "plan"})]
        planner = self.components.planner
        environment, markers, previous = state.environment, state.markers, state.plan
        transcript.move(Action.FEEDBACK)
        state.goal, state.spots = None, {}  # the feedback may change the goal: the revised plan carries it
        # A planner that revises goals needs the goal of the previous plan; a plan made for
        # none (stored before plans kept their goal) is planned again with the feedback joined on.
        revises = isinstance(planner, RevisingPlanner) and not (
            isinstance(planner, GoalPlanning) and previous is not None and previous.intent is None
        )
        if revises:
            assert isinstance(planner, RevisingPlanner)

            def make() -> TaskPlan:
                return planner.revise(feedback, previous, environment, markers)

        else:
            state.instruction_text = join_text(state.instruction_text, feedback)
            instruction = state.instruction_text

            def make() -> TaskPlan:
                return planner.plan(instruction, environment, markers)

        turns += self.make(make)
        return turns

    def approve(self, words: str = "") -> list[Turn]:
        """Approve the plan under review (*words*: how the user said so, e.g. "looks good")
        and save it (the machine allows it); refused with
        a one-line reason when there is no plan, it only asks, or it failed the check."""
        state, transcript = self.state, self.transcript
        self._require_executable_plan()
        assert state.plan_id is not None
        store, session_id = transcript.store, transcript.session_id
        turns = [transcript.say(Role.USER, TurnKind.APPROVAL, words, {"on": "plan", "plan_id": state.plan_id})]
        path = store.approve_plan(session_id, state.plan_id)
        state.dialogue.approved = True
        transcript.move(Action.APPROVE)
        data = {"plan_id": state.plan_id, "path": str(path.relative_to(store.root))}
        text = f"Plan approved and saved as {path}. Ready to execute."
        turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, text, data))
        return turns

    def _require_executable_plan(self) -> None:
        blocker = self.state.approval_blocker()
        if blocker:
            raise NothingToApproveError(blocker)

    def make(self, make: Callable[[], TaskPlan]) -> list[Turn]:
        """Run the planner (*make*), then check, store and show its plan."""
        state, transcript = self.state, self.transcript
        assert state.environment is not None
        turns: list[Turn] = []
        started = time.perf_counter()
        try:
            plan = make()
        except Exception as exc:  # a planner is a plug-in: its failure must not end the session
            state.plan, state.plan_id, state.check_report = None, None, None
            transcript.persist()
            why = str(exc) if isinstance(exc, LeracsError) else f"the planner failed ({type(exc).__name__}: {exc})"
            log.debug("planning failed: %s", why, exc_info=not isinstance(exc, LeracsError))
            turns.append(transcript.say(Role.ROBOT, TurnKind.ERROR, f"No plan: {why}"))
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, PROMPT_REPHRASE))
            return turns
        planning_s = time.perf_counter() - started
        report, stored = self.store(plan, planning_s)
        turns += stored
        ready = report.summary.ok and plan.task_cohesion.task_sequence
        turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, PROMPT_PLAN if ready else PROMPT_REPHRASE))
        return turns

    def store(
        self, plan: TaskPlan, planning_s: float, extra: dict[str, Any] | None = None
    ) -> tuple[CheckReport, list[Turn]]:
        """Check *plan* on the present environment, store it and show it (plan and check turns)."""
        state, transcript = self.state, self.transcript
        store, session_id = transcript.store, transcript.session_id
        assert state.environment is not None
        report = self.components.checker.check(plan, state.environment, state.markers)
        state.plan = plan
        intent = None if plan.intent is None else plan.intent.model_dump(mode="json")
        state.plan_id = store.add_plan(session_id, state.instruction_text, plan.to_thesis_dict(), intent)
        state.check_report = report
        state.dialogue.planned(plan, state.plan_id)
        store.add_check(session_id, state.plan_id, report.summary)
        transcript.persist()
        data = {
            "plan_id": state.plan_id,
            "plan": plan.to_thesis_dict(),
            "check": report.summary.model_dump(),
            "planning_s": round(planning_s, 4),
            **(extra or {}),
        }
        turns = [transcript.say(Role.ROBOT, TurnKind.PLAN, format_plan(plan), data)]
        if plan.asks_user:
            turns.append(transcript.say(Role.ROBOT, TurnKind.QUESTION, plan.question))
        if plan.task_cohesion.task_sequence:
            turns.append(transcript.say(Role.ROBOT, TurnKind.TEXT, format_check(report.summary)))
        return report, turns
