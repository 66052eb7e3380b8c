"""The conversation through the HTTP API (what the web page sends), with the symbolic planner."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from leracs.planning.registry import make_planner
from leracs.ui.web.app import create_app
from tests.session.conftest import fake_service


def _planned(client: TestClient, text: str) -> str:
    sid = client.post("/api/sessions", json={"snapshot": True}).json()["session_id"]
    assert client.post(f"/api/sessions/{sid}/approve").status_code == 200
    reply = client.post(f"/api/sessions/{sid}/instruction", json={"text": text})
    assert reply.status_code == 200, reply.text
    return str(sid)


def test_a_question_and_a_negation_keep_a_plan_to_approve(tmp_path: Path) -> None:
    service = fake_service(tmp_path, planner=make_planner("symbolic"))
    with TestClient(create_app(service)) as client:
        sid = _planned(client, "Put the red cube in the red case")
        steps = len(client.get(f"/api/sessions/{sid}").json()["plan"]["task_cohesion"]["task_sequence"])
        text = "Why does the red cube go into the red case? Don't put it in the red case."
        reply = client.post(f"/api/sessions/{sid}/feedback", json={"text": text})
        assert reply.status_code == 200, reply.text
        detail = client.get(f"/api/sessions/{sid}").json()
        assert len(detail["plan"]["task_cohesion"]["task_sequence"]) == steps == 8
        assert "approve" in detail["allowed"]
        assert "Where should it go instead" in detail["turns"][-2]["text"]
        assert client.post(f"/api/sessions/{sid}/approve").status_code == 200


def test_approve_without_a_plan_that_can_run_is_409_and_not_allowed(tmp_path: Path) -> None:
    service = fake_service(tmp_path, planner=make_planner("symbolic"))
    with TestClient(create_app(service)) as client:
        sid = _planned(client, "put the cube in the red case")  # the planner asks which cube
        detail = client.get(f"/api/sessions/{sid}").json()
        assert detail["summary"]["state"] == "plan_review" and "approve" not in detail["allowed"]
        refused = client.post(f"/api/sessions/{sid}/approve")
        assert refused.status_code == 409
        assert "the planner asks" in refused.json()["error"] and "answer it" in refused.json()["error"]
        assert client.post(f"/api/sessions/{sid}/feedback", json={"text": "the blue one"}).status_code == 200
        assert "approve" in client.get(f"/api/sessions/{sid}").json()["allowed"]
