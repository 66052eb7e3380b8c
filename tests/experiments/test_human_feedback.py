"""The human-like simulated user on the real ChatSession with the symbolic planner
(simple and complex settings, layout seed 0): one test per feedback move, a wrong first
plan corrected by a short edit, and the whole goal said only after two short moves."""

from __future__ import annotations

import random
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from leracs.experiments import scenarios as sc
from leracs.experiments.human_feedback import SHORT_KINDS, HumanFeedback, Outcome, feedback_phrases
from leracs.experiments.scenarios import positions_of, scenario
from leracs.experiments.simulated_user import SHORT_MOVES, PlanReview, SimulatedUser
from leracs.experiments.validation import TrialSpec, judge_plan
from leracs.experiments.validation.trial import human_user
from leracs.planning.plan import TaskPlan
from leracs.session.chat import ChatSession
from leracs.session.events import Turn
from leracs.session.machine import State
from tests.experiments.table_session import open_session, table_of

RED_CUBE, BLUE_CUBE = sc.Selector(kinds=["cube"], colour="red"), sc.Selector(kinds=["cube"], colour="blue")
RED_CASE, BLUE_CASE = sc.Selector(kinds=["case"], colour="red"), sc.Selector(kinds=["case"], colour="blue")
BLUE_INTO_RED = sc.Inside(object=BLUE_CUBE, container=RED_CASE)


class Table:
    """What the person sees of the table (as :class:`~leracs.experiments.validation.TableView`)."""

    def __init__(self, setting: str) -> None:
        self.environment, self.markers, _ = table_of(setting)
        self.positions_m = positions_of(self.markers)


@pytest.fixture
def chat(tmp_path: Path) -> Iterator[Any]:
    opened: list[Any] = []

    def make(setting: str = "simple") -> ChatSession:
        service, session, _ = open_session(tmp_path / f"s{len(opened)}", setting)
        opened.append(service)
        return session

    yield make
    for service in opened:
        service.close()


def review(session: ChatSession, setting: str, goal: Any, instruction: str, seed: int = 0) -> PlanReview:
    table = Table(setting)
    user = SimulatedUser(4, None, HumanFeedback(goal, table.environment, random.Random(seed)))
    return user.review_plans(session, instruction, lambda p, e: judge_plan(p, table, goal, e), "the goal")


def said(plan_review: PlanReview) -> list[tuple[str, str]]:
    return [(p.kind, p.feedback) for p in plan_review.proposals]


def is_short(text: str) -> bool:
    return len(text.split()) <= 9 and "want" not in text.lower()


def test_a_right_plan_is_approved_in_words(chat: Any) -> None:
    session = chat()
    result = review(session, "simple", BLUE_INTO_RED, "Put the blue block in the red case")
    assert result.success and result.tries == 1
    kind, text = said(result)[0]
    assert kind == "approve" and text in feedback_phrases()["approve"]
    assert session.machine.state is State.PLAN_APPROVED


def test_a_question_gets_a_short_answer(chat: Any) -> None:
    # "the case" is one of two: the robot asks which; the person names the red one.
    result = review(chat(), "simple", BLUE_INTO_RED, "Put the blue block in the case")
    assert result.proposals[0].judgement.stage == "question"
    kind, text = said(result)[0]
    assert kind == "answer" and is_short(text) and ("red" in text or "2" in text)
    assert result.success and result.tries == 2


def test_a_question_about_a_support_is_answered_with_the_wanted_one(chat: Any) -> None:
    goal = scenario("complex", 8).textual_goal  # the red block on the yellow rectangle
    result = review(chat("complex"), "complex", goal, "Put the red block on the rectangle")
    kind, text = said(result)[0]
    assert kind == "answer" and ("yellow" in text or "5" in text)
    assert result.success and result.tries == 2


def test_a_wrong_destination_gets_a_short_correction_not_a_restatement(chat: Any) -> None:
    result = review(chat(), "simple", BLUE_INTO_RED, "Put the blue block in the blue case")
    kind, text = said(result)[0]
    assert kind == "destination" and is_short(text) and "red case" in text
    assert result.success and result.tries == 2
    assert [k for k, _ in said(result)] == ["destination", "approve"]


def test_a_wrong_object_gets_the_other_one(chat: Any) -> None:
    result = review(chat(), "simple", BLUE_INTO_RED, "Put the red block in the red case", 1)
    kind, text = said(result)[0]
    assert kind == "object" and is_short(text) and ("blue" in text or "other" in text)
    assert result.success


def test_a_stack_the_wrong_way_round_is_turned(chat: Any) -> None:
    goal = sc.Tower(top=BLUE_CUBE, bottom=RED_CUBE)
    result = review(chat(), "simple", goal, "Put the red block on the blue block")
    assert said(result)[0][0] == "reverse"
    assert result.success and result.tries == 2


def test_a_missing_part_is_added(chat: Any) -> None:
    goal = sc.AllOf(
        parts=[sc.Inside(object=RED_CUBE, container=RED_CASE), sc.Inside(object=BLUE_CUBE, container=BLUE_CASE)]
    )
    result = review(chat(), "simple", goal, "Put the red block in the red case")
    kind, text = said(result)[0]
    assert kind == "add" and "blue" in text and is_short(text)
    assert result.success and result.tries == 2


def test_an_object_moved_for_nothing_is_left_where_it_is(chat: Any) -> None:
    # Sorted by colour, and nothing without a case of its colour in a case: the yellow
    # rectangle must stay out.
    goal = sc.SortedByColour(object=sc.Selector(kinds=["cube", "rectangle"]), container=sc.Selector(kinds=["case"]),
                             only=True)
    instruction = (
        "Put the red block in the red case, then the blue block in the blue case, "
        "then the yellow rectangle in the red case"
    )
    result = review(chat("complex"), "complex", goal, instruction)
    kinds = [kind for kind, _ in said(result)]
    assert kinds[0] == "remove" and "yellow rectangle" in said(result)[0][1] and is_short(said(result)[0][1])
    # Said again in other words while the plan still moves it.
    assert kinds[:SHORT_MOVES] == ["remove"] * SHORT_MOVES
    assert said(result)[0][1] != said(result)[1][1]


class SameWrongPlan:
    """A chat that shows the same wrong plan whatever is said (the planner misreads everything)."""

    def __init__(self, plan: TaskPlan) -> None:
        self.plan: TaskPlan | None = plan
        self.environment = None
        self.heard: list[str] = []

    def feedback(self, text: str) -> list[Turn]:
        self.heard.append(text)
        return []

    def approve(self) -> list[Turn]:
        return []

    def instruction(self, text: str) -> list[Turn]:
        return []


def test_the_whole_goal_is_said_only_after_two_short_moves(chat: Any) -> None:
    session = chat()
    session.instruction("Put the blue block in the blue case")
    assert session.plan is not None
    goal = BLUE_INTO_RED
    table = Table("simple")
    user = SimulatedUser(4, None, HumanFeedback(goal, table.environment, random.Random(0)))
    fake = SameWrongPlan(session.plan)
    goal_text = "Sort the blue block in the red case"
    result = user.review_plans(fake, "x", lambda p, e: judge_plan(p, table, goal, e), goal_text)
    assert result.kinds == ["destination"] * SHORT_MOVES + ["restate", "destination"]
    assert len(set(fake.heard[:SHORT_MOVES])) == SHORT_MOVES  # not the same words twice
    assert goal_text in fake.heard[SHORT_MOVES]
    assert not result.success and result.tries == 5


def test_no_short_move_for_a_goal_it_cannot_edit_means_restating() -> None:
    env, _, _ = table_of("simple")
    human = HumanFeedback(scenario("simple", 9).textual_goal, env, random.Random(0))  # push in place of: positions
    assert human.correction(Outcome(env)) is None


def test_the_restating_user_stays_selectable() -> None:
    spec = TrialSpec(setting="simple", scenario=1, trial=1, seed=3, instruction="Give me one of the blocks.")
    assert spec.user == "human"
    restating = spec.model_copy(update={"user": "restating"})
    assert human_user(restating, None, None) is None  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="human"):
        TrialSpec(setting="simple", scenario=1, trial=1, seed=3, instruction="x", user="robotic")  # type: ignore[arg-type]


def test_every_move_has_several_wordings() -> None:
    phrases = feedback_phrases()
    for kind in ("approve", "answer_object", "destination_inside", "object_named", "add", "remove"):
        assert len(set(phrases[kind])) >= 3, kind
    assert set(SHORT_KINDS) >= {"answer", "destination", "object", "add", "remove"}


def test_a_profile_persona_corrects_a_wrong_plan_in_a_few_words_then_restates() -> None:
    from leracs.experiments.personas.agent import PlanView, TrialBrief
    from leracs.experiments.personas.models import PersonaCategory
    from leracs.experiments.personas.profiles import ProfilePersona, profile_personas
    from leracs.scene.entities import State

    persona = next(p for p in profile_personas(5) if p.category is PersonaCategory.TECHNICIAN_EXPERT)
    agent = ProfilePersona(persona)
    agent.begin(TrialBrief("simple", 7, scenario("simple", 7).goal_instruction))
    truth, _, _ = table_of("simple")
    blue_cube, red_case = (next(o for o in truth.objects if o.name == n) for n in ("blue_cube", "red_case"))
    wrong = Outcome(truth.with_states({blue_cube: State.inside(red_case)}))  # wanted: into the blue case
    view = PlanView(text="", plan=None, approvable=True, question="", error="",
                    verdict=sc.Verdict(ok=False, reason="not in the blue case"), instruction="x", environment=truth,
                    goal=scenario("simple", 7).goal, truth=truth, outcome=wrong)
    replies = [agent.review_plan(view) for _ in range(SHORT_MOVES + 1)]
    assert [r.action for r in replies] == ["feedback"] * SHORT_MOVES + ["instruction"]
    assert all(is_short(r.text) and "blue case" in r.text for r in replies[:SHORT_MOVES])
    assert [r.kind for r in replies] == ["destination"] * SHORT_MOVES + ["restate"]


def test_the_report_gives_plan_tries_first_plan_accuracy_and_feedback_kinds() -> None:
    from leracs.experiments.results import TrialResult
    from leracs.experiments.validation import conditions_table, feedback_kind_counts, name_value_lines

    def row(trial: int, task_rounds: int, kinds: str, tsg: float) -> TrialResult:
        return TrialResult(setting="simple", scenario=1, trial=trial, tse=1.0, ei=1.0, tsg=tsg, exec_time_s=1.0,
                           tries=1 + task_rounds, precision=1.0, recall=1.0, f1=1.0, task_type=1, condition="clean",
                           stage="", task_rounds=task_rounds, plan_tries=1 + task_rounds, feedback_kinds=kinds)

    rows = [
        row(1, 0, "approve", 1.0),
        row(2, 1, "destination,approve", 0.75),
        row(3, 3, "object,object,restate,approve", 0.25),
        row(4, 0, "approve", 1.0),
    ]
    lines = name_value_lines(rows, ["clean"])
    assert "plan_tries_clean: 2.00" in lines and "first_plan_clean: 0.500" in lines
    assert feedback_kind_counts(rows, "clean") == {"approve": 4, "destination": 1, "object": 2, "restate": 1}
    table = conditions_table(rows, ["clean"])
    assert "plan tries" in table and "first plan" in table and "50.0%" in table
