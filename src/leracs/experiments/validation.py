"""The system-validation experiment in simulation (thesis Sec. 2.2.2-2.2.3, Tables 2-3).

One trial (:func:`run_trial`), in a fresh layout seeded from the run's seed, the setting,
the scenario and the trial number:

1. build the world and its simulated rig (FR3, cameras); take a frame with the chosen
   camera (the wrist camera from the low camera state, or the fixed top camera);
2. **EI**: the offline interpreter (``perception``: ArUco markers, colour, depth) gives
   the Environment; the labels are grounded on the image (the ``marker`` segmenter) and
   scored against the simulator's segmentation (precision, recall, F1); the
   :class:`~leracs.experiments.simulated_user.SimulatedUser` corrects the Environment
   against the ground truth, at most 4 rounds;
3. **TSG**: the planner plans the scenario's textual instruction (or a given one); the
   user approves a plan only when it passes the plan check and a dry run in a copy of
   the world (markers from the simulator's state: the plan is judged, not perception)
   reaches the scenario's goal; otherwise feedback, at most 4 rounds;
4. **TSE**: the approved plan runs on the world itself (``all_update()`` reads the
   markers through the camera, or from the simulator with ``markers="ground_truth"``),
   and the goal is evaluated on the final world.

``exec_time_s`` is the simulated time of that execution (seconds of robot motion, what
the real arm would take); the wall-clock time of the whole trial is ``wall_time_s``.
Per trial, the folder ``trials/<setting>-s<NN>-t<NN>[-p<persona>]`` under the output
folder holds the images, the environments, every proposed plan, the feedback and the
execution events.

The runner (:func:`run_validation`) writes one row per finished trial to
``results.csv`` (:func:`leracs.experiments.results.append_result`, synced), skips trials
whose row is already there, and runs the rest on an executor
(:mod:`leracs.experiments.executors`).
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import json
import os
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError, UsageError
from leracs.experiments.executors import SerialExecutor, TrialExecutor
from leracs.experiments.results import TrialResult, append_result, read_trials, write_results
from leracs.experiments.simulated_user import (
    MAX_FEEDBACK_ROUNDS,
    EnvironmentReview,
    PlanJudgement,
    PlanReview,
    SimulatedUser,
)

if TYPE_CHECKING:
    from leracs.experiments.scenarios import Scenario, WorldOutcome
    from leracs.planning.plan import TaskPlan
    from leracs.robot.executor import ExecutionResult
    from leracs.robot.markers import MarkerMap
    from leracs.scene.environment import Environment
    from leracs.session.sim_rig import SimRig
    from leracs.sim.world import World

#: Which of a scenario's predicates defines success: the textual instruction's (this
#: experiment) or the goal instruction's (instructions written from the goal, personas).
GoalKind = Literal["textual", "goal"]
GOAL_KINDS: tuple[str, ...] = ("textual", "goal")
CAMERAS = ("top", "wrist")
MARKER_SOURCES = ("perception", "ground_truth")
RESULTS_FILE = "results.csv"
RUN_FILE = "run.json"
TRIALS_DIR = "trials"
#: Columns of an instructions file (``persona`` is optional).
INSTRUCTION_COLUMNS = ("setting", "scenario", "instruction")


class ValidationError(LeracsError):
    """A validation run that cannot go on (an output folder of another run, a bad file)."""


# ---- what to run ----------------------------------------------------------------------
class TrialSpec(BaseModel):
    """Everything one trial needs; picklable, so it travels to worker processes."""

    model_config = ConfigDict(frozen=True)

    setting: str
    scenario: int = Field(ge=1)
    trial: int = Field(ge=1)
    seed: int = Field(ge=0, description="layout seed of this trial")
    instruction: str = Field(min_length=1)
    persona: str | None = None
    goal: GoalKind = "textual"
    planner: str = "symbolic"
    interpreter: str = "perception"
    camera: str = "top"
    markers: str = "perception"
    width: int = 640
    height: int = 480
    max_rounds: int = MAX_FEEDBACK_ROUNDS
    folder: str | None = Field(default=None, description="trial folder for images, plans, events; None: none")

    @property
    def key(self) -> tuple[str, int, int]:
        return (self.setting, self.scenario, self.trial)

    @property
    def label(self) -> str:
        persona = f" persona {self.persona}" if self.persona else ""
        return f"{self.setting} s{self.scenario} t{self.trial}{persona}"


class ValidationConfig(BaseModel):
    """A validation run: which trials, which planner and perception, how many rounds."""

    model_config = ConfigDict(frozen=True)

    settings: tuple[str, ...] = ("simple", "complex")
    scenarios: tuple[int, ...] | None = Field(default=None, description="None: every scenario of a setting")
    trials: int | None = Field(
        default=None, ge=1, description="trials per scenario, or per instruction of a file; None: 5, or 1 with a file"
    )
    planner: str = "symbolic"
    interpreter: str = Field(default="perception", description="interpreter registry name (leracs.session.interpret)")
    seed: int = Field(default=0, ge=0)
    instructions: Path | None = Field(default=None, description="TSV: setting, scenario, instruction[, persona]")
    camera: str = "top"
    markers: str = "perception"
    width: int = Field(default=640, ge=64, le=2048)
    height: int = Field(default=480, ge=48, le=2048)
    max_rounds: int = Field(default=MAX_FEEDBACK_ROUNDS, ge=0, le=8)
    save_files: bool = Field(default=True, description="write the per-trial folder")

    def identity(self) -> dict[str, Any]:
        """What must not change when a run is resumed in the same folder."""
        instructions = None
        if self.instructions is not None:
            instructions = hashlib.sha256(self.instructions.read_bytes()).hexdigest()[:16]
        return {
            "planner": self.planner,
            "interpreter": self.interpreter,
            "seed": self.seed,
            "instructions_sha256": instructions,
            "camera": self.camera,
            "markers": self.markers,
            "width": self.width,
            "height": self.height,
            "max_rounds": self.max_rounds,
        }


    @property
    def trials_each(self) -> int:
        """Trials per scenario (5 by default) or per instruction of a file (1 by default)."""
        if self.trials is not None:
            return self.trials
        return 1 if self.instructions is not None else 5


def trial_seed(seed: int, setting: str, scenario: int, trial: int) -> int:
    """The layout seed of one trial: stable across runs and machines, distinct per trial."""
    digest = hashlib.sha256(f"{seed}/{setting}/{scenario}/{trial}".encode()).digest()
    return int.from_bytes(digest[:4], "big") % 1_000_000


@dataclass(frozen=True)
class InstructionRow:
    """One row of an instructions file (1-based line number for messages)."""

    setting: str
    scenario: int
    instruction: str
    persona: str | None
    line: int


def read_instructions(path: Path) -> list[InstructionRow]:
    """Rows of a tab-separated file with columns setting, scenario, instruction[, persona]."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"cannot read instructions file {path}: {exc}") from None
    reader = csv.DictReader(text.splitlines(), delimiter="\t")
    header = [name.strip().lower() for name in reader.fieldnames or []]
    missing = [c for c in INSTRUCTION_COLUMNS if c not in header]
    if missing:
        raise UsageError(
            f"{path}: missing columns {', '.join(missing)}; an instructions file is tab-separated with "
            "columns setting, scenario, instruction and optionally persona"
        )
    rows: list[InstructionRow] = []
    for number, record in enumerate(reader, start=2):
        values = {(k or "").strip().lower(): (v or "").strip() for k, v in record.items()}
        if not any(values.values()):
            continue
        scenario_text = values.get("scenario", "")
        if not scenario_text.isdigit() or int(scenario_text) < 1:
            raise UsageError(f"{path}: line {number}: scenario must be a positive integer, got {scenario_text!r}")
        if not values.get("instruction"):
            raise UsageError(f"{path}: line {number}: the instruction is empty")
        rows.append(
            InstructionRow(
                setting=values["setting"].lower(),
                scenario=int(scenario_text),
                instruction=values["instruction"],
                persona=values.get("persona") or None,
                line=number,
            )
        )
    return rows


def trial_folder_name(setting: str, scenario: int, trial: int, persona: str | None = None) -> str:
    suffix = f"-p{persona}" if persona else ""
    return f"{setting}-s{scenario:02d}-t{trial:02d}{suffix}"


def plan_trials(config: ValidationConfig, out: Path | None = None) -> list[TrialSpec]:
    """The trials of *config*, in order; *out* is the run's folder (trial folders below it)."""
    from leracs.experiments.scenarios import scenario as get_scenario

    _check_choices(config)
    specs: list[TrialSpec] = []

    def add(setting: str, scenario: int, trial: int, instruction: str, persona: str | None, goal: GoalKind) -> None:
        folder = None
        if out is not None and config.save_files:
            folder = str(out / TRIALS_DIR / trial_folder_name(setting, scenario, trial, persona))
        specs.append(
            TrialSpec(
                setting=setting,
                scenario=scenario,
                trial=trial,
                seed=trial_seed(config.seed, setting, scenario, trial),
                instruction=instruction,
                persona=persona,
                goal=goal,
                planner=config.planner,
                interpreter=config.interpreter,
                camera=config.camera,
                markers=config.markers,
                width=config.width,
                height=config.height,
                max_rounds=config.max_rounds,
                folder=folder,
            )
        )

    if config.instructions is None:
        for setting in config.settings:
            for scenario in _scenario_ids(setting, config.scenarios):
                text = get_scenario(setting, scenario).textual_instruction
                for trial in range(1, config.trials_each + 1):
                    add(setting, scenario, trial, text, None, "textual")
        return specs

    rows = read_instructions(config.instructions)
    counts: dict[tuple[str, int], int] = {}
    for row in rows:
        if row.setting not in config.settings:
            continue
        if config.scenarios is not None and row.scenario not in config.scenarios:
            continue
        known = _scenario_ids(row.setting, None)
        if row.scenario not in known:
            raise UsageError(
                f"{config.instructions}: line {row.line}: {row.setting} has no scenario {row.scenario}; "
                f"scenarios: {', '.join(map(str, known))}"
            )
        index = counts.get((row.setting, row.scenario), 0)
        counts[(row.setting, row.scenario)] = index + 1
        each = config.trials_each
        for repeat in range(each):
            add(row.setting, row.scenario, index * each + repeat + 1, row.instruction, row.persona, "goal")
    return specs


def _check_choices(config: ValidationConfig) -> None:
    from leracs.planning.registry import planner_names
    from leracs.scene.settings import setting_names
    from leracs.session.interpret import INTERPRETERS

    for setting in config.settings:
        if setting not in setting_names():
            raise UsageError(f"unknown setting {setting!r}; choose from: {', '.join(setting_names())}")
    if not config.settings:
        raise UsageError("no settings given; choose from: simple, complex")
    if config.planner not in planner_names():
        raise UsageError(f"unknown planner {config.planner!r}; choose one of: {', '.join(planner_names())}")
    if config.interpreter not in INTERPRETERS.names():
        names = ", ".join(INTERPRETERS.names())
        raise UsageError(f"unknown interpreter {config.interpreter!r}; choose one of: {names}")
    if config.camera not in CAMERAS:
        raise UsageError(f"unknown camera {config.camera!r}; choose one of: {', '.join(CAMERAS)}")
    if config.markers not in MARKER_SOURCES:
        raise UsageError(f"unknown marker source {config.markers!r}; choose one of: {', '.join(MARKER_SOURCES)}")


def _scenario_ids(setting: str, wanted: Sequence[int] | None) -> list[int]:
    """The scenario numbers of *setting* (those in *wanted*); each must have a task type."""
    from leracs.experiments.scenarios import scenarios

    rows = scenarios(setting)
    untyped = [s.key for s in rows if s.task_type is None and (wanted is None or s.number in wanted)]
    if untyped:
        raise UsageError(
            f"scenario {', '.join(untyped)} has no thesis task type (a-e); the validation experiment runs "
            "the simple and complex settings"
        )
    known = sorted(s.number for s in rows)
    if wanted is None:
        return known
    unknown = [s for s in wanted if s not in known]
    if unknown:
        raise UsageError(
            f"{setting} has no scenario {', '.join(map(str, unknown))}; scenarios: {', '.join(map(str, known))}"
        )
    return [s for s in known if s in wanted]


# ---- one trial --------------------------------------------------------------------------
@dataclass
class TrialRecord:
    """A finished trial: its CSV row and what else the run reports."""

    result: TrialResult
    wall_s: float
    sim_s: float
    note: str = ""


@dataclass
class _Files:
    """Writes a trial's files into its folder (nothing when there is no folder)."""

    folder: Path | None

    def __post_init__(self) -> None:
        if self.folder is not None:
            self.folder.mkdir(parents=True, exist_ok=True)

    def text(self, name: str, content: str) -> None:
        if self.folder is not None:
            tmp = self.folder / f".{name}.tmp"
            tmp.write_text(content, encoding="utf-8")
            os.replace(tmp, self.folder / name)

    def json(self, name: str, data: Any) -> None:
        self.text(name, json.dumps(data, indent=2, default=str) + "\n")

    def image(self, name: str, rgb: np.ndarray) -> None:
        if self.folder is not None:
            from PIL import Image

            Image.fromarray(rgb).save(self.folder / name)


def _event_dict(event: Any) -> dict[str, Any]:
    return {
        "index": event.index,
        "total": event.total,
        "call": event.call,
        "status": str(event.status.value),
        "duration_s": round(float(event.duration_s), 4),
        "reason": event.reason,
        "message": event.message,
    }


#: How close (m) the TCP must be to the hand-over pose for a held object to count as handed over.
HAND_OVER_TOLERANCE_M = 0.05


def world_outcome(world: World, initial_positions_m: dict[str, tuple[float, float, float]]) -> WorldOutcome:
    """The scenario predicates' view of *world*: its ground-truth environment, the marker
    centres now (m, base frame) and at the start, and what is held out at the hand-over pose."""
    from leracs.experiments.scenarios import WorldOutcome, positions_of
    from leracs.robot.context import MotionConfig
    from leracs.robot.markers import GroundTruthMarkers

    world.forward()
    environment = world.ground_truth_environment()
    held = environment.held()
    handed = None
    if held is not None:
        tcp_m, _ = world.tcp_pose()
        gap_m = float(np.linalg.norm(tcp_m - np.asarray(MotionConfig().hand_over, float)))
        handed = held.marker_id if gap_m <= HAND_OVER_TOLERANCE_M else None
    return WorldOutcome(
        environment=environment,
        positions_m=positions_of(GroundTruthMarkers(world).markers()),
        initial_positions_m=initial_positions_m,
        handed=handed,
    )


class _GoalCheck:
    """A scenario predicate judged on a world, against the marker positions at the trial's start."""

    def __init__(self, predicate: Any, start: World) -> None:
        from leracs.experiments.scenarios import positions_of
        from leracs.robot.markers import GroundTruthMarkers

        self._predicate = predicate
        self._initial = positions_of(GroundTruthMarkers(start).markers())

    def __call__(self, world: World) -> tuple[bool, tuple[str, ...]]:
        verdict = self._predicate.check(world_outcome(world, self._initial))
        return bool(verdict.ok), (str(verdict.reason),)


def run_trial(spec: TrialSpec) -> TrialRecord:
    """Run one trial in simulation and score it (see the module doc)."""
    started = time.perf_counter()
    from leracs.experiments.scenarios import scenario as get_scenario
    from leracs.perception.metrics import ground_truth_masks, score_image
    from leracs.perception.segmenter import make_segmenter, overlay
    from leracs.planning.registry import make_planner
    from leracs.scene.settings import make_layout
    from leracs.session.interpret import INTERPRETERS
    from leracs.session.rig import RigConfig
    from leracs.session.sim_rig import SimRig
    from leracs.sim import World

    scenario = get_scenario(spec.setting, spec.scenario)
    predicate = scenario.textual_goal if spec.goal == "textual" else scenario.goal
    files = _Files(Path(spec.folder) if spec.folder else None)
    files.json("spec.json", spec.model_dump())
    config = RigConfig(spec.setting, spec.seed, spec.camera, spec.width, spec.height)
    world = World.from_layout(make_layout(spec.setting, spec.seed))
    rig = SimRig(world, config, markers=spec.markers)
    try:
        goal = _GoalCheck(predicate, world)
        # -- observe and interpret
        frame = rig.frame()
        interpreter = INTERPRETERS.create(spec.interpreter)
        observation = interpreter.observe(frame, rig)
        truth = rig.ground_truth()
        assert truth is not None  # a simulated rig knows its ground truth
        files.image("observation.png", frame.rgb)
        if "annotated" in observation.images:
            files.image("annotated.png", observation.images["annotated"])
        files.text("environment_interpreted.json", observation.environment.dumps() + "\n")
        files.text("environment_truth.json", truth.dumps() + "\n")

        # -- labeling: the interpreter's labels grounded on the image, against the simulator
        labels = [str(o) for o in observation.environment.objects]
        segments = make_segmenter("marker").segment(frame, labels)
        segmentation = world.render(spec.camera, "segmentation", spec.width, spec.height)
        scores = score_image(segments, ground_truth_masks(segmentation, _segment_entities(world)))
        files.image("labels.png", overlay(frame.rgb, segments))

        # -- EI: the user corrects the environment
        user = SimulatedUser(spec.max_rounds)
        env_review = user.review_environment(observation.environment, truth, _reviser(interpreter))
        environment = env_review.environment
        markers = observation.markers
        files.json("environment_feedback.json", _environment_log(env_review))

        # -- TSG: the user judges plans by a dry run in a copy of the world
        planner = make_planner(spec.planner)
        plans: list[TaskPlan] = []

        goal_text = scenario_goal_text(scenario, spec.goal)
        revise = getattr(planner, "revise", None)
        judged: dict[tuple[str, ...], PlanJudgement] = {}

        def propose(feedback: str | None) -> TaskPlan:
            if feedback is None:
                plan = planner.plan(spec.instruction, environment, markers)
            elif callable(revise):
                plan = revise(feedback, plans[-1] if plans else None, environment, markers)
            else:
                plan = planner.plan(rephrased(spec.instruction, goal_text), environment, markers)
            plans.append(plan)
            files.text(f"plan_{len(plans)}.json", plan.dumps() + "\n")
            return plan

        def judge(plan: TaskPlan) -> PlanJudgement:
            # The same steps from the same state run the same way: judge them once.
            steps = tuple(plan.task_cohesion.task_sequence)
            if steps not in judged or not steps:
                judged[steps] = _judge(plan, environment, markers, world, goal)
            return judged[steps]

        plan_review = user.review_plans(propose, judge, goal_text)
        files.json("plan_feedback.json", _plan_log(plan_review))

        # -- TSE: run the approved plan on the world itself
        tse, sim_s, note = 0.0, 0.0, _unapproved_note(plan_review)
        if plan_review.approved is not None:
            files.text("plan.json", plan_review.approved.dumps() + "\n")
            result, sim_s = _execute(plan_review.approved, environment, markers, rig)
            files.text("events.jsonl", "".join(json.dumps(_event_dict(e)) + "\n" for e in result.events))
            ok, reasons = goal(world)
            if not result.ok:
                failure = result.failure
                note = f"execution failed at {failure.call}: {failure.message}" if failure else "execution failed"
            elif not ok:
                note = "goal not met: " + "; ".join(reasons)
            else:
                tse, note = 1.0, ""
        files.image("final.png", world.render("top", "rgb", spec.width, spec.height))
        files.text("environment_final.json", world.ground_truth_environment().dumps() + "\n")
    finally:
        rig.close()

    env_rounds, task_rounds = len(env_review.rounds), plan_review.rounds
    wall_s = time.perf_counter() - started
    row = TrialResult(
        setting=spec.setting,
        scenario=spec.scenario,
        trial=spec.trial,
        tse=tse,
        ei=env_review.score,
        tsg=plan_review.score,
        exec_time_s=round(sim_s, 3),
        tries=1 + env_rounds + task_rounds,
        precision=round(scores.precision, 4),
        recall=round(scores.recall, 4),
        f1=round(scores.f1, 4),
        task_type=scenario_task_level(scenario),
        specificity=scenario_specificity(scenario),
        planner=spec.planner,
        seed=spec.seed,
        persona=spec.persona,
        instruction=spec.instruction,
        env_rounds=env_rounds,
        task_rounds=task_rounds,
        wall_time_s=round(wall_s, 3),
        note=note,
    )
    files.json("trial.json", {**row.model_dump(), "sim_time_s": sim_s})
    return TrialRecord(row, wall_s, sim_s, note)


def _unapproved_note(review: PlanReview) -> str:
    """Why no plan was approved: the last proposal's stage and first detail."""
    if not review.proposals:
        return "no plan was proposed"
    last = review.proposals[-1].judgement
    detail = f": {last.details[0]}" if last.details else ""
    return f"no plan was approved ({last.stage}{detail})"


def _segment_entities(world: World) -> dict[int, Any]:
    from leracs.sim.objects import segment_name

    by_name = {segment_name(spec): spec.entity for spec in world.layout.objects}
    return {i: by_name[name] for i, name in world.segmentation_names().items() if name in by_name}


def _reviser(interpreter: Any) -> Callable[[Environment, str], Environment]:
    """The interpreter's own ``revise(environment, feedback)``, else the rule-based corrections."""
    revise = getattr(interpreter, "revise", None)
    if callable(revise):
        return lambda environment, feedback: revise(environment, feedback)
    from leracs.session.corrections import revise_environment

    return lambda environment, feedback: revise_environment(environment, feedback).environment


def rephrased(instruction: str, goal_text: str) -> str:
    """What the user says again to a planner that cannot take feedback (no ``revise``): the
    goal in the scenario's words (the instruction itself when it is those words).

    The user's diagnosis ("the arm was blocked at step 10") is for planners that converse;
    a rule-based planner would read it as part of a new instruction.
    """
    return goal_text.strip() + "." if goal_text.strip() else instruction.strip()


def _judge(
    plan: TaskPlan, environment: Environment, markers: MarkerMap, world: World, goal: _GoalCheck
) -> PlanJudgement:
    """Check *plan*, dry-run it in a copy of *world*, and evaluate the goal there.

    The dry run reads markers from the simulator's state: it judges the plan, not
    perception (which the real execution afterwards puts to the test, in TSE).
    """
    from leracs.planning.check import check_plan
    from leracs.robot import ExecutionContext, Executor
    from leracs.robot.markers import GroundTruthMarkers
    from leracs.robot.mujoco_robot import MujocoRobot

    if plan.asks_user and not plan.task_cohesion.task_sequence:
        return PlanJudgement("question", (plan.question.strip(),))
    check = check_plan(plan, environment, markers=list(markers))
    if not check.ok:
        return PlanJudgement("check", tuple(str(issue) for issue in check.issues))
    copy = world.copy()
    try:
        start_s = copy.time_s
        result = Executor(ExecutionContext(MujocoRobot(copy), GroundTruthMarkers(copy))).run(list(check.calls))
        sim_s = copy.time_s - start_s
        if not result.ok:
            failure = result.failure
            detail = f"step {failure.index + 1} {failure.call}: {failure.message}" if failure else "a step failed"
            return PlanJudgement("dry_run", (detail,), sim_s)
        ok, reasons = goal(copy)
        if not ok:
            return PlanJudgement("goal", reasons or ("the goal does not hold",), sim_s)
        return PlanJudgement("approved", (), sim_s)
    finally:
        copy.close()


def _execute(
    plan: TaskPlan, environment: Environment, markers: MarkerMap, rig: SimRig
) -> tuple[ExecutionResult, float]:
    from leracs.planning.check import check_plan
    from leracs.robot import ExecutionContext, Executor

    calls = list(check_plan(plan, environment, markers=list(markers)).calls)
    start_s = rig.world.time_s
    result = Executor(ExecutionContext(rig.robot, rig.marker_source())).run(calls)
    return result, rig.world.time_s - start_s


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
                "dry_run_sim_s": round(p.judgement.sim_time_s, 3),
                "feedback": p.feedback,
                "steps": p.plan.task_cohesion.task_sequence if p.plan is not None else None,
            }
            for p in review.proposals
        ],
    }


# ---- scenario fields ----------------------------------------------------------------------
def scenario_goal_text(scenario: Scenario, goal: GoalKind) -> str:
    """What the user restates as the goal in feedback: the instruction that defines success."""
    text = scenario.textual_instruction if goal == "textual" else scenario.goal_instruction
    return text.strip().rstrip(".")


def scenario_task_level(scenario: Scenario) -> int:
    """The thesis's task level 1-5 of the scenario's task type (a.)-(e.)."""
    if scenario.task_type is None:
        raise UsageError(f"scenario {scenario.key} has no thesis task type (a-e)")
    return "abcde".index(scenario.task_type) + 1


def scenario_specificity(scenario: Scenario) -> Literal["general", "specific"]:
    """``general`` or ``specific`` (scene-specific), the results file's spelling."""
    return "general" if scenario.specificity == "general" else "specific"


# ---- the runner -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Progress:
    """One trial done: how many of how many, and its record or its error."""

    done: int
    total: int
    spec: TrialSpec
    record: TrialRecord | None = None
    error: str | None = None


@dataclass
class ValidationRun:
    """What a run did: the rows of the results file, the trials run now, skipped, failed."""

    results: Path
    rows: list[TrialResult]
    ran: list[TrialRecord] = field(default_factory=list)
    skipped: int = 0
    failed: list[tuple[TrialSpec, str]] = field(default_factory=list)
    wall_s: float = 0.0


@contextmanager
def _exclusive(out: Path) -> Iterator[None]:
    """Hold a lock on the output folder: one run writes to it at a time."""
    out.mkdir(parents=True, exist_ok=True)
    with (out / ".lock").open("w") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValidationError(f"another run is writing to {out}; wait for it or choose another --out") from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _check_identity(config: ValidationConfig, out: Path) -> None:
    path = out / RUN_FILE
    identity = config.identity()
    if path.is_file():
        try:
            stored = json.loads(path.read_text()).get("identity", {})
        except (OSError, json.JSONDecodeError):
            stored = {}
        changed = [k for k, v in identity.items() if k in stored and stored[k] != v]
        if changed and (out / RESULTS_FILE).is_file():
            what = ", ".join(f"{k} {stored[k]!r} -> {identity[k]!r}" for k in changed)
            raise ValidationError(
                f"{out} holds a run with other options ({what}); resume with the same options or choose another --out"
            )
    data = {"identity": identity, "config": json.loads(config.model_dump_json())}
    tmp = out / f".{RUN_FILE}.tmp"
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, path)


def _sort_key(settings: Sequence[str]) -> Callable[[TrialResult], tuple[int, str, int, int]]:
    order = {name: i for i, name in enumerate(settings)}
    return lambda r: (order.get(r.setting, len(order)), r.setting, r.scenario, r.trial)


def run_validation(
    config: ValidationConfig,
    out: Path,
    executor: TrialExecutor | None = None,
    on_progress: Callable[[Progress], None] | None = None,
    trial_fn: Callable[[TrialSpec], TrialRecord] = run_trial,
) -> ValidationRun:
    """Run the trials of *config* not yet in ``out/results.csv``; returns what happened.

    Each finished trial is appended (and synced) as soon as it returns, so an interrupt
    loses no finished row. A trial that raised is reported in ``failed`` and written
    nowhere: a rerun tries it again. When every trial is in the file it is rewritten
    sorted by setting, scenario and trial.
    """
    started = time.perf_counter()
    out = Path(out)
    results = out / RESULTS_FILE
    with _exclusive(out):
        _check_identity(config, out)
        specs = plan_trials(config, out)
        existing = read_trials(results) if results.is_file() else []
        done = {(r.setting, r.scenario, r.trial) for r in existing}
        todo = [s for s in specs if s.key not in done]
        run = ValidationRun(results, list(existing), skipped=len(specs) - len(todo))
        pool = executor or SerialExecutor()
        for finished, outcome in enumerate(pool.map_unordered(trial_fn, todo), start=1):
            if outcome.result is not None:
                append_result(outcome.result.result, results)
                run.rows.append(outcome.result.result)
                run.ran.append(outcome.result)
                event = Progress(finished, len(todo), outcome.item, record=outcome.result)
            else:
                run.failed.append((outcome.item, outcome.error or "unknown error"))
                event = Progress(finished, len(todo), outcome.item, error=outcome.error)
            if on_progress is not None:
                on_progress(event)
        wanted = {s.key for s in specs}
        if not run.failed and run.rows and wanted <= {(r.setting, r.scenario, r.trial) for r in run.rows}:
            run.rows.sort(key=_sort_key(config.settings))
            write_results(run.rows, results)
    run.wall_s = time.perf_counter() - started
    return run


# ---- the table printed at the end ---------------------------------------------------------
_TABLE_METRICS = (
    ("TSE", "tse", True),
    ("EI", "ei", True),
    ("TSG", "tsg", True),
    ("tries", "tries", False),
    ("precision", "precision", False),
    ("recall", "recall", False),
    ("F1", "f1", False),
)


def metrics_table(rows: Sequence[TrialResult], settings: Sequence[str] | None = None) -> str:
    """Means per setting: TSE, EI, TSG (in %), tries, precision, recall, F1, exec time (s)."""
    order = list(settings or [])
    order += sorted({r.setting for r in rows} - set(order))
    header = ["setting", "trials", *[name for name, _, _ in _TABLE_METRICS], "exec s"]
    lines = [header]
    for setting in order:
        group = [r for r in rows if r.setting == setting]
        if not group:
            continue
        cells = [setting, str(len(group))]
        for _, column, percent in _TABLE_METRICS:
            mean = sum(float(getattr(r, column)) for r in group) / len(group)
            cells.append(f"{100 * mean:.1f}%" if percent else f"{mean:.3f}" if column != "tries" else f"{mean:.2f}")
        cells.append(f"{sum(r.exec_time_s for r in group) / len(group):.1f}")
        lines.append(cells)
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join(
        "  ".join(_pad(cell, w, left=i == 0) for i, (cell, w) in enumerate(zip(line, widths, strict=True)))
        for line in lines
    )


def _pad(cell: str, width: int, *, left: bool) -> str:
    return cell.ljust(width) if left else cell.rjust(width)
