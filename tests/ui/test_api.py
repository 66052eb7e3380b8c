import time
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from leracs.errors import UsageError
from leracs.ui.web.app import MAX_BODY_BYTES, check_bind, create_app
from tests.session.conftest import fake_service


def _wait_until_idle(client: TestClient, sid: str, timeout_s: float = 10.0) -> dict:  # type: ignore[type-arg]
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        detail = client.get(f"/api/sessions/{sid}").json()
        if not detail["executing"]:
            return detail  # type: ignore[no-any-return]
        time.sleep(0.02)
    raise AssertionError("the execution did not end")


def _to_approved_plan(client: TestClient) -> str:
    response = client.post("/api/sessions", json={"snapshot": True})
    assert response.status_code == 201, response.text
    sid = response.json()["session_id"]
    assert response.json()["state"] == "environment_review"
    assert client.post(f"/api/sessions/{sid}/approve").json()["state"] == "awaiting_instruction"
    r = client.post(f"/api/sessions/{sid}/instruction", json={"text": "put the red cube in the red case"})
    assert r.status_code == 200 and r.json()["state"] == "plan_review"
    assert client.post(f"/api/sessions/{sid}/approve").json()["allowed"] == [
        "snapshot",
        "instruction",
        "execute",
        "close",
    ]
    return sid  # type: ignore[no-any-return]


def test_the_rest_flow_with_websocket_progress(client: TestClient) -> None:
    sid = _to_approved_plan(client)
    with client.websocket_connect(f"/api/sessions/{sid}/ws") as ws:
        assert ws.receive_json()["type"] == "hello"
        r = client.post(f"/api/sessions/{sid}/execute")
        assert r.status_code == 202 and r.json()["state"] == "executing"
        seen: list[dict] = []  # type: ignore[type-arg]
        while not any(m["type"] == "turn" and m["turn"]["kind"] == "outcome" for m in seen):
            seen.append(ws.receive_json())
    steps = [m["step"] for m in seen if m["type"] == "step"]
    assert [s["index"] for s in steps if s["status"] == "done"] == list(range(8))
    outcome = next(m["turn"] for m in seen if m["type"] == "turn" and m["turn"]["kind"] == "outcome")
    assert outcome["data"]["goal_reached"] is True
    detail = _wait_until_idle(client, sid)
    assert detail["summary"]["state"] == "awaiting_instruction" and detail["outcome"]["goal_reached"]
    assert len(detail["steps"]) == 16
    image = client.get(f"/api/sessions/{sid}/files/{detail['images']['annotated']}")
    assert image.status_code == 200 and image.content.startswith(b"\x89PNG")
    plan = client.get(f"/api/sessions/{sid}/files/0.json")
    assert plan.status_code == 200 and plan.json()["task_cohesion"]["task_sequence"][0] == "all_update()"
    env = client.get(f"/api/sessions/{sid}/environment").json()
    assert env["environment"]["object_states"]['<red_cube(marker_id:"3")>'].startswith("inside_something")
    assert set(env["markers"]) == {"1", "2", "3", "4"}
    assert [s["id"] for s in client.get("/api/sessions").json()] == [sid]
    turns = client.get(f"/api/sessions/{sid}/turns", params={"after": 3}).json()
    assert turns[0]["seq"] == 4


def test_a_second_execute_while_one_runs_is_409(tmp_path: Path) -> None:
    service = fake_service(tmp_path, threaded=True, move_s=0.1)
    with TestClient(create_app(service)) as client:
        first = _to_approved_plan(client)
        second = _to_approved_plan(client)
        assert client.post(f"/api/sessions/{first}/execute").status_code == 202
        again = client.post(f"/api/sessions/{second}/execute")
        assert again.status_code == 409
        assert "the robot is executing a plan" in again.json()["error"] and first in again.json()["error"]
        same = client.post(f"/api/sessions/{first}/execute")
        assert same.status_code == 409 and "executing" in same.json()["error"]
        assert client.post(f"/api/sessions/{second}/snapshot").status_code == 409
        started = client.post("/api/sessions", json={"snapshot": True})
        assert started.status_code == 201 and started.json()["state"] == "new"
        assert started.json()["turns"][-1]["text"].startswith("No snapshot yet: the robot is executing")
        assert client.post("/api/camera", json={"camera": "wrist"}).status_code == 409
        assert client.post(f"/api/sessions/{first}/cancel").json()["message"].startswith("cancelling")
        detail = _wait_until_idle(client, first)
        assert detail["outcome"]["failure"].endswith("cancelled by the user")
        assert client.post(f"/api/sessions/{second}/execute").status_code == 202
        done = _wait_until_idle(client, second)
        if not done["outcome"]["goal_reached"]:
            # The cancel landed while the first run held the cube: the second run finds the
            # table changed, looks again and offers a new plan toward the same goal.
            assert done["outcome"]["recoveries"] == 1 and done["summary"]["state"] == "plan_review", done["outcome"]
            assert client.post(f"/api/sessions/{second}/approve").status_code == 200
            assert client.post(f"/api/sessions/{second}/execute").status_code == 202
            done = _wait_until_idle(client, second)
        assert done["outcome"]["goal_reached"], done["outcome"]
    service.close()


def test_bad_json_oversized_bodies_and_bad_fields(client: TestClient) -> None:
    sid = client.post("/api/sessions", json={"snapshot": True}).json()["session_id"]
    bad = client.post(
        f"/api/sessions/{sid}/feedback", content=b'{"text": ', headers={"content-type": "application/json"}
    )
    assert bad.status_code == 400 and bad.json()["error"].startswith("malformed JSON")
    big = client.post(
        f"/api/sessions/{sid}/feedback",
        content=b"x" * (MAX_BODY_BYTES + 1),
        headers={"content-type": "application/json"},
    )
    assert big.status_code == 413 and "too large" in big.json()["error"]

    def chunks():  # no Content-Length: the limit still holds
        for _ in range(70):
            yield b"x" * 1024

    streamed = client.post(
        f"/api/sessions/{sid}/feedback", content=chunks(), headers={"content-type": "application/json"}
    )
    assert streamed.status_code == 413 and streamed.json()["error"].startswith("request body is too large")
    long = client.post(f"/api/sessions/{sid}/feedback", json={"text": "y" * 2001})
    assert long.status_code == 422 and "text" in long.json()["error"]
    extra = client.post("/api/sessions", json={"planner": None, "nonsense": 1})
    assert extra.status_code == 422
    wrong = client.post(f"/api/sessions/{sid}/execute")
    assert wrong.status_code == 409 and "allowed: snapshot, feedback, approve, close" in wrong.json()["error"]
    planner = client.post("/api/sessions", json={"planner": "nope"})
    assert planner.status_code == 422 and "unknown planner" in planner.json()["error"]
    camera = client.post("/api/camera", json={"camera": "ceiling"})
    assert camera.status_code == 422 and "choose one of: top, wrist" in camera.json()["error"]


def test_unknown_sessions_and_files(client: TestClient) -> None:
    missing = client.get("/api/sessions/nope")
    assert missing.status_code == 404 and "unknown session 'nope'" in missing.json()["error"]
    assert client.post("/api/sessions/nope/snapshot").status_code == 404
    assert client.get("/api/sessions/bad.id!").status_code == 422
    sid = client.post("/api/sessions", json={"snapshot": True}).json()["session_id"]
    for path in ("../sessions.db", "images/none.png", "%2e%2e/sessions.db"):
        assert client.get(f"/api/sessions/{sid}/files/{path}").status_code == 404
    with pytest.raises(WebSocketDisconnect), client.websocket_connect("/api/sessions/nope/ws") as ws:
        ws.receive_json()


def test_the_token_is_required_on_every_request(tmp_path: Path) -> None:
    service = fake_service(tmp_path, threaded=True)
    token = "s3cret-token"
    with TestClient(create_app(service, token=token)) as client:
        assert client.get("/api/sessions").status_code == 401
        assert client.get("/api/sessions", headers={"Authorization": "Bearer wrong-token"}).status_code == 401
        assert client.get("/").status_code == 401
        assert client.get("/api/sessions", headers={"Authorization": f"Bearer {token}"}).status_code == 200
        assert client.get("/api/sessions", headers={"X-Leracs-Token": token}).status_code == 200
        assert client.get("/api/sessions", params={"token": token}).status_code == 200
        page = client.get("/", params={"token": token})
        assert page.status_code == 200 and "leracs_token" in page.headers["set-cookie"]
        assert client.get("/api/sessions").status_code == 200  # the page's cookie
        client.cookies.clear()
        with pytest.raises(WebSocketDisconnect), client.websocket_connect("/api/sessions/x/ws") as ws:
            ws.receive_json()
    service.close()


def test_a_public_address_needs_a_token() -> None:
    for host in ("127.0.0.1", "localhost", "::1", "127.0.0.2"):
        check_bind(host, None)
    with pytest.raises(UsageError, match=r"refusing to serve on 0\.0\.0\.0 without a token"):
        check_bind("0.0.0.0", None)
    with pytest.raises(UsageError, match="LERACS_TOKEN"):
        check_bind("192.0.2.7", "")
    check_bind("0.0.0.0", "long-enough")
    with pytest.raises(UsageError, match="at least 8"):
        check_bind("0.0.0.0", "short")


def test_the_page_buttons_and_openapi(client: TestClient) -> None:
    page = client.get("/").text
    for button in ("Start system", "Re-initialise robot", "Refresh", "Run detection", "Change camera"):
        assert button in page
    assert client.get("/static/app.js").status_code == 200
    spec = client.get("/openapi.json").json()
    for path in (
        "/api/sessions",
        "/api/sessions/{session_id}/snapshot",
        "/api/sessions/{session_id}/environment",
        "/api/sessions/{session_id}/instruction",
        "/api/sessions/{session_id}/feedback",
        "/api/sessions/{session_id}/approve",
        "/api/sessions/{session_id}/execute",
    ):
        assert path in spec["paths"]
    assert client.post("/api/robot/reinitialise").status_code == 200
    assert client.post("/api/camera", json={"camera": "wrist"}).json()["camera"] == "wrist"
    live = client.get("/api/camera/live.png")
    assert live.status_code == 200 and live.headers["content-type"] == "image/png"
    assert client.get("/api/options").json()["cameras"] == ["top", "wrist"]
