"""Planning: the model's task plans, how they are read, checked and asked for.

:mod:`leracs.planning.plan` holds the TaskPlan wire format (thesis App. 6.1.3), its
tolerant parser and the JSON schema handed to a model for structured output.
"""

from leracs.planning.plan import (
    PlanParseError,
    TaskCohesion,
    TaskPlan,
    parse_task_plan,
    plan_from_dict,
    task_plan_json_schema,
    task_plan_response_format,
    write_schemas,
)

__all__ = [
    "PlanParseError",
    "TaskCohesion",
    "TaskPlan",
    "parse_task_plan",
    "plan_from_dict",
    "task_plan_json_schema",
    "task_plan_response_format",
    "write_schemas",
]
