"""Plan feedback read as changes to the previous goal (SymbolicPlanner.revise), in the session too."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from leracs.planning.goal import Goal, HandOver, Inside, Intent, OnTop
from leracs.planning.plan import TaskPlan, plan_from_dict
from leracs.planning.symbolic import SymbolicPlanner
from leracs.planning.symbolic.goal_edits import failure_hints, revise_goal
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment
from leracs.session.chat import RevisingPlanner

from .helpers import scene
from .test_planner import assert_well_formed

SIMPLE = scene("simple", 0)
COMPLEX = scene("complex", 0)


def moves(plan: TaskPlan) -> list[str]:
    return [s for s in plan.task_cohesion.task_sequence if s.startswith(("pick", "place", "push", "hand_over"))]


def revised(instruction: str, *feedback: str, setting: tuple[Environment, MarkerMap] = SIMPLE) -> TaskPlan:
    planner = SymbolicPlanner()
    plan = planner.plan(instruction, *setting)
    for text in feedback:
        plan = planner.revise(text, plan, *setting)
    return plan


def test_the_symbolic_planner_takes_feedback_like_the_llm_planner() -> None:
    assert isinstance(SymbolicPlanner(), RevisingPlanner)


@pytest.mark.parametrize(
    "feedback",
    [
        "No, the blue block should end in the blue case",
        "the blue block belongs in the blue case",
        "put the blue block in the blue case instead",
        "use the blue case instead of the red case",
        "not the red case but the blue case",
        "the blue case, not the red case",
        "use marker 1",
    ],
)
def test_a_correction_replaces_the_destination_instead_of_adding_a_goal(feedback: str) -> None:
    plan = revised("Sort the blue block in the red case", feedback)
    assert_well_formed(plan)
    assert moves(plan) == ['pick("4")', 'place("1")'], feedback
    assert plan.question == ""
    assert "no longer: put the blue cube into the red case" in plan.instruction_summary


def test_swaps_additions_removals_and_answers() -> None:
    assert moves(revised("Give me the blue block", "I meant the red cube")) == ['pick("3")', "hand_over()"]
    assert moves(revised("Give me the blue block", "instead, put the red cube in the red case")) == [
        'pick("3")',
        'place("2")',
    ]
    both = revised("Put the red cube in the red case", "also put the blue cube in the blue case")
    assert moves(both) == ['pick("3")', 'place("2")', 'pick("4")', 'place("1")']
    assert moves(
        revised("Put the red cube in the red case and the blue cube in the blue case", "skip the blue block")
    ) == [
        'pick("3")',
        'place("2")',
    ]
    left = revised(
        "Put the red cube in the red case", "also put the blue cube in the blue case", "don't move the red cube"
    )
    assert moves(left) == ['pick("4")', 'place("1")']
    # The hand-over stays last, whatever comes "first".
    first = revised("Put the red cube in the red case", "first give me the blue cube")
    assert moves(first)[-1] == "hand_over()" and 'place("2")' in moves(first)
    # An answer to "which one do you mean by "the block"?" fills that phrase.
    assert moves(revised("Give me the block", "the red one")) == ['pick("3")', "hand_over()"]
    tower = revised(
        "Place the red block on top of the yellow rectangle.",
        "the red block should go on the green rectangle",
        setting=COMPLEX,
    )
    assert moves(tower) == ['pick("3")', 'place("0")']


def test_agreement_keeps_the_plan() -> None:
    env, markers = COMPLEX
    planner = SymbolicPlanner()
    plan = planner.plan("Push one of the blocks to the position of the other block.", env, markers)
    again = planner.revise("Yes, looks good, go ahead!", plan, env, markers)
    assert again.task_cohesion.task_sequence == plan.task_cohesion.task_sequence and again.question == ""


def test_feedback_it_cannot_apply_asks_and_keeps_nothing_half_done() -> None:
    plan = revised("Put the red cube in the red case", "use the green case")
    assert plan.task_cohesion.task_sequence == [] and "green case" in plan.question
    plan = revised("Put the red cube in the red case", "hmm, whatever")
    assert plan.task_cohesion.task_sequence == [] and plan.question


def test_revise_goal_is_a_change_of_the_previous_goal() -> None:
    env, markers = SIMPLE
    previous = Goal(literals=[Inside(object=["4"], container=["2"]), HandOver(object=["3"])])
    revision = revise_goal("no, the blue block should end in the blue case", previous, env, markers)
    assert revision.goal.literals == [Inside(object=["4"], container=["1"]), HandOver(object=["3"])]
    assert revision.changes == [
        "now: put the blue cube into the blue case",
        "no longer: put the blue cube into the red case",
    ]
    restated = revise_goal("After the plan, it was wrong. What I want: Stack the blocks.", previous, env, markers)
    assert restated.goal.literals == [OnTop(object=["3", "4"], support=["3", "4"])]


def test_a_reported_blocked_grasp_becomes_an_order() -> None:
    text = (
        'Trying the plan, it failed at step 5 pick("3"): the arm was blocked by the rectangle with marker "5" '
        "(23 mm off its path) during the move to (0.541, -0.177, 0.024) m. What I want: Sort the blocks in the "
        "cases by color and the rectangles in each a separate case."
    )
    assert failure_hints(text) == ({"3": frozenset({"5"})}, {})
    env, markers = COMPLEX
    planner = SymbolicPlanner()
    plan = planner.plan(
        "Sort the blocks in the cases by color and the rectangles in each a separate case", env, markers
    )
    again = planner.revise(text, plan, env, markers)
    assert_well_formed(again)
    steps = again.task_cohesion.task_sequence
    assert steps.index('pick("5")') < steps.index('pick("3")')


def test_the_same_plan_is_not_proposed_twice_when_another_way_exists() -> None:
    env, markers = COMPLEX
    planner = SymbolicPlanner()
    first = planner.plan("Push one of the blocks to the position of the other block.", env, markers)
    again = planner.revise(
        "What I want: Push one of the blocks to the position of the other block.", first, env, markers
    )
    assert_well_formed(again)
    assert again.task_cohesion.task_sequence != first.task_cohesion.task_sequence
    pushed = {c.args[0] for c in REGISTRY.parse_all(again.task_cohesion.task_sequence) if c.name == "push"}
    assert pushed and pushed != {
        c.args[0] for c in REGISTRY.parse_all(first.task_cohesion.task_sequence) if c.name == "push"
    }


def test_a_plan_from_another_process_keeps_its_goal() -> None:
    env, markers = SIMPLE
    plan = SymbolicPlanner().plan("Sort the blue block in the red case", env, markers)
    assert plan.goal is not None and plan.goal.literals == [Inside(object=["4"], container=["2"])]
    assert "intent" not in plan.to_thesis_dict() and "intent" not in plan.dumps()
    # Written as the thesis's JSON and the intent's JSON (as a session stores them), read back.
    assert plan.intent is not None
    stored = Intent.model_validate_json(plan.intent.model_dump_json())
    read_back = plan_from_dict(json.loads(plan.dumps())).with_intent(stored)
    fresh = SymbolicPlanner().revise("No, the blue block should end in the blue case", read_back, env, markers)
    assert moves(fresh) == ['pick("4")', 'place("1")']
    assert fresh.goal is not None and fresh.goal.literals == [Inside(object=["4"], container=["1"])]


def test_the_session_revises_the_symbolic_plan_with_the_feedback(tmp_path: Path) -> None:
    from leracs.session.service import ServiceConfig, SessionService
    from tests.session.fakes import FakeInterpreter, FakeRig

    service = SessionService(
        ServiceConfig(root=tmp_path, threaded=False, planner="symbolic"),
        rig=FakeRig(),
        planner_factory=lambda name: SymbolicPlanner(),
        interpreter=FakeInterpreter(),
    )
    try:
        session = service.create_session()
        session.snapshot()
        session.approve()
        session.instruction("Sort the blue block in the red case")
        assert session.plan is not None and 'place("2")' in session.plan.task_cohesion.task_sequence
        session.feedback("No, the blue block should end in the blue case")
        assert session.plan is not None and moves(session.plan) == ['pick("4")', 'place("1")']
        assert session.check_report is not None and session.check_report.summary.ok
    finally:
        service.close()
