"""--objects: the perception interpreter reads the deployment's object catalogue."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from leracs.errors import UsageError
from leracs.session.interpret import INTERPRETERS, PerceptionConfig
from leracs.session.perception_interpreter import PerceptionInterpreter
from leracs.session.service import ServiceConfig


def _kinds(interpreter: object) -> set[str]:
    assert isinstance(interpreter, PerceptionInterpreter)
    return {entry.kind.value for entry in interpreter.describer.catalogue.kinds}


def test_a_packaged_catalogue_by_name_has_no_fuse_rack_kinds() -> None:
    tabletop = INTERPRETERS.create("perception", PerceptionConfig(objects="tabletop"))
    default = INTERPRETERS.create("perception")
    assert "dummy_fuse" not in _kinds(tabletop) and "fuse_holder" not in _kinds(tabletop)
    assert {"cube", "case"} <= _kinds(tabletop)
    assert _kinds(tabletop) != _kinds(default)


def test_objects_with_another_interpreter_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="perception interpreter only"):
        ServiceConfig(root=tmp_path, interpreter="ground_truth", objects="tabletop").validate()


def test_chat_with_a_missing_catalogue_file_prints_one_line(tmp_path: Path) -> None:
    script = Path(sys.executable).with_name("leracs")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")}
    done = subprocess.run(
        [str(script), "chat", "--setting", "simple", "--objects", str(tmp_path / "nope.json"), "--out", str(tmp_path)],
        input="q\n",
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert done.returncode == 2, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "nope.json" in lines[0], done.stderr
