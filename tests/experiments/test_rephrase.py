"""The simulated user's answers and restatements: never the same text twice."""

from __future__ import annotations

import random

import pytest

from leracs.experiments.rephrase import rephrase
from leracs.experiments.scenarios import scenarios
from leracs.planning.corpus.judge import scene_of
from leracs.planning.goal import Goal, HandOver


@pytest.mark.parametrize("row", scenarios(), ids=lambda s: s.key)
def test_never_repeats_itself(row) -> None:
    env, _ = scene_of(row.setting)
    rng = random.Random(1)
    said = [row.goal_instruction]
    for _ in range(12):
        text = rephrase(row.goal_instruction, "What should I do?", said, env, rng, goal=row.goal)
        assert text and text not in said
        said.append(text)


def test_answers_which_question_with_a_marker_the_goal_allows() -> None:
    env, _ = scene_of("simple")
    question = 'which one do you mean by "the block": the red cube (marker 3) or the blue cube (marker 4)?'
    goal = Goal(literals=[HandOver(object=["4"])])
    text = rephrase("Give me the blue block", question, ["Give me the block"], env, random.Random(0), goal=goal)
    assert text.startswith("I mean the blue block (marker 4)")


def test_a_which_question_where_any_will_do_gets_the_goal_with_marker_ids() -> None:
    env, _ = scene_of("simple")
    question = 'which one do you mean by "the block": the red cube (marker 3) or the blue cube (marker 4)?'
    row = scenarios("simple")[1]
    text = rephrase(row.goal_instruction, question, [row.goal_instruction], env, random.Random(0), goal=row.goal)
    assert "(marker 3)" in text and "(marker 4)" in text


def test_without_a_structured_goal_rewords_the_goal_text() -> None:
    env, _ = scene_of("simple")
    said = ["The robot needs to hand you the red block."]
    first = rephrase(said[0], "What should I do?", said, env, random.Random(0))
    assert "give me the red block" in first.lower()
    second = rephrase(said[0], "What should I do?", [*said, first], env, random.Random(0))
    assert second not in (first, said[0])
