"""The OpenAI-compatible backend over real HTTP, against the local fake server."""

from __future__ import annotations

import base64
import time

import pytest

from leracs.errors import UsageError
from leracs.planning.chat.base import (
    ChatError,
    ChatImage,
    ChatMessage,
    ChatServerError,
    ChatTimeoutError,
    FormatUsed,
    MalformedReplyError,
    ReplyFormat,
)
from leracs.planning.chat.openai_backend import LOCAL_API_KEY, OpenAIChatModel, OpenAISettings
from leracs.planning.chat.registry import ChatOptions, make_chat_model
from leracs.planning.interpreter import Interpreter
from leracs.planning.llm.decomposer import Decomposer
from leracs.planning.plan import task_plan_json_schema
from tests.planning.conftest import recorded, setting_environment, thesis
from tests.planning.fake_openai_server import FakeOpenAIServer, Scripted

PNG_1x1 = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="
)
PLAN_FORMAT = ReplyFormat.json_object("task_plan", task_plan_json_schema())


def model_for(server: FakeOpenAIServer, *, timeout_s: float = 5.0, retries: int = 0) -> OpenAIChatModel:
    return OpenAIChatModel(
        OpenAISettings.resolve(model="test-model", base_url=server.base_url, timeout_s=timeout_s, max_retries=retries)
    )


def test_plain_text_round_trip(server: FakeOpenAIServer) -> None:
    server.push("Understood. Waiting for next input.")
    reply = model_for(server).complete([ChatMessage.system("be brief"), ChatMessage.user("hello")])
    assert reply.text == "Understood. Waiting for next input."
    assert reply.finish_reason == "stop" and not reply.truncated
    assert reply.format_used is FormatUsed.TEXT
    body = server.requests[0]
    assert body["model"] == "test-model"
    assert body["messages"] == [{"role": "system", "content": "be brief"}, {"role": "user", "content": "hello"}]
    assert "response_format" not in body


def test_images_are_sent_as_data_urls(server: FakeOpenAIServer) -> None:
    server.push("{}")
    image = ChatImage(media_type="image/png", data=PNG_1x1)
    model_for(server).complete([ChatMessage.user("what is on the table?", (image,))])
    content = server.requests[0]["messages"][0]["content"]
    assert content[0] == {"type": "text", "text": "what is on the table?"}
    url = content[1]["image_url"]["url"]
    assert content[1]["type"] == "image_url" and url.startswith("data:image/png;base64,")
    assert base64.b64decode(url.split(",", 1)[1]) == PNG_1x1


def test_structured_output_asks_for_the_task_plan_schema(server: FakeOpenAIServer) -> None:
    server.push(recorded("sort_by_colour.txt"))
    reply = model_for(server).complete([ChatMessage.user("plan")], reply_format=PLAN_FORMAT)
    assert reply.format_used is FormatUsed.JSON_SCHEMA
    fmt = server.requests[0]["response_format"]
    assert fmt["type"] == "json_schema"
    assert fmt["json_schema"]["name"] == "task_plan"
    assert fmt["json_schema"]["schema"] == task_plan_json_schema()
    assert server.requests[0]["max_tokens"] == 4096


def test_a_server_without_json_schema_gets_json_object_with_the_schema(llama_like_server: FakeOpenAIServer) -> None:
    server = llama_like_server
    server.push("{}", "{}")
    model = model_for(server, retries=2)
    first = model.complete([ChatMessage.user("plan")], reply_format=PLAN_FORMAT)
    assert first.format_used is FormatUsed.JSON_OBJECT_SCHEMA
    assert server.schema_refusals == 1  # refused once, not retried
    second = model.complete([ChatMessage.user("plan again")], reply_format=PLAN_FORMAT)
    assert second.format_used is FormatUsed.JSON_OBJECT_SCHEMA
    assert server.schema_refusals == 1  # remembered: json_schema is not tried again
    sent = [r.get("response_format") for r in server.requests]
    assert sent[1] == {"type": "json_object", "schema": task_plan_json_schema()}
    assert sent[2] == sent[1]


def test_timeout_is_reported_after_the_bounded_retries(server: FakeOpenAIServer) -> None:
    server.push(Scripted(content="late", delay_s=1.5), Scripted(content="late", delay_s=1.5))
    model = model_for(server, timeout_s=0.3, retries=1)
    started = time.perf_counter()
    with pytest.raises(
        ChatTimeoutError, match=r"no reply from http://127\.0\.0\.1:\d+/v1 within 0\.3 s \(2 attempts\)"
    ):
        model.complete([ChatMessage.user("hello")])
    assert time.perf_counter() - started < 1.5
    assert len(server.requests) == 2


def test_server_error_is_retried_then_reported(server: FakeOpenAIServer) -> None:
    server.push(
        Scripted(status=500, error_message="model crashed"), Scripted(status=500, error_message="model crashed")
    )
    with pytest.raises(ChatServerError, match="answered HTTP 500: model crashed") as caught:
        model_for(server, retries=1).complete([ChatMessage.user("hello")])
    assert caught.value.status == 500
    assert len(server.requests) == 2


def test_a_transient_server_error_is_retried_away(server: FakeOpenAIServer) -> None:
    server.push(Scripted(status=503, error_message="busy"), "fine")
    assert model_for(server, retries=1).complete([ChatMessage.user("hello")]).text == "fine"


@pytest.mark.parametrize(
    ("item", "fragment"),
    [
        (Scripted(raw_body="<html>gateway error</html>"), "not JSON"),
        (Scripted(raw_body='{"id": "x", "object": "chat.completion"}'), "without choices"),
    ],
)
def test_malformed_replies_are_refused(server: FakeOpenAIServer, item: Scripted, fragment: str) -> None:
    server.push(item)
    with pytest.raises(MalformedReplyError, match=fragment):
        model_for(server).complete([ChatMessage.user("hello")])


def test_truncated_reply_is_flagged(server: FakeOpenAIServer) -> None:
    server.push(Scripted(content='{"task_cohesion": {"task_sequence": ["all_up', finish_reason="length"))
    assert model_for(server).complete([ChatMessage.user("plan")]).truncated


def test_nothing_listening_is_a_connection_error() -> None:
    with FakeOpenAIServer() as gone:
        url = gone.base_url
    model = OpenAIChatModel(OpenAISettings.resolve(model="m", base_url=url, timeout_s=2, max_retries=0))
    with pytest.raises(ChatError, match="cannot reach"):
        model.complete([ChatMessage.user("hello")])


def test_settings_are_read_from_the_environment_at_call_time(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(UsageError, match="--model NAME or set LERACS_MODEL"):
        OpenAISettings.resolve(base_url="http://127.0.0.1:9/v1")
    monkeypatch.setenv("LERACS_MODEL", "from-env")
    monkeypatch.setenv("OPENAI_BASE_URL", "http://127.0.0.1:9/v1")
    settings = OpenAISettings.resolve()
    assert (settings.model, settings.base_url, settings.api_key) == ("from-env", "http://127.0.0.1:9/v1", LOCAL_API_KEY)
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    assert OpenAISettings.resolve(model="given").api_key == "sk-test"
    assert OpenAISettings.resolve(model="given").model == "given"


def test_the_official_api_needs_a_key() -> None:
    with pytest.raises(UsageError, match="set OPENAI_API_KEY"):
        OpenAISettings.resolve(model="gpt-4o")


def test_registry_makes_the_openai_backend(server: FakeOpenAIServer) -> None:
    server.push("ok")
    model = make_chat_model("openai", ChatOptions(model="m", base_url=server.base_url, max_retries=0))
    assert model.name == "openai:m"
    assert model.complete([ChatMessage.user("hi")]).text == "ok"


# ---- end to end: the decomposer and the interpreter over HTTP ---------------------------
def test_decomposer_over_http_repairs_an_invented_primitive(llama_like_server: FakeOpenAIServer) -> None:
    server = llama_like_server
    server.push(recorded("sort_with_crush.txt"), recorded("sort_by_colour.txt"))
    decomposer = Decomposer(model_for(server))
    environment = setting_environment("complex")
    outcome = decomposer.decompose(
        "Crush the red cube and sort the blocks by colour", environment, ["0", "1", "2", "3", "4", "5"]
    )
    assert outcome.ok and outcome.repairs == 1
    assert "unknown primitive crush()" in outcome.problems[0]
    repair_turn = server.requests[-1]["messages"][-1]["content"]
    assert "crush" in repair_turn and "ROBOT ACTION LIST" in repair_turn
    # The whole conversation is sent: system, 5 set-up turns with answers, query, reply, repair.
    assert len(server.requests[-1]["messages"]) == 1 + 10 + 3
    plan = outcome.checked_plan
    assert (
        str(plan.environment_after.state_of('<red_cube(marker_id:"3")>'))
        == 'inside_something(<red_case(marker_id:"2")>)'
    )


def test_interpreter_over_http_sends_the_image_and_reads_fig17(server: FakeOpenAIServer) -> None:
    server.push(thesis("fig17_environment.txt"))
    interpreter = Interpreter(model_for(server))
    outcome = interpreter.interpret(ChatImage(data=PNG_1x1), markers=["0", "1", "2", "3", "4", "5"])
    assert outcome.ok, outcome.problems
    assert outcome.environment is not None and len(outcome.environment.objects) == 6
    last = server.requests[0]["messages"][-1]
    assert last["content"][1]["image_url"]["url"].startswith("data:image/png;base64,")
    assert '"0", "1", "2", "3", "4", "5"' in last["content"][0]["text"]
    assert server.requests[0]["response_format"]["json_schema"]["name"] == "environment"


def test_a_model_wanting_max_completion_tokens_gets_it(server: FakeOpenAIServer) -> None:
    refusal = (
        "Unsupported parameter: 'max_tokens' is not supported with this model. Use 'max_completion_tokens' instead."
    )
    server.push(Scripted(status=400, error_message=refusal), "ok", "again")
    model = model_for(server)
    assert model.complete([ChatMessage.user("hi")]).text == "ok"
    assert model.complete([ChatMessage.user("hi")]).text == "again"
    assert "max_tokens" in server.requests[0] and "max_tokens" not in server.requests[1]
    assert server.requests[1]["max_completion_tokens"] == server.requests[2]["max_completion_tokens"] == 4096


def test_a_text_call_does_not_stop_structured_output_later(server: FakeOpenAIServer) -> None:
    server.push("text", "{}")
    model = model_for(server)
    model.complete([ChatMessage.user("hi")])
    assert model.complete([ChatMessage.user("plan")], reply_format=PLAN_FORMAT).format_used is FormatUsed.JSON_SCHEMA


def test_camera_arrays_become_png_images() -> None:
    import io

    import numpy as np
    from PIL import Image

    rgb = np.zeros((4, 6, 3), np.uint8)
    rgb[1, 2] = (255, 0, 0)
    image = ChatImage.from_rgb(rgb)
    assert image.media_type == "image/png"
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(image.data))), rgb)
    with pytest.raises(ChatError, match=r"\(H, W, 3\) uint8"):
        ChatImage.from_rgb(np.zeros((4, 6), np.uint8))
