"""One chat session: the loop of thesis Fig. 3 / Fig. 17 over the state machine, persisted.

Every user action (snapshot, feedback, approve, instruction, execute) is checked against
the :class:`~leracs.session.machine.Machine`, done, written to the store, and returned as
the list of turns it added; listeners (the web app's WebSocket) hear each turn and step
event after it is stored. Rig work (frames, motion) goes through the components' RigHost.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from leracs.errors import LeracsError, UsageError
from leracs.planning.goal import Goal, Intent
from leracs.planning.plan import TaskPlan, plan_from_dict
from leracs.planning.registry import GoalPlanning
from leracs.robot.executor import Executor
from leracs.robot.markers import MarkerMap
from leracs.scene.environment import Environment
from leracs.session.components import CheckReport, Components, Observation
from leracs.session.corrections import revise_environment
from leracs.session.events import (
    CheckSummary,
    Message,
    Outcome,
    Role,
    SessionDetail,
    Turn,
    TurnKind,
)
from leracs.session.execution import PROMPT_NEXT, ExecutionMixin
from leracs.session.formatting import format_check, format_plan, join_text, marker_text, step_model
from leracs.session.images import ImagesMixin
from leracs.session.machine import Action, Machine, State
from leracs.session.marker_json import markers_follow, markers_from_json, markers_to_json, save_png
from leracs.session.recovery import RecoveryPolicy
from leracs.session.store import SessionRecord, Store

log = logging.getLogger(__name__)

#: Longest instruction or feedback accepted (characters); longer text is refused.
MAX_TEXT_CHARS = 2000

PROMPT_ENVIRONMENT = "Feedback for environment (return empty if satisfied, type 'q' to quit)"
PROMPT_INSTRUCTION = "Environment approved. Enter task instructions."
PROMPT_PLAN = "Provide feedback for the instructions, or press Enter to approve."

#: Re-exported: other modules read these helpers from here.
__all__ = [
    "MAX_TEXT_CHARS",
    "PROMPT_NEXT",
    "ChatSession",
    "format_check",
    "format_plan",
    "markers_from_json",
    "markers_to_json",
    "save_png",
    "step_model",
]

Listener = Callable[[Message], None]


class SessionInputError(UsageError):
    """Text the session cannot take (empty, too long)."""


@runtime_checkable
class RevisingPlanner(Protocol):
    """A planner that continues its conversation with the user's feedback (LLM planners)."""

    def revise(
        self, feedback: str, plan: TaskPlan | None, environment: Environment, markers: MarkerMap | None
    ) -> TaskPlan: ...


@runtime_checkable
class RevisingInterpreter(Protocol):
    """An interpreter that revises its environment from the user's feedback."""

    def revise(self, environment: Environment, feedback: str) -> Environment: ...


@runtime_checkable
class LocatingInterpreter(Protocol):
    """An interpreter that finds, in its last snapshot, objects whose marker is covered."""

    def locate_covered(self, estimates: MarkerMap, environment: Environment) -> MarkerMap: ...


class ChatSession(ImagesMixin, ExecutionMixin):
    """A conversation with the robot; create it through :class:`~leracs.session.service.SessionService`."""

    def __init__(
        self,
        session_id: str,
        store: Store,
        components: Components,
        machine: Machine | None = None,
        recovery: RecoveryPolicy | None = None,
    ) -> None:
        self.id = session_id
        #: What to do when a checked step fails (default: the components' policy).
        self.recovery = recovery if recovery is not None else components.recovery
        self.store = store
        self.components = components
        self.machine = machine or Machine()
        self.environment: Environment | None = None
        self.markers: MarkerMap = {}
        self.environment_id: int | None = None
        self.instruction_text = ""
        self.plan: TaskPlan | None = None
        self.plan_id: int | None = None
        self.check_report: CheckReport | None = None
        self.snapshots = 0
        self.runs = 0
        self.outcome: Outcome | None = None
        self.listeners: list[Listener] = []
        self._lock = threading.RLock()
        self._executor: Executor | None = None
        #: Re-plans after mismatches since the user's instruction, and the goal they keep.
        self.recoveries = 0
        self.goal: Goal | None = None
        #: Where the goal's push targets stood when it was first planned (kept by re-plans).
        self.spots: dict[str, tuple[float, float]] = {}

    # ---- helpers ---------------------------------------------------------------------
    def allowed(self) -> list[str]:
        return [a.value for a in self.machine.allowed()]

    def _say(self, role: Role, kind: TurnKind, text: str, data: dict[str, Any] | None = None) -> Turn:
        turn = self.store.add_turn(self.id, role, kind, text, data)
        self._emit(Message(type="turn", session_id=self.id, turn=turn))
        return turn

    def _emit(self, message: Message) -> None:
        for listener in list(self.listeners):
            listener(message)

    def _move(self, action: Action) -> None:
        self.machine.apply(action)
        self._persist_state()
        self._emit(Message(type="state", session_id=self.id, state=self.machine.state.value, allowed=self.allowed()))

    def _persist_state(self) -> None:
        self.store.update_session(
            self.id,
            state=self.machine.state.value,
            environment_rounds=self.machine.environment_rounds,
            plan_rounds=self.machine.plan_rounds,
            environment_id=self.environment_id,
            plan_id=self.plan_id,
            snapshots=self.snapshots,
            runs=self.runs,
        )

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
            turns = self._record_observation(observation, "observed")
            self._move(Action.SNAPSHOT)
            turns.append(
                self._say(
                    Role.ROBOT,
                    TurnKind.ENVIRONMENT,
                    observation.environment.dumps(),
                    {"environment": observation.environment.to_thesis_dict(), "source": observation.source},
                )
            )
            turns.append(self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_ENVIRONMENT))
            return turns

    def _record_observation(self, observation: Observation, role: str) -> list[Turn]:
        """Write the images and the environment of *observation*; returns the image turn."""
        number = self.snapshots
        self.snapshots += 1
        images = self._write_images(number, observation)
        self.environment = observation.environment
        self.markers = dict(observation.markers)
        self.environment_id = self.store.add_environment(
            self.id, role, observation.environment.to_thesis_dict(), markers_to_json(observation.markers)
        )
        self._persist_state()
        text = f"Snapshot {number} from the {observation.camera} camera: {marker_text(observation)}."
        if observation.notes:
            text += " " + " ".join(observation.notes)
        turn = self._say(
            Role.ROBOT, TurnKind.IMAGE, text, {"snapshot": number, "images": images, "camera": observation.camera}
        )
        self._emit(Message(type="frame", session_id=self.id, images=images))
        return [turn]

    # ---- feedback and approval -------------------------------------------------------
    def feedback(self, text: str) -> list[Turn]:
        """Feedback on the environment or on the plan, depending on what is under review."""
        with self._lock:
            feedback = self._text(text, "feedback")
            if not feedback:
                return self.approve()
            self.machine.check(Action.FEEDBACK)
            if self.machine.state is State.ENVIRONMENT_REVIEW:
                return self._environment_feedback(feedback)
            return self._plan_feedback(feedback)

    def _environment_feedback(self, feedback: str) -> list[Turn]:
        assert self.environment is not None
        turns = [self._say(Role.USER, TurnKind.FEEDBACK, feedback, {"on": "environment"})]
        interpreter = self.components.interpreter
        try:
            if isinstance(interpreter, RevisingInterpreter):
                revised = interpreter.revise(self.environment, feedback)
                changes = ["the interpreter revised the environment"]
            else:
                revision = revise_environment(self.environment, feedback)
                revised, changes = revision.environment, revision.changes
        except LeracsError as exc:
            turns.append(self._say(Role.ROBOT, TurnKind.ERROR, f"I could not apply that: {exc}"))
            turns.append(self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_ENVIRONMENT))
            return turns
        self.environment = revised
        followed = markers_follow(self.markers, revised)
        estimated = {k: v for k, v in followed.items() if k not in self.markers}
        if estimated and isinstance(interpreter, LocatingInterpreter):
            followed.update(interpreter.locate_covered(estimated, revised))
        self.markers = followed
        self.environment_id = self.store.add_environment(
            self.id, "corrected", revised.to_thesis_dict(), markers_to_json(self.markers)
        )
        self._move(Action.FEEDBACK)
        left = self.machine.rounds_left()
        turns.append(
            self._say(
                Role.ROBOT,
                TurnKind.TEXT,
                "Changed: " + "; ".join(changes) + f". ({left} feedback round{'s' if left != 1 else ''} left)",
            )
        )
        turns.append(
            self._say(
                Role.ROBOT,
                TurnKind.ENVIRONMENT,
                revised.dumps(),
                {"environment": revised.to_thesis_dict(), "source": "corrected"},
            )
        )
        turns.append(self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_ENVIRONMENT))
        return turns

    def _plan_feedback(self, feedback: str) -> list[Turn]:
        assert self.environment is not None
        turns = [self._say(Role.USER, TurnKind.FEEDBACK, feedback, {"on": "plan"})]
        planner = self.components.planner
        environment, markers, previous = self.environment, self.markers, self.plan
        self._move(Action.FEEDBACK)
        self.goal, self.spots = None, {}  # the feedback may change the goal: the revised plan carries it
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
            self.instruction_text = join_text(self.instruction_text, feedback)
            instruction = self.instruction_text

            def make() -> TaskPlan:
                return planner.plan(instruction, environment, markers)

        turns += self._make_plan(make)
        return turns

    def approve(self) -> list[Turn]:
        """Approve the environment or the plan under review (an empty line in the chat)."""
        with self._lock:
            self.machine.check(Action.APPROVE)
            if self.machine.state is State.ENVIRONMENT_REVIEW:
                turns = [self._say(Role.USER, TurnKind.APPROVAL, "", {"on": "environment"})]
                self._move(Action.APPROVE)
                turns.append(self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_INSTRUCTION))
                return turns
            self._require_executable_plan()
            assert self.plan_id is not None
            turns = [self._say(Role.USER, TurnKind.APPROVAL, "", {"on": "plan", "plan_id": self.plan_id})]
            path = self.store.approve_plan(self.id, self.plan_id)
            self._move(Action.APPROVE)
            shown = str(path)
            turns.append(
                self._say(
                    Role.ROBOT,
                    TurnKind.TEXT,
                    f"Plan approved and saved as {shown}. Ready to execute.",
                    {"plan_id": self.plan_id, "path": str(path.relative_to(self.store.root))},
                )
            )
            return turns

    def _require_executable_plan(self) -> None:
        if self.plan is None or self.check_report is None:
            raise UsageError("there is no plan to approve: answer the question or give a new instruction")
        if self.plan.asks_user and not self.plan.task_cohesion.task_sequence:
            raise UsageError(
                f"the planner asks: {self.plan.question} — answer it as feedback or give a new instruction"
            )
        if not self.check_report.summary.ok:
            issues = "; ".join(self.check_report.summary.issues[:3])
            raise UsageError(f"the plan did not pass the check ({issues}); give feedback or a new instruction")

    # ---- instruction and planning ----------------------------------------------------
    def instruction(self, text: str) -> list[Turn]:
        """Plan *text* on the approved environment and show the plan for review."""
        with self._lock:
            instruction = self._text(text, "the instruction")
            if not instruction:
                raise SessionInputError("the instruction is empty; say what the robot should do")
            self.machine.check(Action.INSTRUCTION)
            assert self.environment is not None
            turns = [self._say(Role.USER, TurnKind.INSTRUCTION, instruction)]
            if self.store.session(self.id).title.startswith("session "):
                self.store.update_session(self.id, title=instruction[:80])
            self.instruction_text = instruction
            self.recoveries, self.goal, self.spots = 0, None, {}
            self._move(Action.INSTRUCTION)
            environment, markers = self.environment, self.markers
            turns += self._make_plan(lambda: self.components.planner.plan(instruction, environment, markers))
            return turns

    def _make_plan(self, make: Callable[[], TaskPlan]) -> list[Turn]:
        assert self.environment is not None
        turns: list[Turn] = []
        started = time.perf_counter()
        try:
            plan = make()
        except Exception as exc:  # a planner is a plug-in: its failure must not end the session
            self.plan, self.plan_id, self.check_report = None, None, None
            self._persist_state()
            why = str(exc) if isinstance(exc, LeracsError) else f"the planner failed ({type(exc).__name__}: {exc})"
            log.debug("planning failed: %s", why, exc_info=not isinstance(exc, LeracsError))
            turns.append(self._say(Role.ROBOT, TurnKind.ERROR, f"No plan: {why}"))
            turns.append(
                self._say(Role.ROBOT, TurnKind.TEXT, "Rephrase the instruction as feedback, or give a new one.")
            )
            return turns
        planning_s = time.perf_counter() - started
        report, stored = self._store_plan(plan, planning_s)
        turns += stored
        if report.summary.ok and plan.task_cohesion.task_sequence:
            turns.append(self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_PLAN))
        else:
            turns.append(
                self._say(Role.ROBOT, TurnKind.TEXT, "Rephrase the instruction as feedback, or give a new one.")
            )
        return turns

    # ---- closing, reading back -------------------------------------------------------
    def close(self) -> list[Turn]:
        with self._lock:
            self.machine.check(Action.CLOSE)
            self._move(Action.CLOSE)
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
        outcomes = [t for t in record.turns if t.kind is TurnKind.OUTCOME]
        if outcomes:
            session.outcome = Outcome.model_validate(outcomes[-1].data)
        if state is State.EXECUTING:
            # The process died during an execution: what the arm did is unknown.
            session.machine = Machine(State.NEW)
            session._persist_state()
            session.note("The execution was interrupted when the server stopped; take a new snapshot to see the table.")
        return session
