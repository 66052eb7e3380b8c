"""One chat session: the loop of thesis Fig. 3 / Fig. 17 over the state machine, persisted.

Every user action (snapshot, feedback, approve, instruction, execute) is checked against
the :class:`~leracs.session.machine.Machine`, done, written to the store, and returned as
the list of turns it added; listeners (the web app's WebSocket) hear each turn and step
event after it is stored. Rig work (frames, motion) goes through the components' RigHost.

:class:`ChatSession` holds the lock, checks the user's text and the machine, and hands
each action to one collaborator; they share the session's
:class:`~leracs.session.state.SessionState` (with the
:class:`~leracs.session.state.DialogueState` of the conversation):

- :class:`~leracs.session.transcript.Transcript`: turns stored and heard, state moves;
- :class:`~leracs.session.images.Snapshots`: each look's images and environment;
- :class:`~leracs.session.environment_review.EnvironmentReview`: feedback on and approval
  of the environment;
- :class:`~leracs.session.planning_turn.PlanningTurn`: instruction and plan feedback -> a
  checked, stored plan, and its approval;
- :class:`~leracs.session.execution.Execution`: closed-loop runs with their video
  :class:`~leracs.session.recording.Recording`, and the
  :class:`~leracs.session.recoverer.Recoverer` that plans again after a mismatch.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path

from leracs.errors import UsageError
from leracs.planning.goal import Goal, Intent
from leracs.planning.plan import TaskPlan, plan_from_dict
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session.components import CheckReport, Components
from leracs.session.dialogue import Conversation
from leracs.session.environment_review import (
    PROMPT_ENVIRONMENT,
    PROMPT_INSTRUCTION,
    EnvironmentReview,
    LocatingInterpreter,
    RevisingInterpreter,
)
from leracs.session.events import CheckSummary, Outcome, Role, SessionDetail, StepEventModel, Turn, TurnKind
from leracs.session.execution import PROMPT_NEXT, Execution
from leracs.session.formatting import format_check, format_plan, step_model
from leracs.session.images import Snapshots
from leracs.session.machine import Action, Machine, State
from leracs.session.marker_json import markers_from_json, markers_to_json, save_png
from leracs.session.planning_turn import PROMPT_PLAN, NothingToApproveError, PlanningTurn, RevisingPlanner
from leracs.session.recovery import RecoveryPolicy
from leracs.session.state import DialogueState, InState, SessionState
from leracs.session.store import SessionRecord, Store
from leracs.session.transcript import Listener, Transcript

#: Longest instruction or feedback accepted (characters); longer text is refused.
MAX_TEXT_CHARS = 2000

#: Re-exported: other modules read these helpers from here.
__all__ = [
    "MAX_TEXT_CHARS",
    "PROMPT_ENVIRONMENT",
    "PROMPT_INSTRUCTION",
    "PROMPT_NEXT",
    "PROMPT_PLAN",
    "ChatSession",
    "Listener",
    "LocatingInterpreter",
    "NothingToApproveError",
    "RevisingInterpreter",
    "RevisingPlanner",
    "format_check",
    "format_plan",
    "markers_from_json",
    "markers_to_json",
    "save_png",
    "step_model",
]


class SessionInputError(UsageError):
    """Text the session cannot take (empty, too long)."""


class ChatSession:
    """A conversation with the robot; create it through :class:`~leracs.session.service.SessionService`."""

    # The session's data lives in its SessionState; these are its fields, as attributes.
    machine = InState[Machine]()
    #: What to do when a checked step fails (default: the components' policy).
    recovery = InState[RecoveryPolicy]()
    environment = InState[Environment | None]()
    markers = InState[MarkerMap]()
    environment_id = InState[int | None]()
    instruction_text = InState[str]()
    plan = InState[TaskPlan | None]()
    plan_id = InState[int | None]()
    check_report = InState[CheckReport | None]()
    snapshots = InState[int]()
    runs = InState[int]()
    outcome = InState[Outcome | None]()
    recoveries = InState[int]()
    goal = InState[Goal | None]()
    spots = InState[dict[str, tuple[float, float]]]()
    dialogue = InState[DialogueState]()

    def __init__(
        self,
        session_id: str,
        store: Store,
        components: Components,
        machine: Machine | None = None,
        recovery: RecoveryPolicy | None = None,
    ) -> None:
        self.id = session_id
        self.store = store
        self.components = components
        self.state = SessionState(
            machine=machine or Machine(), recovery=recovery if recovery is not None else components.recovery
        )
        self._lock = threading.RLock()
        self.transcript = Transcript(session_id, store, self.state)
        self.looks = Snapshots(self.transcript, self.state, components)
        self.review = EnvironmentReview(self.transcript, self.state, components)
        self.planning = PlanningTurn(self.transcript, self.state, components)
        self.execution = Execution(self.transcript, self.state, components, self.planning, self.looks, self._lock)
        self.conversation = Conversation(self.transcript, self.state, components, self.planning)

    @property
    def listeners(self) -> list[Listener]:
        return self.transcript.listeners

    @property
    def folder(self) -> Path:
        return self.looks.folder

    def allowed(self) -> list[str]:
        return self.transcript.allowed()

    def _say(self, role: Role, kind: TurnKind, text: str) -> Turn:
        return self.transcript.say(role, kind, text)

    @staticmethod
    def _text(text: str, what: str) -> str:
        if not isinstance(text, str):
            raise SessionInputError(f"{what} must be text")
        cleaned = text.strip()
        if len(cleaned) > MAX_TEXT_CHARS:
            raise SessionInputError(f"{what} is {len(cleaned)} characters long; at most {MAX_TEXT_CHARS} are allowed")
        return cleaned

    # ---- snapshot --------------------------------------------------------------------
    def snapshot(self) -> list[Turn]:
        """Look at the table, interpret it and show the environment for review."""
        with self._lock:
            self.machine.check(Action.SNAPSHOT)
            host = self.components.host
            host.ensure_idle()
            observation = host.call(
                lambda: self.components.interpreter.observe(self.components.rig.frame(), self.components.rig)
            )
            turns = self.looks.record(observation, "observed")
            self.transcript.move(Action.SNAPSHOT)
            turns.append(self.looks.show(observation))
            turns.append(self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_ENVIRONMENT))
            return turns

    def detect(self) -> list[Turn]:
        """Run detection: draw a box, label and mask per object of the current environment."""
        with self._lock:
            return self.looks.detect()

    # ---- feedback and approval -------------------------------------------------------
    def feedback(self, text: str) -> list[Turn]:
        """Feedback on the environment or on the plan, depending on what is under review."""
        with self._lock:
            feedback = self._text(text, "feedback")
            if self.machine.state is State.PLAN_REVIEW and self.conversation.reads():
                return self.conversation.turn(feedback)
            if not feedback:
                return self.approve()
            self.machine.check(Action.FEEDBACK)
            if self.machine.state is State.ENVIRONMENT_REVIEW:
                return self.review.feedback(feedback)
            return self.planning.feedback(feedback)

    def approve(self, *, because: str = "") -> list[Turn]:
        """Approve the environment or the plan under review (an empty line in the chat);
        *because* replaces the prompt that follows an approved environment."""
        with self._lock:
            self.machine.check(Action.APPROVE)
            if self.machine.state is State.ENVIRONMENT_REVIEW:
                return self.review.approve(because=because)
            return self.planning.approve()

    def approval_blocker(self) -> str:
        """Why the plan under review cannot be approved ('' when it can)."""
        return self.state.approval_blocker()

    # ---- instruction and planning ----------------------------------------------------
    def instruction(self, text: str) -> list[Turn]:
        """Plan *text* on the approved environment and show the plan for review."""
        with self._lock:
            instruction = self._text(text, "the instruction")
            if not instruction:
                raise SessionInputError("the instruction is empty; say what the robot should do")
            self.machine.check(Action.INSTRUCTION)
            if self.conversation.reads():
                return self.conversation.turn(instruction, review=False)
            return self.planning.instruction(instruction)

    # ---- execution -------------------------------------------------------------------
    def start_execution(self) -> list[Turn]:
        """Take the robot and enter ``executing``; then call :meth:`run_execution`."""
        return self.execution.start()

    def run_execution(self, on_step: Callable[[StepEventModel], None] | None = None) -> Outcome:
        """Execute the approved plan closed-loop (blocks until done; runs on the rig's thread)."""
        outcome = self.execution.run(on_step)
        self.conversation.save()  # what the run moved is what a follow-up refers to
        return outcome

    def execute(self, on_step: Callable[[StepEventModel], None] | None = None) -> Outcome:
        """start_execution() and run_execution() on the rig's thread, waiting for the outcome."""
        self.start_execution()
        return self.components.host.call(lambda: self.run_execution(on_step))

    def cancel(self) -> bool:
        """Stop the running execution before its next step; False when none runs."""
        return self.execution.cancel()

    # ---- closing, reading back -------------------------------------------------------
    def close(self) -> list[Turn]:
        with self._lock:
            self.machine.check(Action.CLOSE)
            self.transcript.move(Action.CLOSE)
            return [self._say(Role.SYSTEM, TurnKind.TEXT, "Session closed.")]

    def note(self, text: str) -> Turn:
        """A system line in the chat (e.g. the session was resumed)."""
        with self._lock:
            return self._say(Role.SYSTEM, TurnKind.TEXT, text)

    def detail(self) -> SessionDetail:
        """What a client needs to show or resume this session."""
        record = self.store.load(self.id)
        latest = {img.kind: img.path for img in record.images}
        summary = record.row.summary()
        return SessionDetail(
            summary=summary,
            allowed=self.allowed(),
            turns=record.turns,
            environment=None if self.environment is None else self.environment.to_thesis_dict(),
            plan=None if self.plan is None else self.plan.to_thesis_dict(),
            plan_id=self.plan_id,
            check=None if self.check_report is None else self.check_report.summary,
            images=latest,
            steps=record.events,
            outcome=self.outcome,
            executing=self.machine.state is State.EXECUTING or self.components.host.executing_session == self.id,
        )

    @classmethod
    def restore(cls, record: SessionRecord, store: Store, components: Components) -> ChatSession:
        """Rebuild a session from the store (after a restart of the process)."""
        row = record.row
        state = State(row.state)
        machine = Machine(state, row.environment_rounds, row.plan_rounds)
        session = cls(row.id, store, components, machine)
        session.snapshots, session.runs = row.snapshots, row.runs
        session.environment_id, session.plan_id = row.environment_id, row.plan_id
        if record.environment is not None:
            session.environment = Environment.model_validate(record.environment)
            session.markers = markers_from_json(record.markers or {})
        if record.plan is not None:
            plan = plan_from_dict(record.plan.body)
            intent = record.plan.intent
            session.plan = plan.with_intent(None if intent is None else Intent.model_validate(intent))
            session.instruction_text = record.plan.instruction
            summary = record.plan.check or CheckSummary(ok=False, issues=["the plan was never checked"])
            predicted = Environment.model_validate(summary.predicted) if summary.predicted else None
            session.check_report = CheckReport(summary, predicted)
            session.dialogue.planned(session.plan, record.plan.id)
            session.dialogue.approved = record.plan.approved_no is not None
            session.conversation.load()
        outcomes = [t for t in record.turns if t.kind is TurnKind.OUTCOME]
        if outcomes:
            session.outcome = Outcome.model_validate(outcomes[-1].data)
        if state is State.EXECUTING:
            # The process died during an execution: what the arm did is unknown.
            session.machine = Machine(State.NEW)
            session.transcript.persist()
            session.note("The execution was interrupted when the server stopped; take a new snapshot to see the table.")
        return session
