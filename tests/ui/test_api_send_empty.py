"""The page's Send with nothing typed (``POST /say`` with empty text), with the symbolic
planner: on the plan under review it is read as an empty line is in the terminal."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from leracs.planning.registry import make_planner
from leracs.ui.web.app import create_app
from tests.session.conftest import fake_service


def _say(client: TestClient, sid: str, text: str) -> list[str]:
    """Send *text*; the robot's turns it added."""
    before = len(client.get(f"/api/sessions/{sid}").json()["turns"])
    reply = client.post(f"/api/sessions/{sid}/say", json={"text": text})
    assert reply.status_code == 200, reply.text
    turns = client.get(f"/api/sessions/{sid}").json()["turns"][before:]
    return [t["text"] for t in turns if t["role"] == "robot"]


def _session(client: TestClient, instruction: str) -> str:
    sid = str(client.post("/api/sessions", json={"snapshot": True}).json()["session_id"])
    assert client.post(f"/api/sessions/{sid}/approve").status_code == 200
    assert client.post(f"/api/sessions/{sid}/say", json={"text": instruction}).status_code == 200
    return sid


def test_an_empty_send_on_an_open_question_says_how_to_go_on(tmp_path: Path) -> None:
    service = fake_service(tmp_path, planner=make_planner("symbolic"))
    with TestClient(create_app(service)) as client:
        sid = _session(client, "put the cube in the red case")  # the planner asks which cube
        first, second = _say(client, sid, ""), _say(client, sid, "")
        options = [t for t in first + second if "red cube (marker 3)" in t and "blue cube (marker 4)" in t]
        assert len(options) == 2 and options[0] != options[1]  # never the same line again
        assert not any("the planner asks" in t for t in first + second)
        detail = client.get(f"/api/sessions/{sid}").json()
        assert detail["summary"]["state"] == "plan_review" and "approve" not in detail["allowed"]
        assert client.post(f"/api/sessions/{sid}/approve").status_code == 409  # still nothing to approve
        _say(client, sid, "the blue one")
        assert client.get(f"/api/sessions/{sid}").json()["plan"]["task_cohesion"]["task_sequence"]


def test_an_empty_send_on_a_plan_that_can_run_approves_it(tmp_path: Path) -> None:
    service = fake_service(tmp_path, planner=make_planner("symbolic"))
    with TestClient(create_app(service)) as client:
        sid = _session(client, "Put the red cube in the blue case")
        _say(client, sid, "")
        assert client.get(f"/api/sessions/{sid}").json()["summary"]["state"] == "plan_approved"
