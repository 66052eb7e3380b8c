"""The scripted model, the llama.cpp backend (without llama-cpp-python), the registries."""

from __future__ import annotations

import json
import sys
import time
import types
from collections.abc import Iterator
from pathlib import Path
from typing import Any, ClassVar

import pytest

from leracs.errors import UsageError
from leracs.planning.chat.base import (
    ChatError,
    ChatImage,
    ChatMessage,
    ChatModel,
    ChatTimeoutError,
    FormatUsed,
    ReplyFormat,
)
from leracs.planning.chat.llamacpp_backend import LlamaCppChatModel
from leracs.planning.chat.registry import ChatOptions, chat_model_names, make_chat_model
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.planning.llm.decomposer import LLMPlanner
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
    """Stands in for llama_cpp.Llama: records the call, streams like create_chat_completion."""

    calls: ClassVar[list[dict[str, Any]]] = []
    delay_s: ClassVar[float] = 0.0

    def __init__(self, **kwargs: Any) -> None:
        self.init = kwargs

    def create_chat_completion(self, **kwargs: Any) -> Iterator[dict[str, Any]]:
        FakeLlama.calls.append(kwargs)
        assert kwargs["stream"] is True
        for piece in ['{"ok"', ": ", "true}"]:
            time.sleep(FakeLlama.delay_s)
            yield {"choices": [{"delta": {"content": piece}, "finish_reason": None}]}
        yield {"choices": [{"delta": {}, "finish_reason": "length"}]}


class FakeGrammar:
    """Stands in for llama_cpp.llama_grammar.LlamaGrammar: keeps the schema it was built from."""

    built: ClassVar[list[str]] = []

    def __init__(self, source: str) -> None:
        self.source = source

    @classmethod
    def from_json_schema(cls, text: str, verbose: bool = True) -> FakeGrammar:
        return cls.from_string(fake_json_schema_to_gbnf(text))

    @classmethod
    def from_string(cls, text: str, verbose: bool = True) -> FakeGrammar:
        return cls(text)


def fake_json_schema_to_gbnf(text: str) -> str:
    """Stands in for llama_cpp.llama_grammar.json_schema_to_gbnf: records the schema, and
    writes the converter's loose string-character rule, which the backend must tighten."""
    schema = json.loads(text)
    if schema.get("type") == "bogus":
        raise AssertionError("Unrecognized schema")
    FakeGrammar.built.append(text)
    return 'char ::= [^"\\\\] | "\\\\" (["\\\\/bfnrt])\nroot ::= "" # ' + text


@pytest.fixture
def fake_llama_cpp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    model_file = tmp_path / "tiny.gguf"
    model_file.write_bytes(b"GGUF")
    fake = types.ModuleType("llama_cpp")
    grammar = types.ModuleType("llama_cpp.llama_grammar")
    grammar.LlamaGrammar = FakeGrammar  # type: ignore[attr-defined]
    grammar.JSON_GBNF = "root ::= object"  # type: ignore[attr-defined]
    grammar.json_schema_to_gbnf = fake_json_schema_to_gbnf  # type: ignore[attr-defined]
    fake.Llama = FakeLlama  # type: ignore[attr-defined]
    fake.llama_grammar = grammar  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "llama_cpp", fake)
    FakeLlama.calls, FakeLlama.delay_s, FakeGrammar.built = [], 0.0, []
    return model_file


def test_llamacpp_backend_talks_to_llama_cpp(fake_llama_cpp: Path) -> None:
    model = make_chat_model("llamacpp", ChatOptions(model=str(fake_llama_cpp), context_tokens=4096))
    assert isinstance(model, LlamaCppChatModel) and model.context_tokens == 4096
    schema = {"type": "object", "properties": {"name": {"type": "string", "pattern": '^<[a-z]+"$'}}}
    fmt = ReplyFormat.json_object("p", schema)
    reply = model.complete([ChatMessage.system("s"), ChatMessage.user("u")], reply_format=fmt)
    assert reply.text == '{"ok": true}' and reply.truncated and reply.reply_tokens == 3
    assert reply.format_used is FormatUsed.JSON_SCHEMA
    call = FakeLlama.calls[0]
    assert call["messages"] == [{"role": "system", "content": "s"}, {"role": "user", "content": "u"}]
    # The grammar is built here, from the schema without its quote-holding pattern, and
    # handed over as grammar= (response_format is not sent: some chat handlers ignore it).
    assert "response_format" not in call
    source = call["grammar"].source
    assert json.loads(source.split(" # ", 1)[1]) == {"type": "object", "properties": {"name": {"type": "string"}}}
    # Strings may not hold raw control characters (the converter's own rule lets a newline in).
    assert source.startswith('char ::= [^"\\\\\\x7F\\x00-\\x1F] | ')
    model.complete([ChatMessage.user("again")], reply_format=fmt)
    assert len(FakeGrammar.built) == 1  # built once per schema
    assert model.complete([ChatMessage.user("any json")], reply_format=ReplyFormat.json_object("j")).format_used is (
        FormatUsed.JSON_OBJECT
    )
    with pytest.raises(ChatError, match="cannot be turned into a grammar: Unrecognized schema"):
        model.complete([ChatMessage.user("u")], reply_format=ReplyFormat.json_object("p", {"type": "bogus"}))
    with pytest.raises(ChatError, match="no vision model"):
        model.complete([ChatMessage.user("look", (ChatImage(data=b"x"),))])


def test_llamacpp_backend_honours_its_timeout(fake_llama_cpp: Path) -> None:
    model = make_chat_model("llamacpp", ChatOptions(model=str(fake_llama_cpp), timeout_s=0.05))
    FakeLlama.delay_s = 0.04
    started = time.monotonic()
    with pytest.raises(ChatTimeoutError, match=r"did not finish its reply within 0\.05 s \(\d tokens so far\)"):
        model.complete([ChatMessage.user("slow")])
    assert time.monotonic() - started < 0.5
    with pytest.raises(UsageError, match="timeout must be positive"):
        LlamaCppChatModel(fake_llama_cpp, timeout_s=0)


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
