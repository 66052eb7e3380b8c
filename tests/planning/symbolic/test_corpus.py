"""The offline planner on the instruction corpus's dev split (the test split is only for
``bench/language.py``), and the refusals and questions it must keep."""

from __future__ import annotations

from pathlib import Path

import pytest

from leracs.planning.corpus import load_corpus
from leracs.planning.corpus.judge import judge, reaches, same_goal, scene_of
from leracs.planning.goal import HandOver, Inside
from leracs.planning.symbolic import Goal, SymbolicPlanner, read_instruction

PLANNER = SymbolicPlanner()
#: Dev lines known to fail (one id a line; ``#`` starts a comment). Each other dev line is a
#: test of its own, so a phrasing that stops working is named, not hidden in a total.
KNOWN_DEV_FAILURES = frozenset(
    word
    for raw in (Path(__file__).parent / "dev_known_failures.txt").read_text("utf-8").splitlines()
    if (word := raw.split("#", 1)[0].strip())
)


def _right(line) -> bool:  # type: ignore[no-untyped-def]
    env, markers = scene_of(line.setting, line.seed)
    plan = PLANNER.plan(line.instruction, env, markers)
    return judge(line.goal, read_instruction(line.instruction, env, markers).goal, plan, markers)


def test_corpus_is_split_and_large_enough() -> None:
    dev, test, fresh = load_corpus("dev"), load_corpus("test"), load_corpus("fresh")
    assert len(dev) + len(test) >= 600 and len(test) >= 200 and len(fresh) >= 150
    ids = [line.id for line in (*dev, *test, *fresh)]
    assert len(ids) == len(set(ids))
    texts = {" ".join(line.instruction.lower().split()) for line in (*dev, *test)}
    assert not any(" ".join(line.instruction.lower().split()) in texts for line in fresh)
    assert {line.setting for line in dev} == {"simple", "complex", "fuse_rack"}


def test_known_failures_are_dev_lines() -> None:
    assert KNOWN_DEV_FAILURES.issubset(line.id for line in load_corpus("dev"))


@pytest.mark.parametrize("line", [x for x in load_corpus("dev") if x.id not in KNOWN_DEV_FAILURES], ids=lambda x: x.id)
def test_dev_line_stays_right(line) -> None:  # type: ignore[no-untyped-def]
    assert _right(line), f"{line.id} {line.instruction!r} no longer reaches its goal"


@pytest.mark.parametrize(
    "line", [x for x in load_corpus("dev") if x.expects_question and x.id not in KNOWN_DEV_FAILURES], ids=lambda x: x.id
)
def test_dev_lines_that_must_ask(line) -> None:  # type: ignore[no-untyped-def]
    env, markers = scene_of(line.setting, line.seed)
    plan = PLANNER.plan(line.instruction, env, markers)
    assert plan.question and not plan.task_cohesion.task_sequence


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("Crush the red cube.", "crush"),
        ("Paint the blue block red.", "paint"),
        ("Throw the blue cube across the room.", "throw"),
        ("Give me the green block.", "green"),
        ("Give me the block.", "which one"),
    ],
)
def test_refusals_and_ambiguity_questions_quote_the_part(text: str, words: str) -> None:
    env, markers = scene_of("simple")
    plan = PLANNER.plan(text, env, markers)
    assert not plan.task_cohesion.task_sequence
    assert words in plan.question.lower()


def test_an_unknown_reference_names_what_is_on_the_table() -> None:
    env, markers = scene_of("simple")
    plan = PLANNER.plan("Put the purple pyramid in the blue case.", env, markers)
    assert not plan.task_cohesion.task_sequence
    assert "red cube" in plan.question and "blue case" in plan.question


def test_never_an_empty_plan_without_a_question() -> None:
    env, markers = scene_of("complex")
    for text in ("hmm", "do the thing", "The weather is nice today.", "red", "Dance for me."):
        plan = PLANNER.plan(text, env, markers)
        assert plan.task_cohesion.task_sequence or plan.question.strip()


def test_shove_to_where_another_stands_is_a_push_not_a_hand_over() -> None:
    env, markers = scene_of("simple")
    plan = PLANNER.plan("Shove the blue cube over to where the red cube is.", env, markers)
    steps = plan.task_cohesion.task_sequence
    assert any(s.startswith("push") for s in steps) and not any("hand_over" in s for s in steps)


def test_judge_by_goal_or_by_outcome() -> None:
    env, markers = scene_of("simple")
    expected = Goal(literals=[Inside(object=["3", "4"], container=["1", "2"])])
    plan = PLANNER.plan("Put the red cube in the blue case.", env, markers)
    assert reaches(expected, plan, markers)
    assert not reaches(Goal(literals=[HandOver(object=["3"])]), plan, markers)
    assert same_goal(expected, Goal(literals=[Inside(object=["4", "3"], container=["2", "1"])]))
