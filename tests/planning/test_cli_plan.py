"""``leracs plan`` end to end: the simulated scene, a local OpenAI-compatible server, exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from leracs.cli import app, main
from leracs.cli import plan as plan_command
from leracs.planning.plan import parse_task_plan
from tests.planning.conftest import recorded
from tests.planning.fake_openai_server import FakeOpenAIServer, Scripted

if "plan" not in {c.name or c.callback.__name__ for c in app.registered_commands if c.callback}:
    plan_command.register(app)

INSTRUCTION = "Sort the blocks in the cases by color"


def run(server: FakeOpenAIServer, *extra: str) -> int:
    args = [
        "plan",
        "--setting",
        "complex",
        "--seed",
        "3",
        "--planner",
        "openai",
        "--base-url",
        server.base_url,
        "--model",
        "test-model",
        "--retries",
        "0",
        *extra,
    ]
    return main(args)


def test_a_checked_plan_is_printed_and_saved(
    server: FakeOpenAIServer, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    server.push(recorded("sort_with_crush.txt"), recorded("sort_by_colour.txt"))
    out = tmp_path / "plan.json"
    assert run(server, "--out", str(out), INSTRUCTION) == 0
    printed = capsys.readouterr().out
    assert "planner: openai (openai:test-model)" in printed
    assert "scene: complex, seed 3: 6 objects, markers 0, 1, 2, 3, 4, 5" in printed
    assert ' 5. pick("3")' in printed and "check: passed" in printed and f"saved: {out}" in printed
    saved = parse_task_plan(out.read_text())
    # The checker's prediction is what is saved (the reply wrote on_something(<case>)).
    assert (
        str(saved.environment_after.state_of('<red_cube(marker_id:"3")>'))
        == 'inside_something(<red_case(marker_id:"2")>)'
    )
    assert json.loads(out.read_text())["question"] == ""
    query = server.requests[0]["messages"][-1]["content"]
    assert INSTRUCTION in query and '<green_rectangle(marker_id:\\"0\\")>' in query


def test_default_output_is_numbered_under_out_plan(
    server: FakeOpenAIServer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out" / "plan").mkdir(parents=True)
    (tmp_path / "out" / "plan" / "0.json").write_text("{}")
    server.push(recorded("sort_by_colour.txt"))
    assert run(server, INSTRUCTION) == 0
    assert parse_task_plan((tmp_path / "out" / "plan" / "1.json").read_text()).task_cohesion.task_sequence


def test_a_question_exits_1_without_a_file(
    server: FakeOpenAIServer, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    server.push(recorded("question.txt"))
    out = tmp_path / "plan.json"
    assert run(server, "--out", str(out), "Do a backflip") == 1
    assert "question: I cannot do a backflip" in capsys.readouterr().out
    assert not out.exists()


def test_a_plan_that_keeps_failing_the_check_exits_1(
    server: FakeOpenAIServer, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    server.push(*[recorded("sort_with_crush.txt")] * 2)
    out = tmp_path / "plan.json"
    assert run(server, "--repairs", "1", "--out", str(out), INSTRUCTION) == 1
    printed = capsys.readouterr().out
    assert "check: FAILED" in printed and "unknown primitive crush()" in printed
    assert "question: No plan passed the check after 1 automatic repair" in printed
    assert not out.exists()


def test_a_server_error_exits_1_with_one_line(
    server: FakeOpenAIServer, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    server.push(Scripted(status=500, error_message="model not loaded"))
    assert run(server, "--out", str(tmp_path / "p.json"), INSTRUCTION) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("leracs: error: ") and "HTTP 500: model not loaded" in err and "\n" not in err


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--setting", "kitchen"], "unknown setting 'kitchen'"),
        (["--seed", "-1"], "seed must be a non-negative integer"),
        (["--planner", "magic"], "unknown planner 'magic'"),
        (["--planner", "openai", "--repairs", "-1"], "must be 0 or more"),
        (["--planner", "llamacpp", "--max-reply-tokens", "0"], "--max-reply-tokens must be at least 1"),
    ],
)
def test_bad_usage_exits_2(args: list[str], fragment: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", *args, INSTRUCTION]) == 2
    assert fragment in capsys.readouterr().err


def test_empty_instruction_and_folder_out_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--planner", "openai", "  "]) == 2
    assert "instruction is empty" in capsys.readouterr().err
    assert main(["plan", "--planner", "openai", "--out", str(tmp_path), INSTRUCTION]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_no_model_configured_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--planner", "openai", "--base-url", "http://127.0.0.1:9/v1", INSTRUCTION]) == 2
    assert "LERACS_MODEL" in capsys.readouterr().err
