"""The simulated user: environment corrections the offline interpreter can apply, plan
reviews with the thesis's penalty, and rounds that always add up to the tries."""

from __future__ import annotations

import pytest

from leracs.errors import LeracsError
from leracs.experiments.simulated_user import (
    MAX_FEEDBACK_ROUNDS,
    PlanJudgement,
    SimulatedUser,
    environment_corrections,
    environments_agree,
    review_score,
)
from leracs.planning.plan import TaskPlan
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment, table_environment
from leracs.session.corrections import revise_environment

RED_CUBE = Entity(name="red_cube", marker_id="3")
BLUE_CUBE = Entity(name="blue_cube", marker_id="4")
RED_CASE = Entity(name="red_case", marker_id="2")
BLUE_CASE = Entity(name="blue_case", marker_id="1")
YELLOW = Entity(name="yellow_rectangle", marker_id="5")
GREEN = Entity(name="green_rectangle", marker_id="0")


def truth() -> Environment:
    """Complex setting: the red cube in the red case, the yellow rectangle on the blue cube."""
    return table_environment(
        [RED_CUBE, BLUE_CUBE, RED_CASE, BLUE_CASE, YELLOW, GREEN],
        {RED_CUBE: State.inside(RED_CASE), YELLOW: State.on(BLUE_CUBE)},
    )


def revise(environment: Environment, feedback: str) -> Environment:
    return revise_environment(environment, feedback).environment


def swapped_colours() -> Environment:
    """Cubes' colours swapped, a case confused for a cube, the green rectangle missed,
    a phantom marker, the red cube's state wrong."""
    mixed = [
        Entity(name="blue_cube", marker_id="3"),
        Entity(name="red_cube", marker_id="4"),
        RED_CASE,
        Entity(name="blue_cube", marker_id="1"),
        YELLOW,
        Entity(name="white_cube", marker_id="7"),
    ]
    return table_environment(mixed, {YELLOW: State.on(Entity(name="red_cube", marker_id="4"))})


def test_agreeing_environments_need_no_feedback() -> None:
    env = truth()
    assert environments_agree(env, env)
    assert environment_corrections(env, env) == []
    assert SimulatedUser().environment_feedback(env, env) == ""
    # A block "on" a case is the thesis's way of writing "inside" it: the same place.
    written_on = env.with_states({RED_CUBE: State.on(RED_CASE)})
    assert environments_agree(written_on, env)
    moved = env.with_states({RED_CUBE: State.on(Entity(name="table"))})
    assert not environments_agree(moved, env)


def test_feedback_fixes_every_kind_of_error_in_one_round() -> None:
    user = SimulatedUser()
    wrong = swapped_colours()
    feedback = user.environment_feedback(wrong, truth())
    for words in ("marker 3 is the red cube", "marker 1 is the blue case", "there is no marker 7",
                  "there is also a green rectangle with marker 0", "the red cube (marker 3) is in the red case"):
        assert words in feedback
    review = user.review_environment(wrong, truth(), revise)
    assert review.success
    assert len(review.rounds) == 1
    assert review.score == 0.75
    assert environments_agree(review.environment, truth())
    # The reply records what changed, in the same words.
    assert "marker 3 is the red cube" in review.rounds[0].reply


def test_correct_interpretation_scores_one_with_no_rounds() -> None:
    review = SimulatedUser().review_environment(truth(), truth(), revise)
    assert review.success and review.rounds == [] and review.score == 1.0


def test_an_interpreter_that_ignores_feedback_fails_after_four_rounds() -> None:
    calls: list[str] = []

    def stubborn(environment: Environment, feedback: str) -> Environment:
        calls.append(feedback)
        return environment

    review = SimulatedUser().review_environment(swapped_colours(), truth(), stubborn)
    assert not review.success
    assert len(review.rounds) == MAX_FEEDBACK_ROUNDS == len(calls)
    assert review.score == 0.0
    assert all(r.reply == "nothing changed" for r in review.rounds)


def test_errors_of_the_interpreter_count_as_rounds() -> None:
    def failing(environment: Environment, feedback: str) -> Environment:
        raise LeracsError("cannot read that")

    review = SimulatedUser(max_rounds=2).review_environment(swapped_colours(), truth(), failing)
    assert not review.success
    assert [r.reply for r in review.rounds] == ["error: cannot read that"] * 2


def test_an_unmarked_object_is_given_as_json() -> None:
    rail = Entity(name="fuse_rail")
    true_env = table_environment([rail, Entity(name="dummy_fuse", marker_id="2")], {})
    seen = table_environment([Entity(name="dummy_fuse", marker_id="2")], {})
    feedback = SimulatedUser().environment_feedback(seen, true_env)
    assert feedback.startswith("{")
    review = SimulatedUser().review_environment(seen, true_env, revise)
    assert review.success and len(review.rounds) == 1


def plan(steps: list[str]) -> TaskPlan:
    env = truth()
    return TaskPlan.model_validate(
        {
            "task_cohesion": {"task_sequence": steps, "step_instructions": steps, "object_name": []},
            "environment_before": env.to_thesis_dict(),
            "environment_after": env.to_thesis_dict(),
            "instruction_summary": "test",
        }
    )


def test_plan_review_counts_feedback_rounds_and_passes_feedback_on() -> None:
    proposals = [plan(["all_update()"]), plan(["all_update()", "init_constraints()"])]
    verdicts = {1: PlanJudgement("goal", ("<blue_cube(marker_id:\"4\")> not inside a red case",)),
                2: PlanJudgement("approved")}
    heard: list[str | None] = []

    def propose(feedback: str | None) -> TaskPlan:
        heard.append(feedback)
        return proposals[len(heard) - 1]

    def judge(p: TaskPlan) -> PlanJudgement:
        return verdicts[len(p.task_cohesion.task_sequence)]

    review = SimulatedUser().review_plans(propose, judge, "Sort the blue block in the red case")
    assert review.success and review.approved is proposals[1]
    assert review.rounds == 1 and review.score == 0.75
    assert heard[0] is None
    assert heard[1] is not None
    assert "not inside a red case" in heard[1] and "Sort the blue block in the red case" in heard[1]
    assert review.proposals[0].feedback == heard[1]


def test_plan_review_gives_up_after_four_rounds() -> None:
    stages = ["planner", "question", "check", "dry_run", "goal"]
    seen: list[str] = []

    def propose(feedback: str | None) -> TaskPlan:
        if feedback is not None:
            seen.append(feedback)
        if len(seen) == 0:
            raise LeracsError("the planner crashed politely")
        return plan(["all_update()"] * len(seen))

    def judge(p: TaskPlan) -> PlanJudgement:
        return PlanJudgement(stages[len(p.task_cohesion.task_sequence)], ("because",))

    review = SimulatedUser().review_plans(propose, judge, "Give me the red block")
    assert not review.success and review.approved is None
    assert len(review.proposals) == MAX_FEEDBACK_ROUNDS + 1
    assert review.rounds == MAX_FEEDBACK_ROUNDS and review.score == 0.0
    assert [p.judgement.stage for p in review.proposals] == stages
    assert review.proposals[0].plan is None
    assert seen[0].startswith("I got no plan (the planner crashed politely)")
    assert seen[1].startswith("You asked: because")
    assert seen[2].startswith("The plan does not pass the check: because")
    assert seen[3].startswith("Trying the plan, it failed at because")


@pytest.mark.parametrize(
    ("success", "rounds", "score"), [(True, 0, 1.0), (True, 3, 0.25), (True, 4, 0.0), (False, 1, 0.0)]
)
def test_review_score_is_the_thesis_penalty(success: bool, rounds: int, score: float) -> None:
    assert review_score(success, rounds) == score
