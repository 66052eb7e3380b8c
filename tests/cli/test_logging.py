"""``leracs -v`` and ``LERACS_LOG`` send the package's log records to stderr; stdout stays the result."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest

from leracs import logs
from leracs.errors import UsageError
from tests.cli.test_usage_errors import assert_one_line_usage_error, leracs


def test_verbose_snapshot_logs_timings_to_stderr(tmp_path: Path) -> None:
    result = leracs("-v", "snapshot", "--out", str(tmp_path), "--width", "64", "--height", "48")
    assert result.returncode == 0, result.stderr
    assert "leracs.sim.world: world complex seed 0: built (6 objects): " in result.stderr
    assert "leracs.sim.snapshot: snapshot top 64x48: rendered" in result.stderr
    assert "DEBUG" not in result.stderr
    assert f"rgb: {tmp_path / 'rgb.png'}" in result.stdout and "leracs." not in result.stdout


def test_quiet_by_default_and_debug_from_the_environment(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    quiet = leracs("snapshot", "--out", str(tmp_path), "--width", "64", "--height", "48")
    assert quiet.returncode == 0 and quiet.stderr == ""
    monkeypatch.setenv("LERACS_LOG", "debug")
    loud = leracs("snapshot", "--out", str(tmp_path), "--width", "64", "--height", "48")
    assert loud.returncode == 0 and "DEBUG   leracs.sim.world: render top depth 64x48: " in loud.stderr


def test_a_bad_log_level_is_a_usage_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LERACS_LOG", "loud")
    assert_one_line_usage_error(leracs("snapshot", "--width", "64"), "LERACS_LOG='loud'", "debug, info")


def test_level_for() -> None:
    assert logs.level_for() == logging.WARNING
    assert logs.level_for(1) == logging.INFO and logs.level_for(2) == logging.DEBUG
    assert logs.level_for(1, "debug") == logging.DEBUG and logs.level_for(0, " Error ") == logging.WARNING
    with pytest.raises(UsageError, match="choose one of: debug, info, warning, error"):
        logs.level_for(0, "chatty")


def test_configure_is_idempotent_and_timed_logs(capsys: pytest.CaptureFixture[str]) -> None:
    logger = logging.getLogger("leracs")
    before = logger.level
    try:
        logs.configure(1)
        logs.configure(1)
        with logs.timed(logging.getLogger("leracs.test"), "work"):
            pass
        err = capsys.readouterr().err
        assert err.count("leracs.test: work: ") == 1 and err.rstrip().endswith("ms")
    finally:
        for handler in list(logger.handlers):
            logger.removeHandler(handler)
        logger.setLevel(before)
