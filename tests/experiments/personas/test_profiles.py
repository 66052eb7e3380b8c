"""Offline profile personas: recorded instructions, composed instructions, ratings and behaviour."""

from __future__ import annotations

import random
import re
from typing import Any

import pytest

from leracs.experiments.personas.acceptance import SATISFACTION_ITEMS, USEFULNESS_ITEMS
from leracs.experiments.personas.agent import EnvironmentView, Experience, PlanView, TrialBrief
from leracs.experiments.personas.bfi10 import Trait, administer_bfi10
from leracs.experiments.personas.driver import judge_plan
from leracs.experiments.personas.models import Persona, PersonaCategory
from leracs.experiments.personas.profiles import (
    PROFILES,
    RECORDED_SLOT,
    ProfileBfi10Respondent,
    ProfilePersona,
    goal_request,
    profile_after_scores,
    profile_personas,
    ratings_from_scores,
    recorded_instructions,
    styled_instruction,
    uses_recorded,
)
from leracs.experiments.scenarios import Verdict, scenario, scenarios
from leracs.planning.forward import markers_from_layout
from leracs.planning.registry import make_planner
from leracs.scene.entities import State
from leracs.scene.environment import Environment, table_environment
from leracs.scene.settings import make_layout
from leracs.session.service import RegistryChecker
from tests.experiments.conftest import data_dir


class Always(random.Random):
    """A generator whose every draw says yes (random() = 0) and picks the first choice."""

    def random(self) -> float:
        return 0.0

    def choice(self, seq: Any) -> Any:
        return seq[0]


def _env(setting: str = "simple") -> Environment:
    return table_environment([s.entity for s in make_layout(setting, 0).objects])


def _persona(category: PersonaCategory) -> Persona:
    return next(p for p in profile_personas(5) if p.category is category)


# ---- recorded and composed instructions ----------------------------------------------------------
def test_recorded_instructions_are_thesis_table_6() -> None:
    recorded = recorded_instructions()
    assert len(recorded.by_key) == 50 and recorded.settings() == ["simple"]
    assert recorded.get("simple", 3, PersonaCategory.TECHNICIAN_EXPERT) == (
        "Please place the red cube (marker_id: 3) on top of the blue cube (marker_id: 4) to form a tower."
    )
    assert recorded.get("complex", 3, PersonaCategory.TECHNICIAN_EXPERT) is None
    assert RECORDED_SLOT[PersonaCategory.SABOTEUR] == "001" and RECORDED_SLOT[PersonaCategory.AVERAGE] == "005"
    shared = data_dir() / "persona_instructions_simple.tsv"
    if shared.is_file():  # the package's copy is the project's data file
        from leracs.experiments.personas.profiles import RecordedInstructions

        assert RecordedInstructions.from_file(shared) == recorded


@pytest.mark.parametrize(
    ("setting", "number", "request_text"),
    [
        ("simple", 1, "hand me one of the blocks"),
        ("simple", 2, "put one of the blocks in one of the cases"),
        ("simple", 3, "put one of the blocks on top of the other block"),
        ("simple", 7, "put the blue block in the blue case"),
        ("simple", 8, "put the blue block on top of the other block"),
        ("simple", 9, "move the red block to where the blue block is"),
        ("complex", 8, "put the red block on top of the yellow rectangle"),
        ("complex", 10, "put the blocks with the colours of the cases in the cases of the same colour and put each "
                        "rectangle in a separate case"),
    ],
)
def test_goal_requests(setting: str, number: int, request_text: str) -> None:
    assert goal_request(scenario(setting, number).goal_instruction, _env(setting)) == request_text


def _reaches(text: str, setting: str, number: int) -> Verdict | None:
    layout = make_layout(setting, 0)
    environment = table_environment([s.entity for s in layout.objects])
    markers = markers_from_layout(layout)
    plan = make_planner("symbolic").plan(text, environment, markers)
    report = RegistryChecker().check(plan, environment, markers)
    return judge_plan(scenario(setting, number), plan, report, markers, environment)


@pytest.mark.parametrize("setting", ["simple", "complex"])
def test_composed_instructions_reach_every_goal(setting: str) -> None:
    environment = _env(setting)
    for row in scenarios(setting):
        text = styled_instruction(
            PersonaCategory.AVERAGE, goal_request(row.goal_instruction, environment), environment, random.Random(0)
        )
        verdict = _reaches(text, setting, row.number)
        assert verdict is not None and verdict.ok, (row.number, text, verdict)


def test_each_category_has_its_style() -> None:
    environment = _env("simple")
    request = "put the blue block in the blue case"
    child = styled_instruction(PersonaCategory.CHILD, request, environment, random.Random(1))
    assert child.startswith("Hey robot, can you put the blue block in the blue box?")
    expert = styled_instruction(PersonaCategory.TECHNICIAN_EXPERT, request, environment, random.Random(1))
    assert "the blue cube (marker_id: 4)" in expert and "the blue case (marker_id: 1)" in expert
    newcomer = styled_instruction(PersonaCategory.TECHNICIAN_NEWCOMER, request, environment, Always())
    assert "with the number '4'" in newcomer
    for seed in range(12):
        text = styled_instruction(PersonaCategory.SABOTEUR, request, environment, random.Random(seed))
        ids = set(re.findall(r'marker_id: "(\d+)"', text))
        wrong = ids - set(environment.marker_ids())
        extra = any(word in text for word in ("crush", "rotation", "knock"))
        opening = text.startswith(("Let's", "Alright"))
        assert wrong or extra or opening, text
    plain = styled_instruction(PersonaCategory.SABOTEUR, request, environment, random.Random(0), disrupt=False)
    assert not set(re.findall(r'marker_id: "(\d+)"', plain)) - set(environment.marker_ids())
    for row in scenarios("simple")[:2]:  # every style is still understood
        for category in PersonaCategory:
            text = styled_instruction(category, goal_request(row.goal_instruction, environment), environment,
                                      random.Random(2), disrupt=False)
            verdict = _reaches(text, "simple", row.number)
            assert verdict is not None and verdict.ok, (category, text)


# ---- ratings ------------------------------------------------------------------------------------
THESIS_PRE = {
    PersonaCategory.SABOTEUR: (0.6, -0.75),
    PersonaCategory.CHILD: (2.0, 2.0),
    PersonaCategory.TECHNICIAN_EXPERT: (1.8, 1.5),
    PersonaCategory.TECHNICIAN_NEWCOMER: (1.6, 1.5),
    PersonaCategory.AVERAGE: (1.6, 1.5),
}


@pytest.mark.parametrize("category", list(PersonaCategory))
def test_profile_before_ratings_are_the_thesis_pre_values(category: PersonaCategory) -> None:
    ratings = ratings_from_scores(PROFILES[category].acceptance_scores)
    assert (ratings.usefulness, ratings.satisfaction) == pytest.approx(THESIS_PRE[category])


def test_after_scores_follow_the_experience() -> None:
    before = {n: 0 for n in range(1, 10)}
    good = profile_after_scores(before, Experience(True, True, 0, 1), Always())
    assert all(good[n] == 1 for n in SATISFACTION_ITEMS) and all(good[n] == 0 for n in USEFULNESS_ITEMS)
    bad = profile_after_scores(before, Experience(True, False, 1, 3), Always())
    assert all(bad[n] == -1 for n in SATISFACTION_ITEMS)
    # every usefulness item down one, then one more on the first after >= 3 rounds
    assert [bad[n] for n in USEFULNESS_ITEMS] == [-2, -1, -1, -1, -1]
    slow = profile_after_scores(before, Experience(True, True, 2, 2), Always())
    assert all(slow[n] == 0 for n in SATISFACTION_ITEMS) and slow[USEFULNESS_ITEMS[0]] == -1
    top = profile_after_scores({n: 2 for n in range(1, 10)}, Experience(True, True, 0, 0), Always())
    assert max(top.values()) == 2  # clamped


def test_profile_bfi10_follows_the_category() -> None:
    expert, saboteur = _persona(PersonaCategory.TECHNICIAN_EXPERT), _persona(PersonaCategory.SABOTEUR)
    respondent = ProfileBfi10Respondent(seed=0)
    e = administer_bfi10(respondent, expert, repeats=10).traits
    s = administer_bfi10(respondent, saboteur, repeats=10).traits
    assert e[Trait.CONSCIENTIOUSNESS] > s[Trait.CONSCIENTIOUSNESS]
    assert e[Trait.AGREEABLENESS] > s[Trait.AGREEABLENESS]
    again = administer_bfi10(ProfileBfi10Respondent(seed=0), expert, repeats=10).traits
    assert again == e


# ---- behaviour ------------------------------------------------------------------------------------
def _wrong(environment: Environment) -> Environment:
    red, blue = (next(o for o in environment.objects if o.name == n) for n in ("red_cube", "blue_case"))
    return environment.with_states({red: State.inside(blue)})


def _env_view(shown: Environment, truth: Environment, round_: int = 0) -> EnvironmentView:
    return EnvironmentView(text=shown.dumps(), environment=shown, truth=truth, table_text="", round=round_)


def _agent(category: PersonaCategory, rng: random.Random | None = None) -> ProfilePersona:
    agent = ProfilePersona(_persona(category))
    agent.begin(TrialBrief("simple", 7, scenario("simple", 7).goal_instruction))
    if rng is not None:
        agent.rng = rng
    return agent


def test_environment_review_per_category() -> None:
    truth = _env()
    wrong = _wrong(truth)
    assert _agent(PersonaCategory.CHILD).review_environment(_env_view(wrong, truth)).action == "approve"
    expert = _agent(PersonaCategory.TECHNICIAN_EXPERT).review_environment(_env_view(wrong, truth))
    assert expert.action == "feedback" and "the red cube (marker 3) is on the table" in expert.text
    sabotage = _agent(PersonaCategory.SABOTEUR, Always()).review_environment(_env_view(truth, truth))
    assert sabotage.action == "feedback" and sabotage.text.startswith("marker ")
    # the saboteur calls out errors only at the first look
    assert _agent(PersonaCategory.SABOTEUR, Always()).review_environment(_env_view(truth, truth, 1)).action == (
        "approve"
    )
    newcomer = _agent(PersonaCategory.TECHNICIAN_NEWCOMER, Always())
    first = newcomer.review_environment(_env_view(truth, truth))
    assert first.action == "feedback" and "again" in first.text
    assert newcomer.review_environment(_env_view(truth, truth, 1)).action == "approve"  # re-asks once


def _plan_view(ok: bool | None, approvable: bool = True) -> PlanView:
    verdict = None if ok is None else Verdict(ok=ok, reason="test")
    return PlanView(text="", plan=None, approvable=approvable, question="", error="", verdict=verdict,
                    instruction="x", environment=_env())


def test_plan_review_per_category() -> None:
    assert _agent(PersonaCategory.CHILD).review_plan(_plan_view(False)).action == "approve"
    expert = _agent(PersonaCategory.TECHNICIAN_EXPERT, random.Random(5))
    redo = expert.review_plan(_plan_view(False))
    assert redo.action == "instruction" and "marker_id" in redo.text
    assert _agent(PersonaCategory.AVERAGE).review_plan(_plan_view(None, approvable=False)).action == "instruction"
    saboteur = _agent(PersonaCategory.SABOTEUR, Always())
    remark = saboteur.review_plan(_plan_view(True))
    assert remark.action == "feedback"
    assert saboteur.review_plan(_plan_view(True)).action == "approve"  # one remark per scenario


def test_instructions_come_from_the_recordings_for_the_first_of_a_category() -> None:
    personas = profile_personas(7)
    flags = uses_recorded(personas)
    assert [flags[p.id] for p in personas] == [True] * 5 + [False] * 2
    from leracs.experiments.personas.agent import InstructionView

    brief = TrialBrief("simple", 6, scenario("simple", 6).goal_instruction)
    view = InstructionView(brief=brief, environment=_env(), environment_text="", truth=_env(), table_text="",
                           prompt="")
    first = ProfilePersona(personas[0], recorded=True)
    first.begin(brief)
    assert first.write_instruction(view) == recorded_instructions().get("simple", 6, PersonaCategory.SABOTEUR)
    second = ProfilePersona(personas[5], recorded=False)
    second.begin(brief)
    assert "hand me the red block" in second.write_instruction(view).lower()


def test_profile_pool_names_the_thesis_personas_first() -> None:
    names = [p.name for p in profile_personas(5)]
    assert names == ["Malik Johnson", "Chloe Graham", "Ryan Patel", "Sara Thompson", "Brandon Lee"]
    many = profile_personas(30)
    assert len({p.name for p in many}) == 30 and len({p.id for p in many}) == 30
