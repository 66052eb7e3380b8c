"""The simulated user: environment corrections the offline interpreter can apply, plan
reviews with the thesis's penalty, and rounds that always add up to the tries."""

from __future__ import annotations

from collections.abc import Callable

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
from leracs.session.events import Role, Turn, TurnKind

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


class FakeChat:
    """The calls of a ChatSession the user makes; *revise* answers environment feedback,
    *propose(feedback)* gives the next plan (None: the planner failed)."""

    def __init__(
        self,
        environment: Environment | None = None,
        revise_with: Callable[[Environment, str], Environment] = revise,
        propose: Callable[[str | None], TaskPlan | None] | None = None,
    ) -> None:
        self.environment = environment
        self.plan: TaskPlan | None = None
        self.revise_with = revise_with
        self.propose = propose
        self.approvals = 0
        self.heard: list[str] = []
        self.instructions: list[str] = []
        self.reviewing = "environment"

    def _robot(self, text: str) -> list[Turn]:
        return [Turn(seq=1, role=Role.ROBOT, kind=TurnKind.TEXT, text=text, at=0.0)]

    def feedback(self, text: str) -> list[Turn]:
        self.heard.append(text)
        if self.reviewing == "environment":
            assert self.environment is not None
            try:
                self.environment = self.revise_with(self.environment, text)
            except LeracsError as exc:
                return self._robot(f"I could not apply that: {exc}")
            return self._robot("Changed.")
        return self._next(text)

    def _next(self, text: str | None) -> list[Turn]:
        assert self.propose is not None
        try:
            self.plan = self.propose(text)
        except LeracsError as exc:
            self.plan = None
            return self._robot(f"No plan: {exc}")
        return self._robot("Provide feedback")

    def approve(self) -> list[Turn]:
        self.approvals += 1
        self.reviewing = "plan"
        return []

    def instruction(self, text: str) -> list[Turn]:
        self.instructions.append(text)
        self.reviewing = "plan"
        return self._next(None if len(self.instructions) == 1 else text)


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
    chat = FakeChat(wrong)
    review = user.review_environment(chat, truth())
    assert review.success and chat.approvals == 1
    assert len(review.rounds) == 1
    assert review.score == 0.75
    assert environments_agree(review.environment, truth())
    assert review.rounds[0].feedback == chat.heard[0] == feedback
    assert review.rounds[0].reply == "Changed."


def test_correct_interpretation_scores_one_with_no_rounds() -> None:
    chat = FakeChat(truth())
    review = SimulatedUser().review_environment(chat, truth())
    assert review.success and review.rounds == [] and review.score == 1.0 and chat.approvals == 1


def test_an_interpreter_that_ignores_feedback_fails_after_four_rounds() -> None:
    calls: list[str] = []

    def stubborn(environment: Environment, feedback: str) -> Environment:
        calls.append(feedback)
        return environment

    chat = FakeChat(swapped_colours(), stubborn)
    review = SimulatedUser().review_environment(chat, truth())
    assert not review.success
    assert len(review.rounds) == MAX_FEEDBACK_ROUNDS == len(calls)
    assert review.score == 0.0
    assert chat.approvals == 1, "the trial goes on with what it has"


def test_errors_of_the_interpreter_count_as_rounds() -> None:
    def failing(environment: Environment, feedback: str) -> Environment:
        raise LeracsError("cannot read that")

    review = SimulatedUser(max_rounds=2).review_environment(FakeChat(swapped_colours(), failing), truth())
    assert not review.success
    assert [r.reply for r in review.rounds] == ["I could not apply that: cannot read that"] * 2


def test_an_unmarked_object_is_given_as_json() -> None:
    rail = Entity(name="fuse_rail")
    true_env = table_environment([rail, Entity(name="dummy_fuse", marker_id="2")], {})
    seen = table_environment([Entity(name="dummy_fuse", marker_id="2")], {})
    feedback = SimulatedUser().environment_feedback(seen, true_env)
    assert feedback.startswith("{")
    review = SimulatedUser().review_environment(FakeChat(seen), true_env)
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

    def judge(p: TaskPlan | None, error: str) -> PlanJudgement:
        assert p is not None
        return verdicts[len(p.task_cohesion.task_sequence)]

    chat = FakeChat(truth(), propose=propose)
    review = SimulatedUser().review_plans(chat, "sort it", judge, "Sort the blue block in the red case")
    assert review.success and review.approved is proposals[1] and chat.approvals == 1
    assert chat.instructions == ["sort it"]
    assert review.rounds == 1 and review.score == 0.75
    assert heard[0] is None
    assert heard[1] is not None
    assert "not inside a red case" in heard[1] and "What I want: Sort the blue block in the red case" in heard[1]
    assert review.proposals[0].feedback == heard[1]


def test_plan_review_gives_up_after_four_rounds() -> None:
    stages = ["planner", "question", "check", "symbolic", "goal"]
    seen: list[str] = []

    def propose(feedback: str | None) -> TaskPlan:
        if feedback is not None:
            seen.append(feedback)
        if len(seen) == 0:
            raise LeracsError("the planner crashed politely")
        return plan(["all_update()"] * len(seen))

    def judge(p: TaskPlan | None, error: str) -> PlanJudgement:
        if p is None:
            return PlanJudgement("planner", (error,))
        return PlanJudgement(stages[len(p.task_cohesion.task_sequence)], ("because",))  # type: ignore[arg-type]

    restated: list[tuple[str, int]] = []

    def rephrase(goal: str, attempt: int) -> str:
        restated.append((goal, attempt))
        return f"Please: {goal}"

    chat = FakeChat(truth(), propose=propose)
    review = SimulatedUser(rephrase=rephrase).review_plans(chat, "go", judge, "Give me the red block")
    assert not review.success and review.approved is None and chat.approvals == 0
    assert len(review.proposals) == MAX_FEEDBACK_ROUNDS + 1
    assert review.rounds == MAX_FEEDBACK_ROUNDS and review.score == 0.0
    assert [p.judgement.stage for p in review.proposals] == stages
    assert review.proposals[0].plan is None
    assert "the planner crashed politely" in review.proposals[0].judgement.details[0]
    # No plan: the goal is said anew, as a new instruction; a question is answered the same way.
    assert chat.instructions == ["go", "Please: Give me the red block"]
    assert seen[1] == "Please: Give me the red block"
    assert restated == [("Give me the red block", 0), ("Give me the red block", 1)]
    assert seen[2].startswith("Those steps are not robot actions: because")
    assert seen[3].startswith("That cannot work on this table: because")


@pytest.mark.parametrize(
    ("success", "rounds", "score"), [(True, 0, 1.0), (True, 3, 0.25), (True, 4, 0.0), (False, 1, 0.0)]
)
def test_review_score_is_the_thesis_penalty(success: bool, rounds: int, score: float) -> None:
    assert review_score(success, rounds) == score
