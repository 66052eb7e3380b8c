"""The web API's WebSocket carries a recovery as it happens (the page shows these turns)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from leracs.ui.web.app import create_app
from tests.session.conftest import fake_service


def test_the_websocket_carries_the_recovery_turns_and_the_new_plan_is_approved_over_rest(tmp_path: Path) -> None:
    service = fake_service(tmp_path / "out", threaded=True, move_s=0.002)
    robot = service.rig.robot
    with TestClient(create_app(service)) as client:
        sid = client.post("/api/sessions", json={"snapshot": True}).json()["session_id"]
        client.post(f"/api/sessions/{sid}/approve")
        client.post(f"/api/sessions/{sid}/instruction", json={"text": "put the red cube in the red case"})
        client.post(f"/api/sessions/{sid}/approve")
        robot.objects["3"] = robot.objects["3"] + np.array([0.07, 0.0, 0.0])  # type: ignore[attr-defined]
        with client.websocket_connect(f"/api/sessions/{sid}/ws") as ws:
            assert ws.receive_json()["type"] == "hello"
            assert client.post(f"/api/sessions/{sid}/execute").status_code == 202
            seen: list[dict] = []  # type: ignore[type-arg]
            while not any(m["type"] == "state" and m["state"] == "plan_review" for m in seen):
                seen.append(ws.receive_json())
        turns = [m["turn"] for m in seen if m["type"] == "turn"]
        recovery = [t for t in turns if "recovery" in t["data"]]
        # Worded for people over the WebSocket; the session's own text is behind "details".
        assert recovery[0]["text"].startswith("Something is not as planned: step 1 (looking at the markers) failed:")
        details = recovery[0]["data"]["details"]
        assert details.startswith("Something is not as planned: step 1 all_update() failed (moved)")
        assert recovery[0]["data"]["recovery"] == {
            "number": 1,
            "max": 2,
            "kind": "moved",
            "text": recovery[0]["data"]["recovery"]["text"],
            "markers": ["3"],
        }
        kinds = [t["kind"] for t in turns]
        assert kinds.index("image") < kinds.index("plan") < kinds.index("outcome")
        assert any(t["kind"] == "plan" and t["data"]["recovery"]["number"] == 1 for t in turns)
        assert "approve" in client.get(f"/api/sessions/{sid}").json()["allowed"]
        assert client.post(f"/api/sessions/{sid}/approve").json()["state"] == "plan_approved"
        assert client.post(f"/api/sessions/{sid}/execute").status_code == 202
        deadline = time.monotonic() + 10.0
        while client.get(f"/api/sessions/{sid}").json()["executing"] and time.monotonic() < deadline:
            time.sleep(0.02)
        detail = client.get(f"/api/sessions/{sid}").json()
        assert detail["outcome"]["goal_reached"] and detail["outcome"]["recoveries"] == 1
    service.close()
