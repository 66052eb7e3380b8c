"""The whole persona experiment on the simulated FR3 with perception and the offline planner:
offline profile personas, scripted chat personas, the OpenAI-compatible path, resuming,
worker processes and the command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from leracs.errors import UsageError
from leracs.experiments.personas.models import load_personas
from leracs.experiments.personas.rows import read_rows
from leracs.experiments.personas.runner import (
    PersonaRunConfig,
    category_rates,
    parse_persona_model,
    rates_text,
    run_experiment,
)
from leracs.planning.chat.base import Role
from leracs.planning.chat.registry import ChatOptions
from leracs.planning.chat.scripted import ScriptedChatModel
from leracs.session.store import Store
from tests.experiments.personas.conftest import THESIS_RATINGS_REPLY
from tests.planning.fake_openai_server import FakeOpenAIServer, Scripted

SABOTEUR = json.dumps(
    {"personas": [{"name": "Malik Johnson", "type": "Saboteur", "age": 29, "gender": "Male",
                   "occupation": "Security tester", "description": "Likes loopholes; sceptical; provocative."}]}
)
BFI = "2 1 4 1 2 3 2 2 3 5"


def _measures(rows: list) -> list[tuple]:  # type: ignore[type-arg]
    return [(r.persona_id, r.scenario, r.instruction, r.env_conversion, r.task_conversion, r.tries, r.errors,
             r.ratings_before, r.ratings_after) for r in rows]


def test_offline_personas_through_real_sessions(tmp_path: Path) -> None:
    config = PersonaRunConfig(out=tmp_path / "a", personas=2, settings=("simple",), scenarios=(1, 7),
                              bfi_repeats=2, candidate_sets=2)
    lines: list[str] = []
    summary = run_experiment(config, echo=lines.append)
    rows = summary.rows
    assert len(rows) == 4 and not any(r.failed for r in rows)
    assert {r.persona_kind for r in rows} == {"profile"} and {r.category for r in rows} == {"saboteur", "child"}
    assert all(r.planner == "symbolic" and r.interpreter == "perception" for r in rows)
    child = [r for r in rows if r.category == "child"]
    assert all(r.tries == 1 and r.env_rounds == r.task_rounds == 0 for r in child)  # approves everything
    assert child[0].instruction.startswith("Hey robot, can you please give me the red block")
    assert all(r.usefulness_before is not None and r.satisfaction_after is not None for r in rows)
    personas = load_personas(tmp_path / "a" / "personas.json")
    assert len(personas.personas) == 2 and all(p.bfi10 is not None for p in personas.personas)
    assert summary.report is not None and summary.report.is_file()
    store = Store(tmp_path / "a" / "sessions" / "0001")
    try:
        sessions = store.sessions()
        assert len(sessions) == 2
        turns = store.load(sessions[0].id).turns
        assert any(t.kind.value == "instruction" for t in turns) and any(t.kind.value == "environment" for t in turns)
    finally:
        store.close()
    assert "saboteur" in rates_text(rows) and set(category_rates(rows)) == {"saboteur", "child"}
    # a second run in the same folder skips what is done
    again = run_experiment(config, echo=lines.append)
    assert _measures(again.rows) == _measures(rows)
    assert any(line.startswith("resuming: 4 trials") for line in lines)
    with pytest.raises(UsageError, match="planner"):
        run_experiment(PersonaRunConfig(**{**config.__dict__, "planner": "openai"}))
    # the same seed gives the same experiment
    other = run_experiment(PersonaRunConfig(**{**config.__dict__, "out": tmp_path / "b", "report": False}))
    assert _measures(other.rows) == _measures(rows)


def _trial(instruction: str, env: tuple[str, ...] = ("Yes",), plan: tuple[str, ...] = ("Yes",)) -> list[str]:
    return [THESIS_RATINGS_REPLY, *env, instruction, *plan, THESIS_RATINGS_REPLY]


def test_scripted_chat_personas(tmp_path: Path) -> None:
    script = [
        SABOTEUR,
        BFI,
        *_trial("Please hand me the red cube with marker ID \"3\"."),
        *_trial("Put the blue cube in the red case.",
                plan=("New instruction: \"Put the blue cube (marker 4) in the blue case.\"", "Yes")),
    ]
    model = ScriptedChatModel(script)
    config = PersonaRunConfig(out=tmp_path, personas=1, settings=("simple",), scenarios=(1, 7), bfi_repeats=1,
                              candidate_sets=1, persona_model="scripted", report=False)
    summary = run_experiment(config, model=model)
    assert model.remaining == 0
    first, second = summary.rows
    assert first.persona_kind == "chat:scripted" and first.category == "saboteur"
    assert (first.env_conversion, first.task_conversion, first.tries, first.errors) == (1, 1, 1, 0)
    assert first.usefulness_before == pytest.approx(1.8) and first.satisfaction_after == pytest.approx(1.5)
    assert second.errors_instruction_contradicts == 1 and second.task_rounds == 1
    assert second.instruction == "Put the blue cube in the red case." and second.instructions == 2
    assert second.task_conversion == 1 and second.tries == 2
    trial_requests = [r for r in model.requests if r.messages[0].role is Role.SYSTEM]
    system = trial_requests[0].messages[0].content
    assert "Malik Johnson" in system and "BFI-10" in system and "traits (1-5)" in system
    asked = [m.content for r in trial_requests for m in r.messages if m.role is Role.USER]
    assert any("Received environment description" in a and "What you see on the table" in a for a in asked)
    assert any(a.startswith("Received response:") and "all_update()" in a for a in asked)
    assert any("van der Laan" in a and "hand you one of the blocks" in a for a in asked)


def test_openai_compatible_personas(tmp_path: Path, server: FakeOpenAIServer) -> None:
    server.push(SABOTEUR, BFI, *(Scripted(content=c) for c in _trial("Give me the red cube, please.")))
    config = PersonaRunConfig(out=tmp_path, personas=1, settings=("simple",), scenarios=(6,), bfi_repeats=1,
                              candidate_sets=1, persona_model="openai:fake-model",
                              chat=ChatOptions(base_url=server.base_url, max_retries=0), report=False)
    summary = run_experiment(config)
    (row,) = summary.rows
    assert row.persona_kind == "chat:openai:fake-model" and not row.failed
    assert row.task_conversion == 1 and row.usefulness_before == pytest.approx(1.8)
    assert server.requests[0]["response_format"]["type"] == "json_schema"
    trial = server.requests[2]
    assert trial["messages"][0]["role"] == "system" and "Malik Johnson" in trial["messages"][0]["content"]
    assert trial["model"] == "fake-model" and len(server.requests) == 2 + 5


def test_a_chat_error_becomes_a_failed_row_and_is_retried(tmp_path: Path) -> None:
    config = PersonaRunConfig(out=tmp_path, personas=1, settings=("simple",), scenarios=(6,), bfi_repeats=1,
                              candidate_sets=1, persona_model="scripted", report=False)
    broken = run_experiment(config, model=ScriptedChatModel([SABOTEUR, BFI, THESIS_RATINGS_REPLY]))
    (row,) = broken.rows
    assert row.failed and "no reply left" in row.error
    # the personas of the first run are used again; only the failed trial runs
    fixed = run_experiment(config, model=ScriptedChatModel(_trial("Give me the red cube.")))
    assert [r.failed for r in fixed.rows] == [False]


def test_worker_processes(tmp_path: Path) -> None:
    config = PersonaRunConfig(out=tmp_path, personas=2, settings=("simple",), scenarios=(2,), bfi_repeats=1,
                              candidate_sets=1, workers=2, report=False)
    summary = run_experiment(config)
    assert sorted(r.persona_id for r in summary.rows) == ["0001", "0002"]
    assert not any(r.failed for r in summary.rows)
    assert len(read_rows(summary.results)) == 2


def test_persona_model_names(tmp_path: Path) -> None:
    assert parse_persona_model("offline") == ("offline", None)
    assert parse_persona_model("openai:gpt-4o") == ("openai", "gpt-4o")
    with pytest.raises(UsageError, match="offline"):
        parse_persona_model("gpt-4o")
    out = tmp_path / "unused"
    with pytest.raises(UsageError, match="no scenario 11"):
        run_experiment(PersonaRunConfig(out=out, settings=("simple",), scenarios=(11,)))
    assert not out.exists()


def test_the_command(tmp_path: Path) -> None:
    from leracs.cli.personas import register

    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """experiments"""

    register(app)
    out = tmp_path / "cli"
    result = CliRunner().invoke(
        app,
        ["personas", "--personas", "1", "--settings", "simple", "--scenarios", "6", "--out", str(out),
         "--bfi-repeats", "1", "--candidate-sets", "1"],
    )
    assert result.exit_code == 0, result.output
    assert "task conversion" in result.output and (out / "persona_results.csv").is_file()
    assert (out / "report" / "report.md").is_file()
    bad = CliRunner().invoke(app, ["personas", "--persona-model", "nonsense", "--out", str(out)])
    assert bad.exit_code != 0 and isinstance(bad.exception, UsageError)


def test_approved_plans_can_be_executed(tmp_path: Path) -> None:
    config = PersonaRunConfig(out=tmp_path, personas=1, settings=("simple",), scenarios=(7,), bfi_repeats=1,
                              candidate_sets=1, execute=True, report=False)
    (row,) = run_experiment(config).rows
    assert row.task_conversion == 1 and row.executed == 1 and row.executed_goal == 1


def test_the_object_catalogue_is_checked_before_any_trial() -> None:
    from leracs.perception.errors import PerceptionError

    assert PersonaRunConfig(objects="tabletop").validate().objects == "tabletop"
    with pytest.raises(PerceptionError, match="unknown object catalogue 'kitchen'; packaged: "):
        PersonaRunConfig(objects="kitchen").validate()
    with pytest.raises(UsageError, match="perception interpreter only"):
        PersonaRunConfig(objects="tabletop", interpreter="ground_truth").validate()
