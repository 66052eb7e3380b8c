"""Executing an approved plan in a chat session, closed-loop.

The steps run through the executor with checked effects (:mod:`leracs.robot.checks`).
When the world disagrees with the plan (a grasp closed on nothing, a held object slipped,
an object was moved, a push missed, the last look does not confirm a placement) and the
session's :class:`~leracs.session.recovery.RecoveryPolicy` allows it, the session stops,
takes a snapshot, plans again from what it sees toward the same goal and tells the user
in the chat what happened and what the new plan is. With ``auto_approve`` it goes on with
the new plan itself; otherwise the new plan waits in ``plan_review`` for the user. At most
``max_recoveries`` re-plans per instruction; a goal that can no longer be reached ends
with a message saying why.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from leracs.errors import LeracsError
from leracs.planning.plan import TaskPlan
from leracs.robot.checks import EffectChecks
from leracs.robot.context import ExecutionContext
from leracs.robot.executor import ExecutionResult, Executor, StepEvent
from leracs.robot.markers import MarkerMap, MarkerSource
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment
from leracs.session import recovery as rec
from leracs.session.components import Observation
from leracs.session.events import Message, Outcome, Role, StepEventModel, Turn, TurnKind
from leracs.session.formatting import step_model
from leracs.session.machine import Action, State
from leracs.session.mcap_journal import StoreJournal
from leracs.session.parts import RunParts
from leracs.session.recording import Recording, start_recording
from leracs.session.recoverer import Recoverer
from leracs.session.recovery import RecoveryPolicy

PROMPT_NEXT = "Enter the next task instructions, or take a new snapshot."

#: A marker the rest of the plan uses that a look finds further than this from where the
#: plan assumed it means the plan was made for another table (m; see EffectChecks).
MOVED_TOLERANCE_M = 0.03


class Execution(RunParts):
    """Runs a session's approved plan closed-loop, recovering as its RecoveryPolicy says."""

    _executor: Executor | None
    _recording: Recording | None
    _cancel_requested: bool
    _moved: list[str]
    recoverer: Recoverer

    def __post_init__(self) -> None:
        self._executor = None
        self._recording = None
        self._cancel_requested = False
        self._moved = []
        self.recoverer = Recoverer(
            self.transcript, self.state, self.components, self.planning, self.snapshots, self.lock
        )

    # ---- execution -------------------------------------------------------------------
    def start(self) -> list[Turn]:
        """Take the robot and enter ``executing``; then call :meth:`run`."""
        with self.lock:
            self.state.machine.check(Action.EXECUTE)
            assert self.state.plan is not None
            self.components.host.begin_execution(self.transcript.session_id)
            try:
                self.transcript.move(Action.EXECUTE)
                steps = len(self.state.plan.task_cohesion.task_sequence)
                return [
                    self.transcript.say(
                        Role.ROBOT,
                        TurnKind.TEXT,
                        f"Executing the plan: {steps} steps.",
                        {"run": self.state.runs, "plan_id": self.state.plan_id},
                    )
                ]
            except Exception:
                self.components.host.end_execution()
                raise

    def run(self, on_step: Callable[[StepEventModel], None] | None = None) -> Outcome:
        """Execute the approved plan step by step, look again and compare (blocks until done);
        on a mismatch recover as the session's RecoveryPolicy says.

        Runs on the rig's thread; always leaves ``executing`` and frees the robot."""
        assert self.state.plan is not None and self.state.machine.state is State.EXECUTING
        run = self.state.runs
        policy = self.state.recovery
        plan, markers, predicted = self.state.plan, dict(self.state.markers), self._predicted()
        started = time.perf_counter()
        failure, stop_note = "", ""
        completed = 0
        total = len(plan.task_cohesion.task_sequence)
        observation: Observation | None = None
        review = False  # a new plan waits for the user's approval
        self._cancel_requested = False
        recorded = False  # the last look was shown in the chat already
        self._moved = []
        recording = start_recording(
            self.components.host,
            self.snapshots.folder / "recordings" / f"{run}.mp4",
            journal=StoreJournal(self.transcript.store, self.transcript.session_id, run),
        )
        self._recording = recording
        try:
            while True:
                result = self._run_steps(plan, markers, run, on_step, policy)
                completed, total = result.completed, result.total
                failure = _failure_text(result)
                observation, look_failure = self._look(plan, predicted)
                failure = failure or look_failure
                mismatch = rec.failure_mismatch(result)
                if mismatch is None and result.ok and observation is not None and predicted is not None:
                    done = list(plan.task_cohesion.task_sequence)
                    mismatch = rec.placement_mismatch(done, predicted, observation.environment)
                    if mismatch is not None:
                        failure = mismatch.text
                if mismatch is None or observation is None or not policy.enabled or self._cancel_requested:
                    break
                if self.state.recoveries >= policy.max_recoveries:
                    stop_note = rec.exhausted_text(mismatch, policy)
                    info = {"number": self.state.recoveries, "max": policy.max_recoveries, "exhausted": True}
                    with self.lock:
                        data = {"recovery": {**info, **mismatch.data()}}
                        self.transcript.say(Role.ROBOT, TurnKind.ERROR, stop_note, data)
                    break
                next_plan, stop_note = self.recoverer.recover(mismatch, observation, plan, markers)
                recorded = True  # the recovery showed this look already
                if next_plan is None:
                    break
                plan, markers, predicted = next_plan, dict(self.state.markers), self._predicted()
                if not policy.auto_approve:
                    review = True
                    break
                if self._cancel_requested:
                    failure = failure or "cancelled by the user before the new plan ran"
                    break
                assert self.state.plan_id is not None
                self.transcript.store.approve_plan(self.transcript.session_id, self.state.plan_id)
                failure, recorded = "", False
        except LeracsError as exc:
            failure = f"execution stopped: {exc}"
        finally:
            self._executor = None
            self._recording = None
            recording.stop()
        duration_s = time.perf_counter() - started
        if stop_note:
            failure = f"{failure} — {stop_note}" if failure else stop_note
        try:
            return self._finish(
                run,
                completed,
                total,
                failure,
                observation,
                recorded,
                predicted,
                review,
                duration_s,
                recording.relative_to(self.snapshots.folder),
            )
        finally:
            recording.close()  # the MCAP, with the outcome's turns and the last look

    def _run_steps(
        self,
        plan: TaskPlan,
        markers: MarkerMap,
        run: int,
        on_step: Callable[[StepEventModel], None] | None,
        policy: RecoveryPolicy,
    ) -> ExecutionResult:
        rig = self.components.rig
        # The marker map of the reviewed snapshot seeds the executor: all_update() merges
        # fresh detections over it, and a marker out of view keeps its reviewed position.
        describer = getattr(self.components.interpreter, "describer", None)
        checks = EffectChecks(
            moved_tolerance_m=MOVED_TOLERANCE_M if policy.enabled else None,
            approach_source=_approach_source(rig, describer) if policy.enabled else None,
        )
        source = _expecting(rig.marker_source(), describer)
        _seed_reads([source, checks.approach_source], getattr(self.components.interpreter, "remembered", ()))
        context = ExecutionContext(rig.robot, source, markers=dict(markers))
        previous = self._executor.context if self._executor is not None else None
        if previous is not None and previous.held is not None and rig.robot.gripper_state().is_grasped:
            # Still in the hand from the run before (a plan made again mid-transport): the
            # new run starts holding it, as its plan does.
            context.held, context.held_offset_m = previous.held, previous.held_offset_m
        executor = Executor(context, checks=checks)
        self._executor = executor

        def event(e: StepEvent) -> None:
            model = step_model(run, e)
            self.transcript.store.add_event(self.transcript.session_id, model, self.state.plan_id)
            self.transcript.emit(Message(type="step", session_id=self.transcript.session_id, step=model))
            if self._recording is not None:
                self._recording.step(model)
            moved = _moved_marker(model)
            if moved is not None:
                self._moved.append(moved)
            if on_step is not None:
                on_step(model)

        return executor.run(list(plan.task_cohesion.task_sequence), event)

    def _look(self, plan: TaskPlan, predicted: Environment | None) -> tuple[Observation | None, str]:
        """Look at the table again; an object still in the hand (the gripper width says so)
        is in the observation even where no camera sees it."""
        rig = self.components.rig
        executor = self._executor
        try:
            observation = self.components.interpreter.observe(rig.frame(), rig)
        except LeracsError as exc:
            return None, f"could not look at the table again: {exc}"
        if executor is None or executor.context.held is None or not rig.robot.gripper_state().is_grasped:
            return observation, ""
        known = predicted or plan.environment_after or self.state.environment
        return rec.with_held(observation, executor.context.held, known, executor.context.markers), ""

    def _finish(
        self,
        run: int,
        completed: int,
        total: int,
        failure: str,
        observation: Observation | None,
        recorded: bool,
        predicted: Environment | None,
        review: bool,
        duration_s: float,
        recording: str | None = None,
    ) -> Outcome:
        with self.lock:
            try:
                self.state.runs += 1
                differences: list[str] = []
                if observation is not None:
                    if not recorded:
                        self.snapshots.record(observation, "observed")
                    differences = predicted.differences(observation.environment) if predicted is not None else []
                executed = completed == total and not failure and not review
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
                    recoveries=self.state.recoveries,
                    recording=recording,
                )
                self.state.outcome = outcome
                self.transcript.move(Action.OBSERVED)
                self.transcript.say(Role.ROBOT, TurnKind.OUTCOME, outcome.summary(), outcome.model_dump())
                self.state.dialogue.executed(self._moved)
                if observation is not None and not recorded:
                    self.snapshots.show(observation)
                if review:
                    # The new plan is for the same instruction: it is reviewed like any plan.
                    self.transcript.move(Action.INSTRUCTION)
                    policy = self.state.recovery
                    info = {"number": self.state.recoveries, "max": policy.max_recoveries, "review": True}
                    self.transcript.say(Role.ROBOT, TurnKind.TEXT, rec.new_plan_text(policy), {"recovery": info})
                else:
                    self.transcript.say(Role.ROBOT, TurnKind.TEXT, PROMPT_NEXT)
            finally:
                self.components.host.end_execution()
        return outcome

    def cancel(self) -> bool:
        """Stop the running execution before its next step; False when none runs."""
        executor = self._executor
        if executor is None:
            return False
        self._cancel_requested = True  # also stops a recovery between two plans
        executor.cancel()
        return True

    def _predicted(self) -> Environment | None:
        if self.state.check_report is not None and self.state.check_report.predicted is not None:
            return self.state.check_report.predicted
        return self.state.plan.environment_after if self.state.plan is not None else None


#: The primitives whose first argument is the marker of the object they move.
MOVING_PRIMITIVES = frozenset({"pick", "push"})


def _moved_marker(step: StepEventModel) -> str | None:
    """The marker a finished pick or push step moved (None for any other step)."""
    if step.status != "done":
        return None
    try:
        call = REGISTRY.parse(step.call)
    except LeracsError:
        return None
    if call.name not in MOVING_PRIMITIVES or not call.args or not isinstance(call.args[0], str):
        return None
    return call.args[0]


def _failure_text(result: ExecutionResult) -> str:
    f = result.failure
    if f is None:
        return ""
    return f"step {f.index + 1} {f.call} {f.status.value}: {f.reason} — {f.message}"


def _expecting(source: MarkerSource, describer: Any) -> MarkerSource:
    """*source*, where it looks through perception, describing with the session's own
    describer (its object catalogue, ``--objects``), so execution expects the same objects
    as the snapshots do."""
    from leracs.perception.describe import SceneDescriber
    from leracs.session.perception_markers import PerceptionMarkers

    if isinstance(source, PerceptionMarkers) and isinstance(describer, SceneDescriber):
        source.describer = describer
    return source


def _seed_reads(sources: list[MarkerSource | None], remembered: Any) -> None:
    """Give the sources that look through perception the snapshot's objects as what the
    last look read (so their first look runs the passes for drawn marks only where one
    of those markers is unread but in sight)."""
    from leracs.session.perception_markers import PerceptionMarkers

    for source in sources:
        if isinstance(source, PerceptionMarkers):
            source.read = tuple(remembered)


def _approach_source(rig: Any, describer: Any = None) -> MarkerSource | None:
    """The markers the rig's wrist camera sees from where the arm is (no motion), through
    perception, where the rig has a wrist camera view (the simulator); None otherwise."""
    view = getattr(rig, "camera_view", None)
    if not callable(view) or "wrist" not in getattr(rig, "cameras", ()) or getattr(rig, "markers", "") != "perception":
        return None
    from leracs.session.perception_markers import PerceptionMarkers

    return _expecting(PerceptionMarkers(lambda: view("wrist").frame()), describer)
