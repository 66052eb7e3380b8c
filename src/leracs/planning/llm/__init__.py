"""The LLM planners: a chat model writes whole plans (``openai``, ``llamacpp``: the decomposer)
or fills the typed Goal that the symbolic planner plans (``goal``: LLM+P)."""

from leracs.planning.llm.goal_planner import DEFAULT_ORDER, ORDERS, GoalPlanner, GoalTrace, goal_planner
from leracs.planning.llm.goal_prompting import GoalExample, corpus_examples, pick_examples, reply_schema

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
