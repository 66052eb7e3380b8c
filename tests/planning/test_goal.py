"""The goal model and its JSON schema (the LLM+P wire format)."""

from __future__ import annotations

import json

import pytest
from pydantic import ValidationError

from leracs.planning.goal import HandOver, Inside, Push
from leracs.planning.symbolic import Goal, GoalError, goal_json_schema, goal_problems, parse_goal
from tests.planning.symbolic.helpers import scene

SIMPLE, _ = scene("simple", 0)


def test_schema_lists_every_literal_type_and_forbids_extra_keys() -> None:
    schema = goal_json_schema()
    text = json.dumps(schema)
    for name in (
        "hand_over",
        "hold",
        "inside",
        "on_top",
        "on_table",
        "at_position_of",
        "push",
        "push_toward",
        "drawer_open",
    ):
        assert f'"{name}"' in text, name
    assert schema["additionalProperties"] is False
    inside = schema["$defs"]["Inside"]
    assert inside["additionalProperties"] is False
    assert inside["required"] == ["type", "object", "container"]


def test_a_filled_goal_reads_back() -> None:
    data = {
        "literals": [
            {"type": "inside", "object": "3", "container": ["2", "1"]},
            {"type": "hand_over", "object": 4},
            {"type": "push", "object": "3", "directions": ["left", "left"]},
        ],
        "summary": "sort and hand over",
    }
    goal = Goal.model_validate_json(json.dumps(data))
    assert goal.literals[0] == Inside(object=["3"], container=["2", "1"])
    assert goal.literals[1] == HandOver(object=["4"])
    assert isinstance(goal.literals[2], Push)
    assert goal.marker_ids() == ["3", "2", "1", "4"]


@pytest.mark.parametrize(
    "literal",
    [
        {"type": "crush", "object": "3"},
        {"type": "inside", "object": "3"},
        {"type": "inside", "object": "red cube", "container": "2"},
        {"type": "push", "object": "3", "directions": ["up"]},
        {"type": "hand_over", "object": "3", "speed": "fast"},
        {"type": "push_toward", "object": "3", "target": "4", "fraction": 1.5},
    ],
)
def test_malformed_literals_are_refused(literal: dict) -> None:  # type: ignore[type-arg]
    with pytest.raises(ValidationError):
        Goal.model_validate({"literals": [literal]})
    with pytest.raises(GoalError, match=r"not a goal: literals\.0") as caught:
        parse_goal({"literals": [literal]})
    assert "\n" not in str(caught.value)


def test_goal_problems_name_unknown_markers_and_wrong_kinds() -> None:
    goal = Goal.model_validate(
        {
            "literals": [
                {"type": "inside", "object": "9", "container": "2"},
                {"type": "inside", "object": "3", "container": "4"},
                {"type": "hand_over", "object": "2"},
                {"type": "drawer_open", "holder": "1"},
            ]
        }
    )
    problems = goal_problems(goal, SIMPLE)
    assert len(problems) == 4
    assert 'no object has marker "9"' in problems[0]
    assert "is not a container" in problems[1]
    assert "cannot be moved" in problems[2]
    assert "only fuse holders open" in problems[3]
    assert goal_problems(Goal.model_validate({"literals": [{"type": "hand_over", "object": "3"}]}), SIMPLE) == []
