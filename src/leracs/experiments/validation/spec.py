"""What a validation run runs: its trials, their seeds, the instructions file, the choices.

A run is settings x scenarios x trials (thesis Sec. 2.2.3), repeated under each named
condition (:mod:`leracs.experiments.conditions`). Each trial's layout seed derives from
the run seed, the setting, the scenario and the trial number; the run seed is drawn fresh
unless one is given (:func:`fresh_seed`), so no one tunes on the trials that measure.
"""

from __future__ import annotations

import csv
import hashlib
import secrets
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError, UsageError
from leracs.experiments.simulated_user import MAX_FEEDBACK_ROUNDS

if TYPE_CHECKING:
    from leracs.experiments.scenarios import Scenario

#: Which of a scenario's predicates defines success: the textual instruction's (this
#: experiment) or the goal instruction's (instructions written from the goal, personas).
GoalKind = Literal["textual", "goal"]
GOAL_KINDS: tuple[str, ...] = ("textual", "goal")
#: How the simulated user gives feedback on a plan: short answers and edits, falling back to
#: the whole goal after two (``human``), or the whole goal every time (``restating``).
UserKind = Literal["human", "restating"]
USER_KINDS: tuple[str, ...] = ("human", "restating")
#: Viewpoints: the wrist camera at the low camera state (the thesis's, the default), the
#: wrist view fused with the fixed top camera, or the top camera alone.
VIEWS: tuple[str, ...] = ("wrist", "fused", "top")
DEFAULT_VIEW = "wrist"
MARKER_SOURCES = ("perception", "ground_truth")
RESULTS_FILE = "results.csv"
RUN_FILE = "run.json"
TRIALS_DIR = "trials"
#: Columns of an instructions file (``persona`` is optional).
INSTRUCTION_COLUMNS = ("setting", "scenario", "instruction")


class ValidationError(LeracsError):
    """A validation run that cannot go on (an output folder of another run, a bad file)."""


# ---- what to run ----------------------------------------------------------------------
#: The perception interpreter's object catalogue in a trial.
OBJECTS_HELP = (
    "object catalogue (a JSON/YAML file or a packaged name: thesis, tabletop, fuse_rack); None: the "
    "setting's own, as a deployment at that table would give it (tabletop for simple and complex, "
    "fuse_rack for the fuse rack)"
)
#: The catalogue a setting's table is deployed with when the run names none.
SETTING_CATALOGUES = {"simple": "tabletop", "complex": "tabletop", "fuse_rack": "fuse_rack"}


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
    view: str = DEFAULT_VIEW
    markers: str = "perception"
    objects: str | None = Field(default=None, description=OBJECTS_HELP)
    condition: str = "clean"
    recovery: bool = True
    width: int = 640
    height: int = 480
    max_rounds: int = MAX_FEEDBACK_ROUNDS
    user: UserKind = "human"
    folder: str | None = Field(default=None, description="trial folder for images, plans, events; None: none")

    @property
    def key(self) -> tuple[str, str, int, int]:
        return (self.condition, self.setting, self.scenario, self.trial)

    @property
    def camera(self) -> str:
        """The snapshot camera of the view."""
        return "top" if self.view == "top" else "wrist"

    @property
    def label(self) -> str:
        persona = f" persona {self.persona}" if self.persona else ""
        return f"{self.condition} {self.setting} s{self.scenario} t{self.trial}{persona}"


#: The trial fields that a run sets once for all its trials (same name in ValidationConfig).
RUN_WIDE_FIELDS = (
    "planner", "interpreter", "view", "markers", "objects", "recovery", "width", "height", "max_rounds", "user"
)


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
    seed: int | None = Field(default=None, ge=0, description="run seed; None: drawn fresh (see fresh_seed)")
    instructions: Path | None = Field(default=None, description="TSV: setting, scenario, instruction[, persona]")
    view: str = DEFAULT_VIEW
    markers: str = "perception"
    objects: str | None = Field(default=None, description=OBJECTS_HELP)
    conditions: tuple[str, ...] = ("clean",)
    recovery: bool = Field(default=True, description="recover from a disturbed execution (at most 2 times)")
    width: int = Field(default=640, ge=64, le=2048)
    height: int = Field(default=480, ge=48, le=2048)
    max_rounds: int = Field(default=MAX_FEEDBACK_ROUNDS, ge=0, le=8)
    user: UserKind = Field(default="human", description="the simulated user's feedback: human or restating")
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
            "view": self.view,
            "markers": self.markers,
            "objects": self.objects,
            "recovery": self.recovery,
            "width": self.width,
            "height": self.height,
            "max_rounds": self.max_rounds,
            "user": self.user,
        }


    @property
    def trials_each(self) -> int:
        """Trials per scenario (5 by default) or per instruction of a file (1 by default)."""
        if self.trials is not None:
            return self.trials
        return 1 if self.instructions is not None else 5


def fresh_seed() -> int:
    """A run seed no one has seen (and so no one tuned on).

    Run seed 0 is not held out: a detector parameter in :mod:`leracs.perception.markers`
    was chosen on ``make_layout("complex", 302819)``, the layout of trial complex/1/1 of
    run seed 0 (``trial_seed(0, "complex", 1, 1)``). The ranges of the conditions are the
    issue's (real-camera and hand-eye calibration figures), not tuned on any trial.
    """
    return secrets.randbelow(1_000_000_000)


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


def trial_folder_name(
    setting: str, scenario: int, trial: int, persona: str | None = None, condition: str = "clean"
) -> str:
    suffix = f"-p{persona}" if persona else ""
    return f"{condition}/{setting}-s{scenario:02d}-t{trial:02d}{suffix}"


def plan_trials(config: ValidationConfig, out: Path | None = None) -> list[TrialSpec]:
    """The trials of *config*, in order; *out* is the run's folder (trial folders below it)."""
    from leracs.experiments.scenarios import scenario as get_scenario

    _check_choices(config)
    if config.seed is None:
        raise UsageError("the run seed is not set; draw one with fresh_seed() or give --seed")
    run_seed = config.seed
    specs: list[TrialSpec] = []
    condition = "clean"

    def add(setting: str, scenario: int, trial: int, instruction: str, persona: str | None, goal: GoalKind) -> None:
        # *condition* is the one of the loop below: each runs the whole trial set.
        folder = None
        if out is not None and config.save_files:
            folder = str(out / TRIALS_DIR / trial_folder_name(setting, scenario, trial, persona, condition))
        specs.append(
            TrialSpec(
                setting=setting,
                scenario=scenario,
                trial=trial,
                seed=trial_seed(run_seed, setting, scenario, trial),
                instruction=instruction,
                persona=persona,
                goal=goal,
                condition=condition,
                folder=folder,
                **config.model_dump(include=set(RUN_WIDE_FIELDS)),
            )
        )

    rows = [] if config.instructions is None else read_instructions(config.instructions)
    for condition in config.conditions:  # noqa: B007 (read by add())
        if config.instructions is None:
            for setting in config.settings:
                for scenario in _scenario_ids(setting, config.scenarios):
                    text = get_scenario(setting, scenario).textual_instruction
                    for trial in range(1, config.trials_each + 1):
                        add(setting, scenario, trial, text, None, "textual")
        else:
            _add_rows(config, rows, add)
    return specs


def _add_rows(config: ValidationConfig, rows: list[InstructionRow], add: Any) -> None:
    counts: dict[tuple[str, int], int] = {}
    for row in rows:
        if row.setting not in config.settings:
            continue
        if config.scenarios is not None and row.scenario not in config.scenarios:
            continue
        known = _scenario_ids(row.setting, None, typed=False)  # a goal to reach needs no task type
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
    from leracs.experiments.conditions import check_condition

    if config.view not in VIEWS:
        raise UsageError(f"unknown view {config.view!r}; choose one of: {', '.join(VIEWS)}")
    if not config.conditions:
        raise UsageError("no conditions given; e.g. clean,sensor")
    for name in config.conditions:
        check_condition(name)
    if config.markers not in MARKER_SOURCES:
        raise UsageError(f"unknown marker source {config.markers!r}; choose one of: {', '.join(MARKER_SOURCES)}")
    if config.objects is not None:
        from leracs.perception.catalogue import catalogue_names, load_catalogue

        if config.objects not in catalogue_names() and not Path(config.objects).is_file():
            names = ", ".join(catalogue_names())
            raise UsageError(f"no object catalogue {config.objects!r}; give a JSON/YAML file or one of: {names}")
        load_catalogue(config.objects)  # a file that does not read fails here, not in every trial


def _scenario_ids(setting: str, wanted: Sequence[int] | None, typed: bool = True) -> list[int]:
    """The scenario numbers of *setting* (those in *wanted*); with *typed*, each must have a task type."""
    from leracs.experiments.scenarios import scenarios

    rows = scenarios(setting)
    untyped = [s.key for s in rows if typed and s.task_type is None and (wanted is None or s.number in wanted)]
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


# ---- scenario fields ----------------------------------------------------------------------
def scenario_goal_text(scenario: Scenario, goal: GoalKind) -> str:
    """What the user restates as the goal in feedback: the instruction that defines success."""
    text = scenario.textual_instruction if goal == "textual" else scenario.goal_instruction
    return text.strip().rstrip(".")


def scenario_task_level(scenario: Scenario) -> int:
    """The thesis's task level 1-5 of the scenario's task type (a.)-(e.); a scenario with no
    thesis type (the fuse rack, run only from an instructions file) counts as (e.): several goals."""
    if scenario.task_type is None:
        return 5
    return "abcde".index(scenario.task_type) + 1


def scenario_specificity(scenario: Scenario) -> Literal["general", "specific"]:
    """``general`` or ``specific`` (scene-specific), the results file's spelling."""
    return "general" if scenario.specificity == "general" else "specific"


