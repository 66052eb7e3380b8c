"""End to end on real model output (Gemma 3 270M through llama.cpp, in process).

A 270M base model is no planner (DESIGN.md §4); what these tests hold it to is the
plumbing: replies that follow the grammar are valid JSON that validates against the
schema on every call, whatever the chat format; bad plans are refused with a one-line
message; timeouts are honoured; ``leracs plan --planner llamacpp`` and the goal planner
run to the end.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import pytest

from leracs.errors import LeracsError
from leracs.planning.chat.base import ChatMessage, ChatTimeoutError, ReplyFormat, grammar_safe_schema
from leracs.planning.chat.llamacpp_backend import LlamaCppChatModel
from leracs.planning.check import check_plan
from leracs.planning.corpus.judge import scene_of
from leracs.planning.llm import GoalPlanner, reply_schema
from leracs.planning.plan import ENTITY_PATTERN, PlanParseError, parse_task_plan, task_plan_json_schema
from leracs.planning.symbolic import SymbolicPlanner, parse_goal
from leracs.robot.primitives import REGISTRY

INSTRUCTIONS = {
    "simple": "Put the red cube in the blue case",
    "complex": "Hand me the green rectangle",
    "fuse_rack": "Open the drawer on the right",
}


def test_the_old_entity_pattern_broke_llama_cpp_grammars_and_the_schemas_do_not() -> None:
    from llama_cpp.llama_grammar import LlamaGrammar, json_schema_to_gbnf

    old = {"type": "string", "pattern": f"^{ENTITY_PATTERN}$"}
    # The converter copies the pattern's quote into a grammar literal: a bare " in a JSON string.
    assert '"(marker_id:\\""' in json_schema_to_gbnf(json.dumps(old))
    assert grammar_safe_schema(old) == {"type": "string"}
    for strict in (False, True):
        LlamaGrammar.from_json_schema(json.dumps(task_plan_json_schema(strict=strict)), verbose=False)
    for setting in INSTRUCTIONS:
        LlamaGrammar.from_json_schema(json.dumps(reply_schema(scene_of(setting)[0])), verbose=False)


def test_the_converters_string_rule_is_tightened_to_what_json_allows() -> None:
    """llama-cpp-python's converter lets raw control characters into strings (a real reply
    held a bare newline in its question); the backend's grammar does not."""
    from llama_cpp.llama_grammar import LlamaGrammar, json_schema_to_gbnf

    from leracs.planning.chat.llamacpp_backend import strict_string_chars

    loose = json_schema_to_gbnf(json.dumps(reply_schema(scene_of("simple")[0])))
    strict = strict_string_chars(loose)
    assert strict != loose
    assert any(line.startswith(r'char ::= [^"\\\x7F\x00-\x1F] | ') for line in strict.splitlines())
    LlamaGrammar.from_string(strict, verbose=False)


@pytest.mark.parametrize("chat_format", [None, "chatml", "llama-2"])
def test_replies_are_schema_valid_json_on_every_call(gguf_path: Path, chat_format: str | None) -> None:
    """The grammar comes from the schema, whatever chat format wraps the conversation."""
    model = LlamaCppChatModel(
        gguf_path, context_tokens=2048, max_reply_tokens=400, chat_format=chat_format, timeout_s=180.0
    )
    complete = 0
    for setting, instruction in INSTRUCTIONS.items():
        env = scene_of(setting)[0]
        schema = reply_schema(env)
        reply = model.complete(
            [ChatMessage.user(f"Write the goal as JSON.\nInstruction: {instruction}")],
            reply_format=ReplyFormat.json_object("goal", schema),
        )
        if reply.finish_reason == "length":
            continue  # a grammar-following reply cut at the token limit is unfinished, not invalid
        data = json.loads(reply.text)
        jsonschema.validate(data, schema)
        parse_goal(data)
        complete += 1
    assert complete >= 2, "most replies must end within 400 tokens (the schema bounds every list and string)"


def test_a_truncated_or_free_text_reply_is_refused_with_one_line(small_model: LlamaCppChatModel) -> None:
    env = scene_of("simple")[0]
    ask = f"Environment: {env.dumps(indent=None)}\nWrite the task plan for: put the red cube away"
    prompt = [ChatMessage.user(ask)]
    short = LlamaCppChatModel(small_model.path, context_tokens=2048, max_reply_tokens=12)
    for reply in (short.complete(prompt), small_model.complete(prompt)):
        try:
            plan = parse_task_plan(reply.text)
        except PlanParseError as exc:
            assert "\n" not in str(exc) and str(exc)
            continue
        result = check_plan(plan, env, REGISTRY)
        assert result.ok or result.problem_text()


def test_the_timeout_is_honoured(gguf_path: Path) -> None:
    """A grammar that wants 300 numbers cannot end early: the 1 s limit must stop it."""
    model = LlamaCppChatModel(gguf_path, context_tokens=1024, max_reply_tokens=900, timeout_s=1.0)
    long_reply = {
        "type": "object",
        "properties": {"numbers": {"type": "array", "items": {"type": "integer"}, "minItems": 300}},
        "required": ["numbers"],
    }
    started = time.monotonic()
    with pytest.raises(ChatTimeoutError, match=r"within 1 s"):
        model.complete(
            [ChatMessage.user("Count from 1 to 300.")], reply_format=ReplyFormat.json_object("count", long_reply)
        )
    assert time.monotonic() - started < 20.0  # prompt reading cannot be interrupted, generation can


def test_the_goal_planner_with_the_real_model(small_model: LlamaCppChatModel) -> None:
    symbolic = SymbolicPlanner()
    planner = GoalPlanner(small_model, symbolic=symbolic, order="model_first", max_repairs=1, example_count=2)
    for setting, instruction in INSTRUCTIONS.items():
        env, markers = scene_of(setting)
        plan = planner.plan(instruction, env, markers)
        trace = planner.trace
        assert trace.model_calls >= 1 and trace.source in ("model", "grammar")
        # The grammar makes every reply a JSON goal over present markers: what a repair
        # may still be about is whether the planner can reach the goal.
        for problem in trace.problems:
            assert "not a JSON object" not in problem and "no object has marker" not in problem, problem
        assert plan.question or check_plan(plan, env, REGISTRY, markers).ok


def test_leracs_plan_with_the_llamacpp_planner(gguf_path: Path, tmp_path: Path) -> None:
    """The whole decomposer path: one reply, grammar-constrained, checked; no traceback."""
    command = [
        sys.executable, "-m", "leracs", "plan", "--setting", "simple", "--planner", "llamacpp",
        "--model", str(gguf_path), "--repairs", "0", "--timeout", "600", "--context-tokens", "8192",
        # Each token is checked against the task-plan grammar over Gemma's 262k-token
        # vocabulary (~1-3 tokens/s on 2 cores); 2048 tokens would take 12+ min, and a cut
        # reply must be refused as cleanly as a finished one is checked.
        "--max-reply-tokens", "320",
        "--out", str(tmp_path / "plan.json"), "Put the red cube in the blue case",
    ]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=900, check=False)
    output = done.stdout + done.stderr
    assert done.returncode in (0, 1), output
    assert "Traceback" not in output and "planner: llamacpp" in output
    assert "not a readable plan dictionary" not in output  # the reply was valid JSON
    if done.returncode == 0:
        parse_task_plan((tmp_path / "plan.json").read_text())
    else:
        assert "question:" in output


def test_bad_model_goals_raise_only_leracs_errors(small_model: LlamaCppChatModel) -> None:
    """Free text from the real model (no grammar) read as a goal: a clear refusal or a goal."""
    reply = small_model.complete([ChatMessage.user("What is the goal of: stack the cubes?")])
    try:
        parse_goal(reply.text)
    except LeracsError as exc:
        assert str(exc).startswith("not a goal") or "JSON" in str(exc)
