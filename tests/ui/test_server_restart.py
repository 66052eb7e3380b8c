"""`leracs serve` killed with SIGKILL mid-session keeps every acknowledged turn.

The server runs as a subprocess on the default stack (simulated complex setting, wrist
camera, perception, offline planner); a turn counts as acknowledged once a response
carrying it has been received.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx

from tests.ui.server import free_port

STARTUP_S = 90.0


@contextmanager
def server(root: Path) -> Iterator[tuple[httpx.Client, subprocess.Popen[bytes]]]:
    port = free_port()
    env = {**os.environ, "MUJOCO_GL": "egl"}
    env.pop("LERACS_TOKEN", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "leracs", "serve", "--port", str(port), "--out", str(root)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    client = httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60.0)
    try:
        deadline = time.monotonic() + STARTUP_S
        while True:
            if proc.poll() is not None:
                raise AssertionError(f"leracs serve exited: {proc.stderr.read().decode() if proc.stderr else ''}")
            try:
                if client.get("/api/health").status_code == 200:
                    break
            except httpx.TransportError:
                pass
            if time.monotonic() > deadline:
                raise AssertionError("leracs serve did not start")
            time.sleep(0.2)
        yield client, proc
    finally:
        client.close()
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def _post(client: httpx.Client, path: str, acknowledged: list[dict[str, Any]], **kwargs: Any) -> dict[str, Any]:
    response = client.post(path, **kwargs)
    assert response.status_code in (200, 201, 202), response.text
    body: dict[str, Any] = response.json()
    acknowledged.extend(body["turns"])
    return body


def _kill(proc: subprocess.Popen[bytes]) -> None:
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL


def _assert_kept(client: httpx.Client, sid: str, acknowledged: list[dict[str, Any]]) -> dict[str, Any]:
    detail: dict[str, Any] = client.get(f"/api/sessions/{sid}").json()
    stored = {t["seq"]: t for t in detail["turns"]}
    for turn in acknowledged:
        assert stored.get(turn["seq"]) == turn, f"turn {turn['seq']} was acknowledged but is lost or changed"
    return detail


def test_a_killed_server_loses_no_acknowledged_turn(tmp_path: Path) -> None:
    root = tmp_path / "out"
    acknowledged: list[dict[str, Any]] = []
    with server(root) as (client, proc):
        sid = _post(client, "/api/sessions", acknowledged, json={"snapshot": True})["session_id"]
        _post(client, f"/api/sessions/{sid}/approve", acknowledged)
        body = _post(
            client,
            f"/api/sessions/{sid}/instruction",
            acknowledged,
            json={"text": "Sort the blocks in the cases by color"},
        )
        assert body["state"] == "plan_review"
        _kill(proc)

    with server(root) as (client, proc):
        assert [s["id"] for s in client.get("/api/sessions").json()] == [sid]
        detail = _assert_kept(client, sid, acknowledged)
        assert detail["summary"]["state"] == "plan_review" and detail["plan"] is not None
        assert detail["images"]["annotated"] == "images/0_annotated.png"
        _post(client, f"/api/sessions/{sid}/approve", acknowledged)
        assert (root / sid / "0.json").is_file()
        _post(client, f"/api/sessions/{sid}/execute", acknowledged)
        done: list[dict[str, Any]] = []
        deadline = time.monotonic() + 30
        while not done and time.monotonic() < deadline:  # kill once a step is reported done
            detail = client.get(f"/api/sessions/{sid}").json()
            done = [s for s in detail["steps"] if s["status"] == "done"]
            assert detail["executing"], "the execution ended before the kill"
        _kill(proc)

    with server(root) as (client, proc):
        detail = _assert_kept(client, sid, acknowledged)
        # The arm's state after a kill mid-execution is unknown: the session asks for a snapshot.
        assert detail["summary"]["state"] == "new" and "interrupted" in detail["turns"][-1]["text"]
        assert [s for s in detail["steps"] if s["status"] == "done"][: len(done)] == done
        _post(client, f"/api/sessions/{sid}/snapshot", acknowledged)
        assert client.get(f"/api/sessions/{sid}").json()["summary"]["state"] == "environment_review"
