"""The prompts: rendered from the registry and the STATE LIST, pinned by golden files."""

from __future__ import annotations

import os
import re

import pytest

from leracs.planning import prompts
from leracs.planning.chat.base import ChatImage
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.planning.check import check_plan
from leracs.planning.interpreter import Interpreter
from leracs.planning.llm.decomposer import Decomposer, asks_user
from leracs.planning.plan import plan_from_dict
from leracs.robot.calls import Call
from leracs.robot.primitives import REGISTRY
from leracs.robot.registry import PrimitiveRegistry
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment
from tests.planning.conftest import GOLDEN, recorded, setting_environment, thesis

REGENERATE = "LERACS_REGENERATE_GOLDEN=1 .venv/bin/pytest tests/planning/test_prompts.py"


def golden(name: str, text: str) -> None:
    path = GOLDEN / name
    if os.environ.get("LERACS_REGENERATE_GOLDEN") == "1":
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    assert path.exists(), f"no golden file {path}; create it with: {REGENERATE}"
    assert text == path.read_text(encoding="utf-8"), (
        f"the rendered conversation differs from {path.relative_to(GOLDEN.parent.parent.parent)}; "
        f"if the change is intended, regenerate it with: {REGENERATE}"
    )


def registry_copy(*, without: str | None = None) -> PrimitiveRegistry:
    registry = PrimitiveRegistry()
    for p in REGISTRY:
        if p.name != without:
            registry.register(
                p.name, args=p.args, description=p.description, preconditions=p.preconditions, effects=p.effects
            )(p.run)
    return registry


def test_decomposer_conversation_is_pinned() -> None:
    model = ScriptedChatModel([recorded("sort_by_colour.txt"), recorded("sort_by_colour.txt")])
    decomposer = Decomposer(model)
    decomposer.decompose("Sort the blocks in the cases by color", setting_environment("complex"))
    decomposer.feedback("Also put the yellow rectangle back where it was.")
    golden("decomposer_conversation.txt", decomposer.conversation.transcript())


def test_interpreter_conversation_is_pinned() -> None:
    model = ScriptedChatModel([thesis("fig17_environment.txt"), thesis("fig17_environment.txt")])
    interpreter = Interpreter(model)
    interpreter.interpret(ChatImage(data=b"\x89PNG fake"), markers=["0", "1", "2", "3", "4", "5"])
    interpreter.feedback("The cube with marker 4 is blue.")
    golden("interpreter_conversation.txt", interpreter.conversation.transcript())


def test_six_turns_each_set_up_turn_answered_waiting() -> None:
    model = ScriptedChatModel([recorded("sort_by_colour.txt")])
    Decomposer(model).decompose("Sort the blocks in the cases by color", setting_environment("complex"))
    messages = model.requests[0].messages
    roles = [m.role.value for m in messages]
    assert roles == ["system", *["user", "assistant"] * 5, "user"]
    assert all(m.content == "Understood. Waiting for next input." for m in messages[2:11:2])
    assert not any("Sort the blocks" in m.content for m in messages[:-1])
    assert messages[-1].content.startswith("Start working.")
    assert (
        '"instruction"' not in messages[-1].content and "Sort the blocks in the cases by color" in messages[-1].content
    )


def test_action_list_comes_from_the_registry() -> None:
    with_drawer = prompts.decomposer_setup(REGISTRY)[1]
    without_drawer = prompts.decomposer_setup(registry_copy(without="opendrawer"))[1]
    line = next(line for line in REGISTRY.action_list().splitlines() if line.startswith("opendrawer("))
    assert line in with_drawer and "opendrawer" not in without_drawer
    registry = registry_copy()

    @registry.register("wave", description="Wave the gripper at the user.")
    def wave(ctx: object, call: Call) -> None:
        return None

    assert "wave(): Wave the gripper at the user." in prompts.decomposer_setup(registry)[1]
    model = ScriptedChatModel(["{}"])
    Decomposer(model, registry=registry, max_repairs=0).decompose("wave", setting_environment("simple"))
    assert "wave(): Wave the gripper at the user." in model.requests[0].messages[3].content


def test_state_list_names_every_state() -> None:
    text = prompts.state_list()
    for kind in StateKind:
        assert f"- {kind.value}(" in text
        assert kind in prompts.STATE_MEANINGS
    assert "- on_something(<something>): " in text and "- inside_hand(): " in text


def test_no_placeholder_is_left_unfilled() -> None:
    env = setting_environment("complex")
    texts = [
        *prompts.decomposer_setup(REGISTRY),
        prompts.decomposer_query(env, "x"),
        prompts.decomposer_feedback("x"),
        prompts.decomposer_repair("x"),
        *prompts.interpreter_setup(),
        prompts.interpreter_query(["3"], "note"),
        prompts.interpreter_feedback("x"),
        prompts.interpreter_repair("x"),
    ]
    for text in texts:
        assert not re.search(r"\$\{?[a-z_]+", text), text[:80]


def test_missing_prompt_values_are_reported() -> None:
    with pytest.raises(prompts.PromptError, match=r"needs a value for \$\{feedback\}"):
        prompts.render("decomposer_feedback.txt")
    with pytest.raises(prompts.PromptError, match="no prompt file"):
        prompts.text("nope.txt")


@pytest.mark.parametrize("name", prompts.EXAMPLES)
def test_every_worked_example_passes_the_checker(name: str) -> None:
    example = prompts.data(name)
    environment = Environment.model_validate(example["environment"])
    plan = plan_from_dict(example["output"])
    assert plan.environment_before == environment
    result = check_plan(plan, environment, REGISTRY, environment.marker_ids())
    if asks_user(plan):
        assert not plan.task_cohesion.task_sequence and "crush" not in REGISTRY
        return
    assert result.ok, result.issues
    assert result.differences == (), "an example must predict exactly what the checker predicts"


@pytest.mark.parametrize("setting", ["simple", "complex"])
def test_a_copied_example_fails_the_check_on_the_real_settings(setting: str) -> None:
    """The examples number the blocks differently from the settings, so a model that copies
    an example instead of planning (DESIGN.md §4: the small Gemma did) is caught."""
    environment = setting_environment(setting)
    for name in prompts.EXAMPLES[:3]:
        plan = plan_from_dict(prompts.data(name)["output"])
        assert not check_plan(plan, environment, REGISTRY, environment.marker_ids()).ok, name
