"""The scripted model, the llama.cpp backend (without llama-cpp-python), the registries."""

from __future__ import annotations

import json
import sys
import types
from pathlib import Path
from typing import Any, ClassVar

import pytest

from leracs.errors import UsageError
from leracs.planning.chat.base import ChatError, ChatImage, ChatMessage, ChatModel, FormatUsed, ReplyFormat
from leracs.planning.chat.llamacpp_backend import LlamaCppChatModel
from leracs.planning.chat.registry import ChatOptions, chat_model_names, make_chat_model
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.planning.decomposer import LLMPlanner
from leracs.planning.registry import PLANNERS, Planner, PlannerOptions, make_planner, planner_names
from tests.planning.fake_openai_server import FakeOpenAIServer


def test_scripted_model_replays_records_and_runs_out() -> None:
    model = ScriptedChatModel(["one", ChatError("boom")])
    assert isinstance(model, ChatModel)
    assert model.complete([ChatMessage.user("a")]).text == "one"
    with pytest.raises(ChatError, match="boom"):
        model.complete([ChatMessage.user("b")])
    with pytest.raises(ChatError, match="has no reply left \\(it was given 2\\)"):
        model.complete([ChatMessage.user("c")])
    assert [r.messages[-1].content for r in model.requests] == ["a", "b", "c"]


def test_scripted_model_from_a_file(tmp_path: Path) -> None:
    path = tmp_path / "script.json"
    path.write_text(json.dumps(["hello", {"text": "cut", "finish_reason": "length"}]))
    model = make_chat_model("scripted", ChatOptions(model=str(path)))
    assert model.complete([ChatMessage.user("x")]).text == "hello"
    assert model.complete([ChatMessage.user("x")]).truncated
    path.write_text('{"not": "a list"}')
    with pytest.raises(ChatError, match="must be a JSON list"):
        ScriptedChatModel.from_file(path)
    path.write_text("[1]")
    with pytest.raises(ChatError, match="reply 1: expected a text"):
        ScriptedChatModel.from_file(path)
    with pytest.raises(UsageError, match="needs a script"):
        make_chat_model("scripted")


def test_chat_registry_names() -> None:
    assert chat_model_names() == ["openai", "llamacpp", "scripted"]
    with pytest.raises(UsageError, match="unknown chat model 'gpt'; choose one of: openai, llamacpp, scripted"):
        make_chat_model("gpt")


# ---- llama.cpp: the optional extra ------------------------------------------------------
def test_llamacpp_without_the_package_says_how_to_install(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    model_file = tmp_path / "tiny.gguf"
    model_file.write_bytes(b"GGUF")
    monkeypatch.setitem(sys.modules, "llama_cpp", None)  # import fails
    with pytest.raises(
        ChatError, match=r"needs llama-cpp-python, which is not installed: pip install 'llama-cpp-python>=0\.3'"
    ):
        LlamaCppChatModel(model_file)


def test_llamacpp_needs_a_model_file(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="--model PATH or set LERACS_MODEL"):
        LlamaCppChatModel()
    with pytest.raises(UsageError, match="does not exist"):
        LlamaCppChatModel(tmp_path / "missing.gguf")


class FakeLlama:
    """Stands in for llama_cpp.Llama: records the call, answers like create_chat_completion."""

    calls: ClassVar[list[dict[str, Any]]] = []

    def __init__(self, **kwargs: Any) -> None:
        self.init = kwargs

    def create_chat_completion(self, **kwargs: Any) -> dict[str, Any]:
        FakeLlama.calls.append(kwargs)
        return {
            "choices": [{"message": {"role": "assistant", "content": '{"ok": true}'}, "finish_reason": "length"}],
            "usage": {"prompt_tokens": 12, "completion_tokens": 3},
        }


def test_llamacpp_backend_talks_to_llama_cpp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    model_file = tmp_path / "tiny.gguf"
    model_file.write_bytes(b"GGUF")
    fake = types.ModuleType("llama_cpp")
    fake.Llama = FakeLlama  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "llama_cpp", fake)
    FakeLlama.calls = []
    model = make_chat_model("llamacpp", ChatOptions(model=str(model_file), context_tokens=4096))
    assert isinstance(model, LlamaCppChatModel) and model.context_tokens == 4096
    schema = {"type": "object"}
    reply = model.complete(
        [ChatMessage.system("s"), ChatMessage.user("u")], reply_format=ReplyFormat.json_object("p", schema)
    )
    assert reply.text == '{"ok": true}' and reply.truncated and reply.prompt_tokens == 12
    assert reply.format_used is FormatUsed.JSON_OBJECT_SCHEMA
    call = FakeLlama.calls[0]
    assert call["messages"] == [{"role": "system", "content": "s"}, {"role": "user", "content": "u"}]
    assert call["response_format"] == {"type": "json_object", "schema": schema}
    with pytest.raises(ChatError, match="no vision model"):
        model.complete([ChatMessage.user("look", (ChatImage(data=b"x"),))])


# ---- planners ----------------------------------------------------------------------------
def test_planner_registry_lists_the_default_and_the_llm_planners() -> None:
    assert planner_names()[:3] == ["symbolic", "openai", "llamacpp"]
    assert make_planner("symbolic").name == "symbolic"
    assert "openai" in PLANNERS
    with pytest.raises(UsageError, match="unknown planner 'magic'; choose one of: "):
        make_planner("magic")
    with pytest.raises(UsageError, match="registered twice"):
        PLANNERS.register("openai", "x:y")


def test_openai_planner_is_made_from_options() -> None:
    with FakeOpenAIServer() as server:
        options = PlannerOptions(chat=ChatOptions(model="m", base_url=server.base_url), max_repairs=1)
        planner = make_planner("openai", options)
    assert isinstance(planner, LLMPlanner) and isinstance(planner, Planner)
    assert planner.name == "openai:m" and planner.max_repairs == 1
    with pytest.raises(UsageError, match="LERACS_MODEL"):
        make_planner("openai")  # no model configured anywhere
