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

import threading
import time
from collections.abc import Callable
from typing import Any

from leracs.errors import LeracsError
from leracs.planning.goal import Goal
from leracs.planning.plan import TaskPlan
from leracs.robot.base import Workspace
from leracs.robot.checks import EffectChecks
from leracs.robot.context import ExecutionContext
from leracs.robot.executor import ExecutionResult, Executor, StepEvent
from leracs.robot.markers import MarkerMap, MarkerSource
from leracs.scene.environment import Environment
from leracs.session import recovery as rec
from leracs.session import replan
from leracs.session.components import CheckReport, Components, Observation
from leracs.session.events import Message, Outcome, Role, StepEventModel, Turn, TurnKind
from leracs.session.formatting import format_check, format_plan, step_model
from leracs.session.machine import Action, Machine, State
from leracs.session.recording import Recording, start_recording
from leracs.session.recovery import RecoveryPolicy
from leracs.session.store import Store

PROMPT_NEXT = "Enter the next task instructions, or take a new snapshot."

#: A marker the rest of the plan uses that a look finds further than this from where the
#: plan assumed it means the plan was made for another table (m; see EffectChecks).
MOVED_TOLERANCE_M = 0.03


class ExecutionMixin:
    """start_execution / run_execution / execute / cancel of :class:`~leracs.session.chat.ChatSession`."""

    id: str
    store: Store
    components: Components
    machine: Machine
    recovery: RecoveryPolicy
    environment: Environment | None
    markers: MarkerMap
    instruction_text: str
    plan: TaskPlan | None
    plan_id: int | None
    check_report: CheckReport | None
    runs: int
    outcome: Outcome | None
    recoveries: int
    goal: Goal | None
    spots: dict[str, tuple[float, float]]
    _lock: threading.RLock
    _executor: Executor | None
    _recording: Recording | None = None
    _cancel_requested: bool = False

    def _say(self, role: Role, kind: TurnKind, text: str, data: dict[str, Any] | None = None) -> Turn:
        raise NotImplementedError

    def _emit(self, message: Message) -> None:
        raise NotImplementedError

    def _move(self, action: Action) -> None:
        raise NotImplementedError

    def _persist_state(self) -> None:
        raise NotImplementedError

    def _record_observation(self, observation: Observation, role: str) -> list[Turn]:
        raise NotImplementedError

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
        """Execute the approved plan step by step, look again and compare (blocks until done);
        on a mismatch recover as the session's RecoveryPolicy says.

        Runs on the rig's thread; always leaves ``executing`` and frees the robot."""
        assert self.plan is not None and self.machine.state is State.EXECUTING
        run = self.runs
        policy = self.recovery
        plan, markers, predicted = self.plan, dict(self.markers), self._predicted()
        started = time.perf_counter()
        failure, stop_note = "", ""
        completed = 0
        total = len(plan.task_cohesion.task_sequence)
        observation: Observation | None = None
        review = False  # a new plan waits for the user's approval
        self._cancel_requested = False
        recorded = False  # the last look was shown in the chat already
        recording = start_recording(self.components.host, self.store.session_dir(self.id) / "recordings" / f"{run}.mp4")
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
                if self.recoveries >= policy.max_recoveries:
                    stop_note = rec.exhausted_text(mismatch, policy)
                    info = {"number": self.recoveries, "max": policy.max_recoveries, "exhausted": True}
                    with self._lock:
                        self._say(Role.ROBOT, TurnKind.ERROR, stop_note, {"recovery": {**info, **mismatch.data()}})
                    break
                next_plan, stop_note = self._recover(mismatch, observation, plan, markers)
                recorded = True  # the recovery showed this look already
                if next_plan is None:
                    break
                plan, markers, predicted = next_plan, dict(self.markers), self._predicted()
                if not policy.auto_approve:
                    review = True
                    break
                if self._cancel_requested:
                    failure = failure or "cancelled by the user before the new plan ran"
                    break
                assert self.plan_id is not None
                self.store.approve_plan(self.id, self.plan_id)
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
            recording.relative_to(self.store.session_dir(self.id)),
        )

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
            self.store.add_event(self.id, model, self.plan_id)
            self._emit(Message(type="step", session_id=self.id, step=model))
            if self._recording is not None:
                self._recording.step(model)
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
        known = predicted or plan.environment_after or self.environment
        return rec.with_held(observation, executor.context.held, known, executor.context.markers), ""

    def _recover(
        self, mismatch: rec.Mismatch, observation: Observation, plan: TaskPlan, plan_markers: MarkerMap
    ) -> tuple[TaskPlan | None, str]:
        """Tell the user, record the new look and plan again; (new plan, '') or (None, why not).
        *plan_markers* is the marker map *plan* was made on."""
        policy = self.recovery
        with self._lock:
            self.recoveries += 1
            number = self.recoveries
            info = {"number": number, "max": policy.max_recoveries, **mismatch.data()}
            self._say(Role.ROBOT, TurnKind.TEXT, rec.noticed_text(mismatch, number, policy), {"recovery": info})
            self._record_observation(observation, "observed")
            self._say(
                Role.ROBOT,
                TurnKind.ENVIRONMENT,
                observation.environment.dumps(),
                {"environment": observation.environment.to_thesis_dict(), "source": observation.source},
            )
            planner = self.components.planner
            if self.goal is None:
                self.goal = replan.goal_to_keep(planner, plan)
                # "To where X stood" keeps the spot X stood on when the plan was made.
                self.spots = replan.target_spots(self.goal, plan_markers)
        started = time.perf_counter()
        workspace = getattr(self.components.rig.robot, "workspace", None)
        again = rec.plan_again(
            planner,
            self.goal,
            self.instruction_text,
            observation,
            mismatch,
            workspace if isinstance(workspace, Workspace) else None,
            self.spots,
        )
        planning_s = time.perf_counter() - started
        with self._lock:
            if again.plan is None:
                text = rec.unreachable_text(again.reason)
                self._say(Role.ROBOT, TurnKind.ERROR, text, {"recovery": {**info, "unreachable": again.reason}})
                return None, text
            self.environment, self.markers = again.environment, again.markers
            report, _ = self._store_plan(again.plan, planning_s, {"recovery": info})
            if not report.summary.ok:
                text = f"I stop here: the new plan fails the check ({'; '.join(report.summary.issues[:3])})."
                self._say(Role.ROBOT, TurnKind.ERROR, text, {"recovery": info})
                return None, text
            if policy.auto_approve:
                self._say(Role.ROBOT, TurnKind.TEXT, rec.new_plan_text(policy), {"recovery": info})
            return again.plan, ""

    def _store_plan(
        self, plan: TaskPlan, planning_s: float, extra: dict[str, Any] | None = None
    ) -> tuple[CheckReport, list[Turn]]:
        """Check *plan* on the present environment, store it and show it (plan and check turns)."""
        assert self.environment is not None
        report = self.components.checker.check(plan, self.environment, self.markers)
        self.plan = plan
        intent = None if plan.intent is None else plan.intent.model_dump(mode="json")
        self.plan_id = self.store.add_plan(self.id, self.instruction_text, plan.to_thesis_dict(), intent)
        self.check_report = report
        self.store.add_check(self.id, self.plan_id, report.summary)
        self._persist_state()
        data = {
            "plan_id": self.plan_id,
            "plan": plan.to_thesis_dict(),
            "check": report.summary.model_dump(),
            "planning_s": round(planning_s, 4),
            **(extra or {}),
        }
        turns = [self._say(Role.ROBOT, TurnKind.PLAN, format_plan(plan), data)]
        if plan.asks_user:
            turns.append(self._say(Role.ROBOT, TurnKind.QUESTION, plan.question))
        if plan.task_cohesion.task_sequence:
            turns.append(self._say(Role.ROBOT, TurnKind.TEXT, format_check(report.summary)))
        return report, turns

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
        with self._lock:
            try:
                self.runs += 1
                differences: list[str] = []
                if observation is not None:
                    if not recorded:
                        self._record_observation(observation, "observed")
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
                    recoveries=self.recoveries,
                    recording=recording,
                )
                self.outcome = outcome
                self._move(Action.OBSERVED)
                self._say(Role.ROBOT, TurnKind.OUTCOME, outcome.summary(), outcome.model_dump())
                if observation is not None and not recorded:
                    self._say(
                        Role.ROBOT,
                        TurnKind.ENVIRONMENT,
                        observation.environment.dumps(),
                        {"environment": observation.environment.to_thesis_dict(), "source": observation.source},
                    )
                if review:
                    # The new plan is for the same instruction: it is reviewed like any plan.
                    self._move(Action.INSTRUCTION)
                    info = {"number": self.recoveries, "max": self.recovery.max_recoveries, "review": True}
                    self._say(Role.ROBOT, TurnKind.TEXT, rec.new_plan_text(self.recovery), {"recovery": info})
                else:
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
        self._cancel_requested = True  # also stops a recovery between two plans
        executor.cancel()
        return True

    def _predicted(self) -> Environment | None:
        if self.check_report is not None and self.check_report.predicted is not None:
            return self.check_report.predicted
        return self.plan.environment_after if self.plan is not None else None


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


def _approach_source(rig: Any, describer: Any = None) -> MarkerSource | None:
    """The markers the rig's wrist camera sees from where the arm is (no motion), through
    perception, where the rig has a wrist camera view (the simulator); None otherwise."""
    view = getattr(rig, "camera_view", None)
    if not callable(view) or "wrist" not in getattr(rig, "cameras", ()) or getattr(rig, "markers", "") != "perception":
        return None
    from leracs.session.perception_markers import PerceptionMarkers

    return _expecting(PerceptionMarkers(lambda: view("wrist").frame()), describer)
