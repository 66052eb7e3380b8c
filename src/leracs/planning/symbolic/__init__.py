"""The offline planner (``symbolic``): instructions to verified plans with no LLM.

Language -> goal (:mod:`.language`, rules and a small lexicon), goal -> plan (:mod:`.pddl`,
unified-planning with pyperplan, plus push geometry from :mod:`.geometry` and room for the
hand from :mod:`.hand`), plan -> TaskPlan checked by the primitive registry's dry run
(:mod:`.planner`); feedback on a plan changes its goal (:mod:`.goal_edits`). An LLM can fill
the goal instead (:func:`goal_json_schema`, :func:`plan_from_goal`: the LLM+P pattern).
Importing this package is light; unified-planning is imported on the first plan.
"""

from leracs.planning.forward import markers_from_layout
from leracs.planning.goal import (
    Goal,
    GoalError,
    goal_json_schema,
    goal_problems,
    goal_response_format,
    parse_goal,
)
from leracs.planning.symbolic.goal_edits import revise_goal
from leracs.planning.symbolic.language import Understanding, read_instruction
from leracs.planning.symbolic.planner import (
    OfflinePlanError,
    SymbolicPlanner,
    UnseenMarkerError,
    plan_calls,
    plan_from_goal,
)
from leracs.planning.symbolic.repair import PlanHints

__all__ = [
    "Goal",
    "GoalError",
    "OfflinePlanError",
    "PlanHints",
    "SymbolicPlanner",
    "Understanding",
    "UnseenMarkerError",
    "goal_json_schema",
    "goal_problems",
    "goal_response_format",
    "markers_from_layout",
    "parse_goal",
    "plan_calls",
    "plan_from_goal",
    "read_instruction",
    "revise_goal",
]
