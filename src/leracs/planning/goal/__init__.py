"""The goal planner (LLM+P): a chat model fills the typed Goal, the symbolic planner plans it."""

from leracs.planning.goal.planner import DEFAULT_ORDER, ORDERS, GoalPlanner, GoalTrace, goal_planner
from leracs.planning.goal.prompting import GoalExample, corpus_examples, pick_examples, reply_schema

__all__ = [
    "DEFAULT_ORDER",
    "ORDERS",
    "GoalExample",
    "GoalPlanner",
    "GoalTrace",
    "corpus_examples",
    "goal_planner",
    "pick_examples",
    "reply_schema",
]
