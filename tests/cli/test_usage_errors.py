"""Usage errors through the installed ``leracs`` script: one line on stderr, exit status 2.

These run the console script that pip installed (not ``main()``), so they catch what the
installed Typer and click versions do to an exception that escapes: a traceback, exit 1.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
SCRIPT = Path(sys.executable).parent / "leracs"
COMMANDS = ["chat", "serve", "demo", "snapshot", "detect", "label", "plan", "execute", "export", "calibrate", "report"]


def leracs(*args: str) -> subprocess.CompletedProcess[str]:
    assert SCRIPT.exists(), f"the leracs script is not installed next to {sys.executable}; run scripts/setup.sh"
    env = {**os.environ, "PYTHONPATH": f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    return subprocess.run(
        [str(SCRIPT), *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
        stdin=subprocess.DEVNULL,
    )


def assert_one_line_usage_error(result: subprocess.CompletedProcess[str], *expected: str) -> None:
    lines = result.stderr.splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr and lines[0].startswith("leracs")
    for text in expected:
        assert text in lines[0]


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["plan", "--bogus", "x"], ["No such option: --bogus", "leracs plan --help"]),
        (["plan"], ["Missing argument", "instruction"]),
        (["nosuchcmd"], ["No such command 'nosuchcmd'"]),
        (["--bogus"], ["No such option: --bogus"]),
        (["plan", "x", "--seed"], ["'--seed' requires an argument"]),
        (["plan", "x", "--retries", "abc"], ["Invalid value for '--retries'"]),
        (["snapshot", "--width", "5"], ["Invalid value for '--width'"]),
        (["experiment", "nosuch"], ["No such command 'nosuch'"]),
        (["plan", "x", "extra", "words"], ["unexpected extra argument"]),
    ],
)
def test_click_usage_errors_print_one_line_and_exit_2(args: list[str], expected: list[str]) -> None:
    assert_one_line_usage_error(leracs(*args), *expected)


@pytest.mark.parametrize("command", COMMANDS)
def test_an_unknown_option_of_every_command_is_one_line(command: str) -> None:
    assert_one_line_usage_error(leracs(command, "--no-such-option"), "No such option: --no-such-option")


def test_our_own_usage_errors_are_one_line() -> None:
    assert_one_line_usage_error(leracs("snapshot", "--setting", "nope"), "unknown setting 'nope'", "simple")
    assert_one_line_usage_error(leracs("snapshot", "--seed", "-3"), "seed must be a non-negative integer")


def test_a_group_without_its_command_prints_its_help_and_exits_2() -> None:
    for args in ([], ["experiment"]):
        result = leracs(*args)
        assert result.returncode == 2 and "Traceback" not in result.stderr
        assert "Usage: leracs" in result.stderr and "Commands:" in result.stderr


def test_help_exits_0() -> None:
    result = leracs("plan", "--help")
    assert result.returncode == 0 and "Usage: leracs plan" in result.stdout and result.stderr == ""
