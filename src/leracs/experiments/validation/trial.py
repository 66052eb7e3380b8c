"""One trial of the validation experiment: a chat session driven by the simulated user.

:func:`run_trial` builds the trial's world under its condition (layout, physics,
lights; every camera frame through the condition), opens a
:class:`~leracs.session.chat.ChatSession` on it, exactly as ``leracs chat`` and the web
page do, and lets the :class:`~leracs.experiments.simulated_user.SimulatedUser` drive it:

1. ``snapshot()``; the user corrects the environment against the table (EI), at most 4
   rounds, and approves it;
2. ``instruction()``; the user judges each plan as shown (:mod:`.judge`: symbolic run
   from the true table, the plan's own prediction) and gives feedback, at most 4 rounds
   (TSG); ``approve()``;
3. the condition acts after approval and during the execution (``disturbance``: an
   object moved or taken away as the arm heads for it, a held object slipping);
   ``execute()`` runs the plan once, physically, and the goal is judged on the world
   afterwards (TSE).

Each row records where a failed trial failed (``stage``: perception, plan or execution)
and why (``reason``). A trial is ``excluded`` from TSE (and counted apart) when its goal
is out of the primitives' reach from the start, holds before anything moves, or names an
object a condition took away with no alternative ("the red cube"; "one of the blocks"
is still reachable through the other). ``exec_time_s`` is the simulated time of the execution (what the
real arm would take, including the look afterwards); ``wall_time_s`` the whole trial's.
The trial folder holds the session (its store, images, plans, events), the condition's
draws and the user's feedback.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from leracs.experiments.conditions import Combined, make_condition
from leracs.experiments.human_feedback import HumanFeedback
from leracs.experiments.results import TrialResult
from leracs.experiments.simulated_user import EnvironmentReview, PlanReview, SimulatedUser
from leracs.experiments.validation.judge import GoalCheck, TableView, judge_plan
from leracs.experiments.validation.spec import (
    SETTING_CATALOGUES,
    TrialSpec,
    scenario_goal_text,
    scenario_specificity,
    scenario_task_level,
)

if TYPE_CHECKING:
    from leracs.experiments.conditions.base import Condition
    from leracs.experiments.conditions.rig import ConditionRig
    from leracs.planning.plan import TaskPlan
    from leracs.session.components import Interpreter
    from leracs.session.events import Outcome, StepEventModel

#: Physics steps the world settles for after the condition changed it (stacked blocks land).
SETTLE_STEPS = 300
#: Recoveries allowed per trial (issue 16).
MAX_RECOVERIES = 2
#: Executor failure reasons that come from seeing the table wrongly.
PERCEPTION_REASONS = ("unknown_marker",)


@dataclass
class TrialRecord:
    """A finished trial: its CSV row and what else the run reports."""

    result: TrialResult
    wall_s: float
    sim_s: float
    note: str = ""
    #: CPU seconds of the trial's process, all its threads (wall time on an unshared core)
    cpu_s: float = 0.0


class TrialFiles:
    """Writes a trial's files into its folder (nothing when there is no folder)."""

    def __init__(self, folder: Path | None) -> None:
        self.folder = folder
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)

    def json(self, name: str, data: Any) -> None:
        if self.folder is not None:
            tmp = self.folder / f".{name}.tmp"
            tmp.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")
            os.replace(tmp, self.folder / name)


def rephraser(spec: TrialSpec, predicate: Any, session: Any) -> Any:
    """The user's way of saying the goal again (:func:`leracs.experiments.rephrase.rephrase`):
    an answer to the planner's question, or the goal in a style not used yet in this trial."""
    import random

    from leracs.experiments.rephrase import rephrase

    said = [spec.instruction]
    rng = random.Random(f"{spec.seed}/rephrase")

    def say(goal_text: str, attempt: int) -> str:
        plan = session.plan
        question = plan.question if plan is not None else ""
        text = rephrase(goal_text, question, said, session.environment, rng, goal=predicate)
        said.append(text)
        return text

    return say


def human_user(spec: TrialSpec, predicate: Any, table: TableView) -> HumanFeedback | None:
    """The short answers and edits of the ``human`` user (None for the ``restating`` one)."""
    import random

    if spec.user != "human":
        return None
    return HumanFeedback(predicate, table.environment, random.Random(f"{spec.seed}/feedback"))


def make_interpreter(spec: TrialSpec) -> Interpreter:
    """The trial's interpreter; ``perception`` looks through the view's cameras only."""
    from leracs.session.interpret import INTERPRETERS

    if spec.interpreter == "perception":
        from leracs.perception.catalogue import load_catalogue
        from leracs.perception.describe import SceneDescriber
        from leracs.session.perception_interpreter import FUSED_CAMERAS, PerceptionInterpreter

        catalogue = load_catalogue(spec.objects or SETTING_CATALOGUES.get(spec.setting, "thesis"))
        return PerceptionInterpreter(
            SceneDescriber(catalogue=catalogue), fused_cameras=FUSED_CAMERAS if spec.view == "fused" else ()
        )
    return INTERPRETERS.create(spec.interpreter)


def build_rig(spec: TrialSpec, condition: Condition) -> ConditionRig:
    from leracs.experiments.conditions.rig import ConditionRig
    from leracs.scene.settings import make_layout
    from leracs.session.rig import SimRigConfig
    from leracs.sim import World
    from leracs.sim.appearance import AppearanceConfig

    layout = condition.layout(make_layout(spec.setting, spec.seed))
    looks = condition.appearance()
    world = World.from_layout(layout, AppearanceConfig(**looks) if looks else None)
    condition.world(world)
    world.step(SETTLE_STEPS)
    config = SimRigConfig(spec.setting, spec.seed, spec.camera, spec.width, spec.height, markers=spec.markers)
    # The video of the execution is a trial file: recorded only where the trial keeps its files.
    rig = ConditionRig(world, config, condition, markers=spec.markers, record=spec.folder is not None)
    condition.attach(rig.robot)
    return rig


def plan_markers(plan: TaskPlan) -> list[str]:
    """Marker ids the plan's calls name, in order."""
    from leracs.robot.primitives import REGISTRY

    out: list[str] = []
    for call in REGISTRY.parse_all(list(plan.task_cohesion.task_sequence)):
        out += [str(a) for a in call.args if isinstance(a, str) and a.isdigit()]
    return out


def run_trial(spec: TrialSpec) -> TrialRecord:
    """Run one trial in simulation through a chat session and score it (see the module doc)."""
    from leracs.experiments.scenarios import scenario as get_scenario
    from leracs.planning.registry import make_planner
    from leracs.session.recovery import RecoveryPolicy
    from leracs.session.rig import SimRigConfig
    from leracs.session.service import ServiceConfig, SessionService

    started, cpu_started = time.perf_counter(), time.process_time()
    scenario = get_scenario(spec.setting, spec.scenario)
    predicate = scenario.textual_goal if spec.goal == "textual" else scenario.goal
    condition = make_condition(spec.condition, spec.seed)
    files = TrialFiles(Path(spec.folder) if spec.folder else None)
    files.json("spec.json", spec.model_dump())
    scratch = tempfile.TemporaryDirectory(prefix="leracs-trial-") if spec.folder is None else None
    root = Path(scratch.name if scratch is not None else spec.folder or ".") / "session"
    rig = build_rig(spec, condition)
    world = rig.world
    service = SessionService(
        ServiceConfig(
            root=root,
            rig=SimRigConfig(spec.setting, spec.seed, spec.camera, spec.width, spec.height),
            planner=spec.planner,
            interpreter=spec.interpreter,
            threaded=False,
            # Experiments go on by themselves after a recovery: the new plan is not shown for approval.
            recovery=RecoveryPolicy(enabled=spec.recovery, auto_approve=True, max_recoveries=MAX_RECOVERIES),
        ),
        rig=rig,
        planner_factory=make_planner,
        interpreter=make_interpreter(spec),
    )
    outcome: Outcome | None = None
    tse, sim_s, stage, reason, unreachable, lost = 0.0, 0.0, "", "", "", ""
    met_at_start = False
    try:
        session = service.create_session(planner=spec.planner, title=spec.label)
        table = TableView(world)
        unreachable = predicate.unreachable(table.environment)
        goal = GoalCheck(predicate, table)
        # A goal that holds before anything moves measures nothing: reported apart.
        met_at_start = goal(world)[0]
        user = SimulatedUser(spec.max_rounds, rephraser(spec, predicate, session), human_user(spec, predicate, table))
        session.snapshot()
        scores = _label_scores(rig, session)
        env_review = user.review_environment(session, table.environment)
        goal_text = scenario_goal_text(scenario, spec.goal)
        plan_review = user.review_plans(
            session, spec.instruction, lambda plan, error: judge_plan(plan, table, predicate, error), goal_text
        )
        files.json("feedback.json", {"environment": _environment_log(env_review), "plans": _plan_log(plan_review)})
        if plan_review.approved is not None:
            approved = plan_review.approved
            condition.before_execution(world, plan_markers(approved), list(approved.task_cohesion.task_sequence))
            start_s = world.time_s
            at_end: list[tuple[bool, str]] = []

            def step(event: StepEventModel) -> None:
                condition.on_step(world, event)
                # The goal holds or not when the last step is done; the look afterwards moves
                # the wrist camera (and what is held out) to the low camera state.
                if event.status == "done" and event.index == event.total - 1:
                    at_end.append(goal(world))

            outcome = session.execute(on_step=step)
            parts = condition.parts if isinstance(condition, Combined) else [condition]
            lost = _goal_lost(approved, set().union(*(p.taken for p in parts)))
            sim_s = world.time_s - start_s
            # The latest plan (a recovery's, if any) that ran to its last step decides.
            ok, why = at_end[-1] if at_end else goal(world)
            if ok:
                tse = 1.0
            elif outcome.failure:
                reason = outcome.failure
                stage = "perception" if any(r in outcome.failure for r in PERCEPTION_REASONS) else "execution"
            else:
                stage, reason = "execution", f"goal not met: {why}"
        else:
            stage, reason = "plan", _unapproved_reason(plan_review)
        if not env_review.success and (stage or not tse):
            stage = "perception"
            reason = f"environment still wrong after {len(env_review.rounds)} rounds; " + (reason or "")
        if unreachable and stage:
            reason = f"excluded, the goal is out of the primitives' reach: {unreachable}; {reason}"
        if lost:
            reason = f"excluded, {lost}; {reason}"
        if met_at_start:
            reason = f"excluded, the goal held at the start; {reason}"
    finally:
        if isinstance(condition, Combined):
            condition.collect()
        files.json("condition.json", {"name": spec.condition, "applied": condition.applied})
        service.close()
        if scratch is not None:
            scratch.cleanup()

    wall_s = time.perf_counter() - started
    env_rounds, task_rounds = len(env_review.rounds), plan_review.rounds
    row = TrialResult(
        setting=spec.setting,
        scenario=spec.scenario,
        trial=spec.trial,
        tse=tse,
        ei=env_review.score,
        tsg=plan_review.score,
        exec_time_s=round(sim_s, 3),
        tries=1 + env_rounds + task_rounds,
        precision=round(scores[0], 4),
        recall=round(scores[1], 4),
        f1=round(scores[2], 4),
        task_type=scenario_task_level(scenario),
        specificity=scenario_specificity(scenario),
        **_spec_columns(spec),
        stage=stage,
        reason=reason[:300],
        disturbance=condition.disturbance,
        excluded=condition.excluded or bool(unreachable) or bool(lost) or met_at_start,
        recoveries=_recoveries(outcome),
        env_rounds=env_rounds,
        task_rounds=task_rounds,
        plan_tries=plan_review.tries,
        feedback_kinds=",".join(plan_review.kinds),
        user=spec.user,
        wall_time_s=round(wall_s, 3),
    )
    files.json("trial.json", {**row.model_dump(), "sim_time_s": sim_s})
    return TrialRecord(row, wall_s, sim_s, reason, time.process_time() - cpu_started)


def _goal_lost(plan: TaskPlan, taken: set[str]) -> str:
    """Why the goal of the approved *plan* can no longer be reached after the objects of
    *taken* were taken away ("" when it can: every literal naming one has an alternative).
    A plan made for no Goal (a planner writing whole plans) counts as naming them."""
    if not taken:
        return ""
    from leracs.planning.goal import without_markers

    names = ", ".join(f'marker "{key}"' for key in sorted(taken))
    goal = plan.goal
    if goal is None:
        return f"{names} was taken away and the plan names no goal with alternatives"
    _, lost = without_markers(goal, taken)
    return f"the goal names {names}, which was taken away ({'; '.join(lost)})" if lost else ""


def _recoveries(outcome: Outcome | None) -> int:
    """Recoveries the session made during the execution (0 without a recovering session)."""
    return int(getattr(outcome, "recoveries", 0) or 0) if outcome is not None else 0


def _label_scores(rig: ConditionRig, session: Any) -> tuple[float, float, float]:
    """Labeling precision, recall, F1: the environment's labels grounded on the snapshot
    image (the ``marker`` segmenter) against the simulator's segmentation of that view."""
    from leracs.perception.metrics import ground_truth_masks, score_image
    from leracs.perception.segmenter import make_segmenter
    from leracs.sim.objects import segment_name

    frame = rig.last_frame
    if frame is None or session.environment is None:
        return 0.0, 0.0, 0.0
    world = rig.world
    labels = [str(o) for o in session.environment.objects]
    segments = make_segmenter("marker").segment(frame, labels)
    segmentation = world.render(frame.camera, "segmentation", frame.width, frame.height)
    by_name = {segment_name(s): s.entity for s in world.layout.objects if s.marker_id is not None}
    entities = {i: by_name[n] for i, n in world.segmentation_names().items() if n in by_name}
    scores = score_image(segments, ground_truth_masks(segmentation, entities))
    return float(scores.precision), float(scores.recall), float(scores.f1)


def _unapproved_reason(review: PlanReview) -> str:
    if not review.proposals:
        return "no plan was proposed"
    last = review.proposals[-1].judgement
    detail = f": {last.details[0]}" if last.details else ""
    return f"no plan was approved ({last.stage}{detail})"


def _environment_log(review: EnvironmentReview) -> dict[str, Any]:
    return {
        "success": review.success,
        "score": review.score,
        "rounds": [{"feedback": r.feedback, "reply": r.reply} for r in review.rounds],
        "environment": review.environment.to_thesis_dict(),
    }


def _plan_log(review: PlanReview) -> dict[str, Any]:
    return {
        "success": review.success,
        "score": review.score,
        "proposals": [
            {
                "stage": p.judgement.stage,
                "details": list(p.judgement.details),
                "feedback": p.feedback,
                "kind": p.kind,
                "steps": p.plan.task_cohesion.task_sequence if p.plan is not None else None,
            }
            for p in review.proposals
        ],
    }


def _spec_columns(spec: TrialSpec) -> dict[str, Any]:
    """The row's columns that the trial's spec sets."""
    return {
        "planner": spec.planner,
        "seed": spec.seed,
        "persona": spec.persona,
        "instruction": spec.instruction,
        "condition": spec.condition,
        "view": spec.view,
    }


def crashed_trial(spec: TrialSpec, cause: str) -> TrialRecord:
    """The row of a trial whose worker process died on every attempt (stage ``crash``)."""
    from leracs.experiments.scenarios import scenario as get_scenario

    scenario = get_scenario(spec.setting, spec.scenario)
    reason = f"the worker process died running this trial ({cause})"
    row = TrialResult(
        setting=spec.setting,
        scenario=spec.scenario,
        trial=spec.trial,
        tse=0.0,
        ei=0.0,
        tsg=0.0,
        exec_time_s=0.0,
        tries=1,
        precision=0.0,
        recall=0.0,
        f1=0.0,
        task_type=scenario_task_level(scenario),
        specificity=scenario_specificity(scenario),
        **_spec_columns(spec),
        stage="crash",
        reason=reason,
        excluded=False,
        recoveries=0,
    )
    TrialFiles(Path(spec.folder) if spec.folder else None).json("trial.json", row.model_dump())
    return TrialRecord(row, 0.0, 0.0, reason)
