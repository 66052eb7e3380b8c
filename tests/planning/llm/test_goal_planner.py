"""The goal planner (LLM+P) through the local OpenAI-compatible test server."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from leracs.cli import app, main
from leracs.cli import plan as plan_command
from leracs.errors import UsageError
from leracs.planning.chat.base import ChatMessage, ReplyFormat
from leracs.planning.chat.registry import ChatOptions, make_chat_model
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.planning.check import check_plan
from leracs.planning.corpus.judge import scene_of
from leracs.planning.llm import GoalExample, GoalPlanner, corpus_examples, pick_examples, reply_schema
from leracs.planning.llm import goal_prompting as prompting
from leracs.planning.registry import PlannerOptions, make_planner, planner_names
from leracs.planning.symbolic import Goal, SymbolicPlanner, parse_goal
from leracs.robot.primitives import REGISTRY
from tests.planning.fake_openai_server import FakeOpenAIServer, Scripted

SYMBOLIC = SymbolicPlanner()
RED_IN_BLUE = {"literals": [{"type": "inside", "object": ["3"], "container": ["1"]}], "separate": [], "question": ""}
ANY_BLOCK = {"literals": [{"type": "hand_over", "object": ["3", "4"]}], "separate": [], "question": ""}
#: The grammar parser asks about this one (it finds no destination in it); a model may read
#: it as a wish for a block (the scripted replies do).
WISH = "Could you sort of do the thing with the blocks?"


def goal_text(data: dict[str, Any]) -> str:
    return json.dumps(data)


def steps_for(data: dict[str, Any], setting: str = "simple") -> list[str]:
    """The symbolic planner's steps for a goal (what the goal planner must hand out)."""
    env, markers = scene_of(setting)
    return list(SYMBOLIC.plan_goal(parse_goal(data), env, markers).task_cohesion.task_sequence)


def planner(server: FakeOpenAIServer, **options: Any) -> GoalPlanner:
    model = make_chat_model(
        "openai", ChatOptions(model="goal-model", base_url=server.base_url, max_retries=0, timeout_s=5.0)
    )
    return GoalPlanner(model, symbolic=SYMBOLIC, **{"order": "model_first", **options})


def test_the_models_goal_is_planned_by_the_symbolic_planner(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    server.push(goal_text(RED_IN_BLUE))
    goal_planner = planner(server)
    plan = goal_planner.plan("Pop the crimson cube into the navy box", env, markers)
    assert plan.task_cohesion.task_sequence == steps_for(RED_IN_BLUE)
    assert check_plan(plan, env, REGISTRY, markers).ok and not plan.question
    assert goal_planner.trace.source == "model" and goal_planner.trace.model_calls == 1
    request = server.requests[0]
    # The Goal schema narrowed to the scene: a container slot holds only the cases.
    schema = request["response_format"]["json_schema"]["schema"]
    assert schema["$defs"]["Inside"]["properties"]["container"]["items"]["enum"] == ["2", "1"]
    assert "DrawerOpen" not in schema["$defs"]  # no fuse holder in this scene
    messages = request["messages"]
    assert all(m["role"] in ("user", "assistant") for m in messages)  # no system turn (gemma drops it)
    assert len(messages) == 2 * prompting.EXAMPLE_COUNT + 1
    assert "Instruction: Pop the crimson cube into the navy box" in messages[-1]["content"]
    assert '"3": red_cube (can be picked up' in messages[-1]["content"]
    for example in messages[1::2][: prompting.EXAMPLE_COUNT]:
        parse_goal(example["content"])  # every few-shot answer is a Goal


def test_a_goal_naming_absent_objects_is_repaired(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    absent = {"literals": [{"type": "inside", "object": ["9"], "container": ["1"]}], "separate": [], "question": ""}
    server.push(goal_text(absent), "Sure! Here it is: " + goal_text(RED_IN_BLUE))
    goal_planner = planner(server)
    plan = goal_planner.plan("Put the red cube in the blue case", env, markers)
    assert plan.task_cohesion.task_sequence == steps_for(RED_IN_BLUE)
    assert goal_planner.trace.model_calls == 2 and goal_planner.trace.source == "model"
    repair = server.requests[1]["messages"][-1]["content"]
    assert 'no object has marker "9"' in repair and "corrected goal" in repair
    assert server.requests[1]["messages"][-2] == {"role": "assistant", "content": goal_text(absent)}


def test_garbage_after_every_repair_falls_back_to_the_grammar(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    server.push("I'm not sure.", '{"literals": [{"type": "crush", "object": ["3"]}]}', "[1, 2]")
    goal_planner = planner(server, max_repairs=2)
    plan = goal_planner.plan("Put the red cube in the blue case", env, markers)
    assert plan.task_cohesion.task_sequence == steps_for(RED_IN_BLUE)  # the grammar's plan
    trace = goal_planner.trace
    assert trace.source == "grammar" and trace.model_calls == 3
    assert "not a JSON object" in trace.problems[0]
    assert "not a goal" in trace.problems[1] and "literal types: hand_over" in trace.problems[1]
    assert "not a JSON object" in trace.problems[2]


def test_the_models_question_goes_to_the_user(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    question = "Which case do you mean, the red one or the blue one?"
    server.push(goal_text({"literals": [], "separate": [], "question": question}))
    plan = planner(server).plan("Put the red cube in the case", env, markers)
    assert plan.question == question and not plan.task_cohesion.task_sequence


def test_an_unreachable_goal_is_sent_back_then_the_grammar_plans(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    # Both cubes in one case, and each in a different case: no plan reaches that.
    impossible = {
        "literals": [
            {"type": "inside", "object": ["3"], "container": ["1"]},
            {"type": "inside", "object": ["4"], "container": ["1"]},
        ],
        "separate": [["3", "4"]],
        "question": "",
    }
    server.push(goal_text(impossible))
    goal_planner = planner(server, max_repairs=0)
    plan = goal_planner.plan("Put the red cube in the blue case", env, markers)
    assert goal_planner.trace.source == "grammar" and plan.task_cohesion.task_sequence
    assert goal_planner.trace.problems[0].startswith("the planner cannot reach it")


def test_grammar_first_asks_the_model_only_when_the_grammar_asks(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    goal_planner = planner(server, order="grammar_first")
    plan = goal_planner.plan("Put the red cube in the blue case", env, markers)
    assert plan.task_cohesion.task_sequence and server.requests == []
    assert goal_planner.trace.source == "grammar"
    assert SYMBOLIC.plan(WISH, env, markers).question  # the grammar alone would ask
    server.push(goal_text(ANY_BLOCK))
    plan = goal_planner.plan(WISH, env, markers)
    assert plan.task_cohesion.task_sequence[-1].startswith("hand_over(")
    assert goal_planner.trace.source == "model" and len(server.requests) == 1


def test_a_timeout_falls_back_to_the_grammars_question(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    model = make_chat_model(
        "openai", ChatOptions(model="slow", base_url=server.base_url, max_retries=0, timeout_s=0.3)
    )
    server.push(Scripted(content=goal_text(ANY_BLOCK), delay_s=1.0))
    goal_planner = GoalPlanner(model, symbolic=SYMBOLIC, order="grammar_first")
    plan = goal_planner.plan(WISH, env, markers)
    assert plan.question and not plan.task_cohesion.task_sequence  # the grammar's question
    assert "within 0.3 s" in goal_planner.trace.error and goal_planner.trace.source == "grammar"


def test_feedback_revises_the_models_goal(server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    server.push(goal_text(RED_IN_BLUE))
    goal_planner = planner(server)
    first = goal_planner.plan("Pop the crimson cube into the navy box", env, markers)
    revised = goal_planner.revise("Use the red case instead", first, env, markers)
    red_case = {"literals": [{"type": "inside", "object": ["3"], "container": ["2"]}], "separate": [], "question": ""}
    assert revised.task_cohesion.task_sequence == steps_for(red_case)
    assert len(server.requests) == 1


def test_a_llama_cpp_like_server_gets_the_schema_as_json_object(llama_like_server: FakeOpenAIServer) -> None:
    env, markers = scene_of("simple")
    llama_like_server.push(goal_text(RED_IN_BLUE))
    plan = planner(llama_like_server).plan("Put the red cube in the blue case", env, markers)
    assert plan.task_cohesion.task_sequence
    sent = llama_like_server.requests[-1]["response_format"]
    assert sent["type"] == "json_object" and sent["schema"]["required"] == ["literals", "separate", "question"]


# ---- prompts and schema -----------------------------------------------------------------
def test_examples_come_from_the_dev_split_and_fit_the_instruction() -> None:
    pool = corpus_examples()
    from leracs.planning.corpus import load_corpus

    assert len(pool) == len(load_corpus("dev"))
    env, _ = scene_of("fuse_rack")
    chosen = pick_examples("open the drawers and put the fuse in the middle drawer", env, pool, 3)
    assert len(chosen) == 3 and len({e.instruction.lower() for e in chosen}) == 3
    assert all(e.instruction != "open the drawers and put the fuse in the middle drawer" for e in chosen)
    assert chosen[-1].instruction == "put the fuse in the middle drawer"  # the closest one is last
    assert any(lit.type == "drawer_open" for example in chosen for lit in example.goal.literals)


def test_dev_goals_of_every_literal_type_fit_the_reply_schema_of_their_scene() -> None:
    """One dev goal per combination of literal types (validating all 416 is slow)."""
    jsonschema = pytest.importorskip("jsonschema")
    seen: set[tuple[str, frozenset[str]]] = set()
    for example in corpus_examples():
        key = (str(example.environment.objects), frozenset(lit.type for lit in example.goal.literals))
        if key in seen:
            continue
        seen.add(key)
        jsonschema.validate(json.loads(prompting.goal_reply(example.goal)), reply_schema(example.environment))
    assert len(seen) > 10


def test_reply_schema_is_grammar_safe_and_bounded() -> None:
    from leracs.planning.chat.base import grammar_safe_schema

    env, _ = scene_of("complex")
    schema = reply_schema(env)
    assert grammar_safe_schema(schema) == schema
    assert schema["properties"]["question"]["maxLength"] == prompting.MAX_QUESTION_CHARS
    assert schema["properties"]["literals"]["maxItems"] == prompting.MAX_LITERALS
    goal = Goal.model_validate(json.loads(prompting.goal_reply(parse_goal(RED_IN_BLUE))))
    assert goal == parse_goal(RED_IN_BLUE)


def test_scripted_model_sees_a_json_reply_format() -> None:
    env, markers = scene_of("simple")
    model = ScriptedChatModel([goal_text(RED_IN_BLUE)])
    examples = [GoalExample("Put the blue cube in the red case", env, parse_goal(RED_IN_BLUE), markers)]
    goal_planner = GoalPlanner(model, symbolic=SYMBOLIC, examples=examples, order="model_first")
    goal_planner.plan("red cube into blue case", env, markers)
    fmt = model.requests[0].reply_format
    assert isinstance(fmt, ReplyFormat) and fmt.kind == "json" and fmt.json_schema is not None
    assert [m.role.value for m in model.requests[0].messages] == ["user", "assistant", "user"]
    assert isinstance(model.requests[0].messages[0], ChatMessage)


# ---- registry and command line ------------------------------------------------------------
def test_the_goal_planner_is_registered_and_picks_its_backend(tmp_path: Path) -> None:
    assert "goal" in planner_names()
    with FakeOpenAIServer() as server:
        made = make_planner("goal", PlannerOptions(chat=ChatOptions(model="m", base_url=server.base_url)))
    assert isinstance(made, GoalPlanner) and made.name == "goal:openai:m"
    with pytest.raises(UsageError, match=r"GGUF model file .*missing\.gguf does not exist"):
        make_planner("goal", PlannerOptions(chat=ChatOptions(model=str(tmp_path / "missing.gguf"))))
    with pytest.raises(UsageError, match="unknown goal order"):
        GoalPlanner(ScriptedChatModel([]), order="sideways")  # type: ignore[arg-type]


def test_leracs_plan_with_the_goal_planner(
    server: FakeOpenAIServer, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if "plan" not in {c.name or c.callback.__name__ for c in app.registered_commands if c.callback}:
        plan_command.register(app)
    server.push(goal_text(ANY_BLOCK))
    out = tmp_path / "plan.json"
    args = ["plan", "--setting", "simple", "--planner", "goal", "--base-url", server.base_url, "--model", "m"]
    assert main([*args, "--retries", "0", "--out", str(out), WISH]) == 0
    printed = capsys.readouterr().out
    assert "planner: goal (goal:openai:m)" in printed and "check: passed" in printed
    assert json.loads(out.read_text())["task_cohesion"]["task_sequence"][-1].startswith("hand_over(")
