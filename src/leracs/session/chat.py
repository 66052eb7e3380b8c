"""One chat session: the loop of thesis Fig. 3 / Fig. 17 over the state machine, persisted.

Every user action (snapshot, feedback, approve, instruction, execute) is checked against
the :class:`~leracs.session.machine.Machine`, done, written to the store, and returned as
the list of turns it added; listeners (the web app's WebSocket) hear each turn and step
event after it is stored. Rig work (frames, motion) goes through the components' RigHost.
"""

from __future__ import annotations

import re
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from PIL import Image

from leracs.errors import LeracsError, UsageError
from leracs.planning.plan import TaskPlan, plan_from_dict
from leracs.robot.context import ExecutionContext
from leracs.robot.executor import Executor, StepEvent, StepStatus
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.scene.environment import Environment
from leracs.scene.layout import ObjectKind
from leracs.session.components import CheckReport, Components, Observation
from leracs.session.corrections import revise_environment
from leracs.session.events import (
    CheckSummary,
    ImageRef,
    Message,
    Outcome,
    Role,
    SessionDetail,
    StepEventModel,
    Turn,
    TurnKind,
)
from leracs.session.machine import Action, Machine, State
from leracs.session.recording import start_recording
from leracs.session.store import SessionRecord, Store

#: Longest instruction or feedback accepted (characters); longer text is refused.
MAX_TEXT_CHARS = 2000

PROMPT_ENVIRONMENT = "Feedback for environment (return empty if satisfied, type 'q' to quit)"
PROMPT_INSTRUCTION = "Environment approved. Enter task instructions."
PROMPT_PLAN = "Provide feedback for the instructions, or press Enter to approve."
PROMPT_NEXT = "Enter the next task instructions, or take a new snapshot."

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


class ChatSession:
    """A conversation with the robot; create it through :class:`~leracs.session.service.SessionService`."""

    def __init__(self, session_id: str, store: Store, components: Components, machine: Machine | None = None) -> None:
        self.id = session_id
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

    # ---- helpers ---------------------------------------------------------------------
    @property
    def folder(self) -> Path:
        return self.store.session_dir(self.id)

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
        text = f"Snapshot {number} from the {observation.camera} camera: {_marker_text(observation)}."
        if observation.notes:
            text += " " + " ".join(observation.notes)
        turn = self._say(
            Role.ROBOT, TurnKind.IMAGE, text, {"snapshot": number, "images": images, "camera": observation.camera}
        )
        self._emit(Message(type="frame", session_id=self.id, images=images))
        return [turn]

    def _write_images(self, number: int, observation: Observation) -> dict[str, str]:
        folder = self.folder / "images"
        folder.mkdir(parents=True, exist_ok=True)
        out: dict[str, str] = {}
        for kind, image in observation.images.items():
            path = folder / f"{number}_{kind}.png"
            save_png(path, image)
            relative = str(path.relative_to(self.folder))
            self.store.add_image(
                self.id,
                ImageRef(
                    snapshot=number,
                    kind=kind,
                    path=relative,
                    camera=observation.camera,
                    width=int(image.shape[1]),
                    height=int(image.shape[0]),
                ),
            )
            out[kind] = relative
        return out

    def detect(self) -> list[Turn]:
        """Run detection: draw a box, label and mask per object of the current environment."""
        with self._lock:
            if self.environment is None:
                raise UsageError("no environment yet: take a snapshot first")
            host = self.components.host
            host.ensure_idle()
            environment = self.environment

            def work() -> tuple[np.ndarray, str]:
                frame = self.components.rig.frame()
                return self.components.interpreter.detect(frame, environment), frame.camera

            overlay, camera = host.call(work)
            number = max(self.snapshots - 1, 0)
            folder = self.folder / "images"
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"{number}_overlay.png"
            save_png(path, overlay)
            relative = str(path.relative_to(self.folder))
            self.store.add_image(
                self.id,
                ImageRef(
                    snapshot=number,
                    kind="overlay",
                    path=relative,
                    camera=camera,
                    width=int(overlay.shape[1]),
                    height=int(overlay.shape[0]),
                ),
            )
            return [
                self._say(
                    Role.ROBOT,
                    TurnKind.IMAGE,
                    "Detection: the objects of the environment with their boxes, labels and masks.",
                    {"snapshot": number, "images": {"overlay": relative}, "camera": camera},
                )
            ]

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
        self.markers = _markers_follow(self.markers, revised)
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
        if isinstance(planner, RevisingPlanner):

            def make() -> TaskPlan:
                return planner.revise(feedback, previous, environment, markers)

        else:
            self.instruction_text = _join(self.instruction_text, feedback)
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
            turns.append(self._say(Role.ROBOT, TurnKind.ERROR, f"No plan: {why}"))
            turns.append(
                self._say(Role.ROBOT, TurnKind.TEXT, "Rephrase the instruction as feedback, or give a new one.")
            )
            return turns
        planning_s = time.perf_counter() - started
        report = self.components.checker.check(plan, self.environment, self.markers)
        self.plan = plan
        self.plan_id = self.store.add_plan(self.id, self.instruction_text, plan.to_thesis_dict())
        self.check_report = report
        self.store.add_check(self.id, self.plan_id, report.summary)
        self._persist_state()
        data = {
            "plan_id": self.plan_id,
            "plan": plan.to_thesis_dict(),
            "check": report.summary.model_dump(),
            "planning_s": round(planning_s, 4),
        }
        turns.append(self._say(Role.ROBOT, TurnKind.PLAN, format_plan(plan), data))
        if plan.asks_user:
            turns.append(self._say(Role.ROBOT, TurnKind.QUESTION, plan.question))
        if plan.task_cohesion.task_sequence:
            turns.append(self._say(Role.ROBOT, TurnKind.TEXT, format_check(report.summary)))
        if report.summary.ok and plan.task_cohesion.task_sequence:
            turns.append(self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_PLAN))
        else:
            turns.append(
                self._say(Role.ROBOT, TurnKind.TEXT, "Rephrase the instruction as feedback, or give a new one.")
            )
        return turns

    # ---- execution -------------------------------------------------------------------
    def start_execution(self) -> list[Turn]:
        """Take the robot and enter ``executing``; then call :meth:`run_execution`."""
        with self._lock:
            self.machine.check(Action.EXECUTE)
            assert self.plan is not None
            self.components.host.begin_execution(self.id)
            try:
                self._move(Action.EXECUTE)
                steps = len(self.plan.task_cohesion.task_sequence)
                return [
                    self._say(
                        Role.ROBOT,
                        TurnKind.TEXT,
                        f"Executing the plan: {steps} steps.",
                        {"run": self.runs, "plan_id": self.plan_id},
                    )
                ]
            except Exception:
                self.components.host.end_execution()
                raise

    def run_execution(self, on_step: Callable[[StepEventModel], None] | None = None) -> Outcome:
        """Execute the approved plan step by step, look again and compare (blocks until done).

        Runs on the rig's thread; always leaves ``executing`` and frees the robot."""
        assert self.plan is not None and self.machine.state is State.EXECUTING
        run = self.runs
        predicted = self._predicted()
        rig = self.components.rig
        started = time.perf_counter()
        failure = ""
        completed = 0
        total = len(self.plan.task_cohesion.task_sequence)
        observation: Observation | None = None
        recording = start_recording(self.components.host, self.folder / "recordings" / f"{run}.mp4")
        try:
            # The marker map of the reviewed snapshot seeds the executor: all_update() merges
            # fresh detections over it, and a marker out of view keeps its reviewed position.
            executor = Executor(ExecutionContext(rig.robot, rig.marker_source(), markers=dict(self.markers)))
            self._executor = executor

            def event(e: StepEvent) -> None:
                model = step_model(run, e)
                self.store.add_event(self.id, model, self.plan_id)
                self._emit(Message(type="step", session_id=self.id, step=model))
                recording.step(model)
                if on_step is not None:
                    on_step(model)

            result = executor.run(list(self.plan.task_cohesion.task_sequence), event)
            completed = result.completed
            if result.failure is not None:
                f = result.failure
                failure = f"step {f.index + 1} {f.call} {f.status.value}: {f.reason} — {f.message}"
            try:
                observation = self.components.interpreter.observe(rig.frame(), rig)
            except LeracsError as exc:
                failure = failure or f"could not look at the table again: {exc}"
        except LeracsError as exc:
            failure = f"execution stopped: {exc}"
        finally:
            self._executor = None
            recording.stop()
        duration_s = time.perf_counter() - started
        with self._lock:
            try:
                self.runs += 1
                differences: list[str] = []
                if observation is not None:
                    self._record_observation(observation, "observed")
                    differences = predicted.differences(observation.environment) if predicted is not None else []
                executed = completed == total and not failure
                outcome = Outcome(
                    run=run,
                    completed=completed,
                    total=total,
                    executed=executed,
                    goal_reached=executed and observation is not None and not differences,
                    failure=failure,
                    differences=differences,
                    duration_s=round(duration_s, 3),
                    predicted=None if predicted is None else predicted.to_thesis_dict(),
                    observed=None if observation is None else observation.environment.to_thesis_dict(),
                    recording=recording.relative_to(self.folder),
                )
                self.outcome = outcome
                self._move(Action.OBSERVED)
                self._say(Role.ROBOT, TurnKind.OUTCOME, outcome.summary(), outcome.model_dump())
                if observation is not None:
                    self._say(
                        Role.ROBOT,
                        TurnKind.ENVIRONMENT,
                        observation.environment.dumps(),
                        {"environment": observation.environment.to_thesis_dict(), "source": observation.source},
                    )
                self._say(Role.ROBOT, TurnKind.TEXT, PROMPT_NEXT)
            finally:
                self.components.host.end_execution()
        return outcome

    def execute(self, on_step: Callable[[StepEventModel], None] | None = None) -> Outcome:
        """start_execution() and run_execution() on the rig's thread, waiting for the outcome."""
        self.start_execution()
        return self.components.host.call(lambda: self.run_execution(on_step))

    def cancel(self) -> bool:
        """Stop the running execution before its next step; False when none runs."""
        executor = self._executor
        if executor is None:
            return False
        executor.cancel()
        return True

    def _predicted(self) -> Environment | None:
        if self.check_report is not None and self.check_report.predicted is not None:
            return self.check_report.predicted
        return self.plan.environment_after if self.plan is not None else None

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
            session.plan = plan_from_dict(record.plan.body)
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


# ---- formatting and conversions ------------------------------------------------------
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


def markers_to_json(markers: MarkerMap) -> dict[str, Any]:
    """A marker map as JSON (the form StaticMarkers.from_json reads): metres, radians."""
    return {
        key: {
            "position_m": [float(v) for v in info.position_m],
            "yaw_rad": float(info.yaw_rad),
            "kind": None if info.kind is None else info.kind.value,
            "size_m": None if info.size_m is None else [float(v) for v in info.size_m],
        }
        for key, info in markers.items()
    }


def markers_from_json(data: dict[str, Any]) -> MarkerMap:
    out: MarkerMap = {}
    for key, value in data.items():
        kind = ObjectKind(value["kind"]) if value.get("kind") else None
        size: tuple[float, float, float] | None = None
        if value.get("size_m"):
            sx, sy, sz = (float(v) for v in value["size_m"])
            size = (sx, sy, sz)
        position_m = np.asarray(value["position_m"], float)
        out[str(key)] = MarkerInfo(str(key), position_m, float(value.get("yaw_rad", 0.0)), kind, size)
    return out


def _markers_follow(markers: MarkerMap, environment: Environment) -> MarkerMap:
    """Keep the stored markers of the objects the corrected environment still lists."""
    wanted = set(environment.marker_ids())
    return {k: v for k, v in markers.items() if k in wanted} if wanted else dict(markers)


def save_png(path: Path, image: np.ndarray) -> None:
    array = np.asarray(image)
    if array.dtype != np.uint8:
        array = np.clip(array, 0, 255).astype(np.uint8)
    tmp = path.with_name(f".{path.name}.tmp.png")
    Image.fromarray(array).save(tmp)
    tmp.replace(path)


def _marker_text(observation: Observation) -> str:
    known = sorted(observation.markers, key=_marker_order)
    if observation.seen is None:
        return "markers " + (", ".join(known) or "none")
    seen = sorted(observation.seen, key=_marker_order)
    text = "markers seen " + (", ".join(seen) or "none")
    hidden = [k for k in known if k not in seen]
    if hidden:
        text += "; remembered (covered or out of view): " + ", ".join(hidden)
    return text


def _marker_order(key: str) -> tuple[int, str]:
    return (int(key), key) if key.isdigit() else (10**9, key)


def _join(instruction: str, feedback: str) -> str:
    head = instruction.rstrip()
    if head and not re.search(r"[.!?]$", head):
        head += "."
    return f"{head} {feedback}".strip()
