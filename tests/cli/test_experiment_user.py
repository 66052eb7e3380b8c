"""``leracs experiment validation --user``: which simulated user gives the feedback."""

from __future__ import annotations

import json
from pathlib import Path

import typer
from typer.testing import CliRunner

from leracs.errors import UsageError
from leracs.experiments.validation import USER_KINDS
from tests.cli.test_usage_errors import assert_one_line_usage_error, leracs


def app() -> typer.Typer:
    from leracs.cli.experiment import register

    group = typer.Typer()
    register(group)
    return group


def test_the_help_names_every_simulated_user() -> None:
    result = CliRunner().invoke(app(), ["experiment", "validation", "--help"])
    assert result.exit_code == 0, result.output
    assert "--user" in result.output
    for kind in USER_KINDS:
        assert kind in result.output


def test_an_unknown_user_is_a_usage_error_naming_the_kinds(tmp_path: Path) -> None:
    result = CliRunner().invoke(app(), ["experiment", "validation", "--user", "robot", "--out", str(tmp_path)])
    assert isinstance(result.exception, UsageError)
    message = str(result.exception)
    assert "unknown simulated user 'robot'" in message and "choose one of: human, restating" in message
    assert not (tmp_path / "run.json").exists()


def test_an_unknown_user_through_the_installed_script_is_one_line(tmp_path: Path) -> None:
    result = leracs("experiment", "validation", "--user", "Human", "--out", str(tmp_path))
    assert_one_line_usage_error(result, "unknown simulated user 'Human'", "human, restating")


def test_the_chosen_user_runs_the_trials_and_is_stored_with_the_run(tmp_path: Path) -> None:
    kind = "restating"  # not the default, so the option must reach the run
    args = ["experiment", "validation", "--settings", "simple", "--scenarios", "6", "--trials", "1"]
    args += ["--workers", "1", "--no-files", "--seed", "5", "--user", kind, "--out", str(tmp_path)]
    result = CliRunner().invoke(app(), args)
    assert result.exit_code == 0, result.output
    assert f"{kind} user" in result.output
    assert "[1/1] clean simple s6 t1: TSE 1" in result.output
    identity = json.loads((tmp_path / "run.json").read_text())["identity"]
    assert identity["user"] == kind

    # A run resumed with the other user would mix two users' trials in one results file.
    other = next(k for k in USER_KINDS if k != kind)
    mixed = CliRunner().invoke(app(), [*args[:-4], "--user", other, "--out", str(tmp_path)])
    assert mixed.exit_code != 0
    assert f"user {kind!r} -> {other!r}" in str(mixed.exception)
