"""The system-validation experiment in simulation (thesis Sec. 2.2.2-2.2.3, Tables 2-3).

* :mod:`.spec` — what a run runs: trials, seeds, conditions, the instructions file;
* :mod:`.judge` — what the simulated user sees and how it judges a plan;
* :mod:`.trial` — one trial: a chat session driven by the simulated user;
* :mod:`.runner` — the resumable runner (local processes or Ray);
* :mod:`.summary` — the figures per condition.
"""

from __future__ import annotations

from leracs.experiments.validation.judge import GoalCheck, TableView, judge_plan, world_outcome
from leracs.experiments.validation.runner import Progress, ValidationRun, resolve_seed, row_key, run_validation
from leracs.experiments.validation.spec import (
    DEFAULT_VIEW,
    GOAL_KINDS,
    INSTRUCTION_COLUMNS,
    MARKER_SOURCES,
    RESULTS_FILE,
    RUN_FILE,
    TRIALS_DIR,
    USER_KINDS,
    VIEWS,
    GoalKind,
    InstructionRow,
    TrialSpec,
    UserKind,
    ValidationConfig,
    ValidationError,
    fresh_seed,
    plan_trials,
    read_instructions,
    scenario_goal_text,
    scenario_specificity,
    scenario_task_level,
    trial_folder_name,
    trial_seed,
)
from leracs.experiments.validation.summary import (
    ConditionSummary,
    conditions_table,
    feedback_kind_counts,
    metrics_table,
    name_value_lines,
    summarise,
)
from leracs.experiments.validation.trial import TrialRecord, run_trial

__all__ = [
    "DEFAULT_VIEW",
    "GOAL_KINDS",
    "INSTRUCTION_COLUMNS",
    "MARKER_SOURCES",
    "RESULTS_FILE",
    "RUN_FILE",
    "TRIALS_DIR",
    "USER_KINDS",
    "VIEWS",
    "ConditionSummary",
    "GoalCheck",
    "GoalKind",
    "InstructionRow",
    "Progress",
    "TableView",
    "TrialRecord",
    "TrialSpec",
    "UserKind",
    "ValidationConfig",
    "ValidationError",
    "ValidationRun",
    "conditions_table",
    "feedback_kind_counts",
    "fresh_seed",
    "judge_plan",
    "metrics_table",
    "name_value_lines",
    "plan_trials",
    "read_instructions",
    "resolve_seed",
    "row_key",
    "run_trial",
    "run_validation",
    "scenario_goal_text",
    "scenario_specificity",
    "scenario_task_level",
    "summarise",
    "trial_folder_name",
    "trial_seed",
    "world_outcome",
]
