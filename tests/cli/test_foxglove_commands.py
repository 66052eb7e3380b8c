"""``execute --out``, ``serve --foxglove`` and ``export``, run as a user runs them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from leracs.cli import main
from tests.session.foxglove_client import LiveClient
from tests.session.mcap_read import read_mcap

ENV = {**os.environ, "MUJOCO_GL": "egl"}
SHORT_PLAN = ["all_update()", "init_constraints()", 'move_to_marker("3")', 'grasp("open")', 'pick("3")']


def test_execute_records_under_out_and_never_beside_the_plan(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plans, out = tmp_path / "plans", tmp_path / "out"
    plans.mkdir()
    plan = plans / "pick.json"
    plan.write_text(json.dumps({"task_cohesion": {"task_sequence": SHORT_PLAN}}))
    args = ["execute", str(plan), "--setting", "simple", "--seed", "0", "--out", str(out)]
    assert main(args) == 0
    printed = capsys.readouterr().out.splitlines()
    folder = out / "pick" / "recordings"
    assert f"mcap: {folder / '0.mcap'}" in printed
    assert any(line.startswith(f"recording: {folder / '0.mp4'} (") for line in printed)
    assert sorted(p.name for p in plans.iterdir()) == ["pick.json"]
    recording = read_mcap(folder / "0.mcap")
    assert {"/joint_states", "/tf", "/camera/front/image", "/plan/steps", "/scene"} <= set(recording.schemas)
    assert len(recording.values("/plan/steps")) == 2 * len(SHORT_PLAN)
    assert len(recording.values("/scene")[0].entities) == 4  # the simulator's ground truth
    first = (folder / "0.mcap").read_bytes()
    assert main(args) == 0  # a second run is numbered on; nothing is overwritten
    assert (folder / "1.mcap").is_file() and (folder / "0.mcap").read_bytes() == first


def test_serve_foxglove_streams_the_idle_arm_on_loopback(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "leracs", "serve", "--port", "0", "--out", str(tmp_path)]
    command += ["--setting", "simple", "--interpreter", "ground_truth", "--foxglove", "--foxglove-port", "0"]
    server = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, env=ENV)
    try:
        assert server.stderr is not None
        url = ""
        deadline = time.monotonic() + 120
        while not url and time.monotonic() < deadline:
            line = server.stderr.readline()
            assert line or server.poll() is None, "serve ended before the Foxglove server started"
            if line.startswith("Foxglove live on "):
                url = line.split()[3]
        assert url.startswith("ws://127.0.0.1:")
        client = LiveClient(url)
        try:
            assert client.ready.wait(30) and client.error is None, client.error
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not (
                client.counts["/camera/front/image"] and client.counts["/joint_states"]
            ):
                time.sleep(0.2)
        finally:
            client.stop()
        assert client.counts["/camera/front/image"] >= 1 and client.counts["/joint_states"] >= 1
        assert client.payloads["/camera/front/image"].find(b"\xff\xd8") >= 0  # a JPEG inside
        assert b"fr3_joint1" in client.payloads["/joint_states"]
    finally:
        server.terminate()
        server.wait(timeout=30)


def test_export_of_an_unknown_session_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", "nope", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"leracs: no session database {tmp_path / 'sessions.db'}; give the --out folder the sessions were stored in"
    )
