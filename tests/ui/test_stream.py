"""The camera routes (MJPEG stream), the environment table and recordings in the API."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient

from leracs.session.service import SessionService
from tests.ui.test_api import _to_approved_plan, _wait_until_idle


def test_the_stream_is_multipart_jpeg_and_names_its_camera(client: TestClient) -> None:
    assert client.get("/api/options").json()["live_camera"] == "top"  # the fake rig has no front camera
    with client.stream("GET", "/api/camera/stream.mjpg", params={"camera": "wrist", "fps": 30, "frames": 3}) as r:
        assert r.status_code == 200
        assert r.headers["content-type"].startswith("multipart/x-mixed-replace; boundary=")
        assert r.headers["x-camera"] == "wrist"
        body = r.read()
    assert body.count(b"Content-Type: image/jpeg") == 3 and body.count(b"\xff\xd8") >= 3


def test_a_stream_of_an_unknown_camera_or_rate_is_refused(client: TestClient) -> None:
    response = client.get("/api/camera/stream.mjpg", params={"camera": "front"})
    assert response.status_code == 422 and "choose one of: top, wrist" in response.json()["error"]
    assert client.get("/api/camera/stream.mjpg", params={"fps": 100}).status_code == 422


def test_the_environment_comes_as_a_table_with_corrections_the_chat_understands(client: TestClient) -> None:
    sid = client.post("/api/sessions", json={"snapshot": True}).json()["session_id"]
    env = client.get(f"/api/sessions/{sid}/environment").json()
    rows = env["table"]
    assert [r["object"] for r in rows] == env["environment"]["objects"]
    cube = next(r for r in rows if r["marker_id"] == "3")
    assert (cube["name"], cube["colour"], cube["kind"], cube["state_words"]) == (
        "red_cube",
        "red",
        "cube",
        "on the table",
    )
    fix = next(c for c in cube["corrections"] if c["label"] == "not a cube: a rectangle")
    assert fix["feedback"] == "marker 3 is the red rectangle"
    # The correction is plain feedback: sent as the chat would send it, it renames the object.
    client.post(f"/api/sessions/{sid}/feedback", json={"text": fix["feedback"]}).raise_for_status()
    after = client.get(f"/api/sessions/{sid}/environment").json()["table"]
    assert next(r for r in after if r["marker_id"] == "3")["kind"] == "rectangle"
    case = next(r for r in rows if r["kind"] == "case")
    assert not any(c["label"].startswith("state:") for c in case["corrections"])


def test_the_session_detail_links_a_recording_the_file_route_serves(client: TestClient, fake: SessionService) -> None:
    sid = _to_approved_plan(client)
    folder = fake.store.session_dir(sid)
    (folder / "recordings").mkdir(parents=True)
    (folder / "recordings" / "0.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42")
    assert client.post(f"/api/sessions/{sid}/execute").status_code == 202
    detail = _wait_until_idle(client, sid)
    assert detail["outcome"]["recording"] is None  # the fake rig has no camera to record with
    served = client.get(f"/api/sessions/{sid}/files/recordings/0.mp4")
    assert served.status_code == 200 and served.headers["content-type"] == "video/mp4"
    assert client.get(f"/api/sessions/{sid}/files/recordings/0.avi").status_code == 404


def test_files_outside_the_session_are_not_served(client: TestClient, tmp_path: Path) -> None:
    sid = client.post("/api/sessions").json()["session_id"]
    assert client.get(f"/api/sessions/{sid}/files/../sessions.db").status_code == 404
