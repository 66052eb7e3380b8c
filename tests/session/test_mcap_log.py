"""An execution's MCAP file for Foxglove, its live stream and its rebuild from the store.

One short session on the simulated FR3 (simple setting, seed 3; the ground-truth
interpreter, so this is about logging, not perception) is executed once for the module,
with a Foxglove client subscribed to the live server while it runs.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from leracs.cli import main
from leracs.session.chat import ChatSession
from leracs.session.events import Outcome
from leracs.session.foxglove_live import FoxgloveLive
from leracs.session.mcap_journal import export_mcap
from leracs.session.rig import SimRigConfig
from leracs.session.service import ServiceConfig, SessionService
from leracs.session.sim_rig import SimRig
from tests.session.foxglove_client import LiveClient
from tests.session.mcap_read import Recording, read_mcap

INSTRUCTION = "put the red cube in the blue case"
TOPICS = {
    "/joint_states": "foxglove.JointStates",
    "/tf": "foxglove.FrameTransforms",
    "/camera/front/image": "foxglove.CompressedImage",
    "/camera/front/calibration": "foxglove.CameraCalibration",
    "/plan/steps": "foxglove.Log",
    "/chat": "foxglove.Log",
    "/scene": "foxglove.SceneUpdate",
}


@dataclass
class Executed:
    service: SessionService
    session: ChatSession
    outcome: Outcome
    simulated_s: float
    live: LiveClient
    mcap: Path
    recording: Recording


@pytest.fixture(scope="module")
def executed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Executed]:
    config = ServiceConfig(
        root=tmp_path_factory.mktemp("mcap") / "out",
        rig=SimRigConfig(setting="simple", seed=3, camera="top"),
        planner="symbolic",
        interpreter="ground_truth",
        threaded=False,
    )
    service = SessionService(config)
    live = FoxgloveLive(service, 0, idle_hz=0.0)
    client = LiveClient(live.url)
    try:
        assert client.ready.wait(15) and client.error is None, client.error
        session = service.create_session()
        session.snapshot()
        session.approve()
        session.instruction(INSTRUCTION)
        session.approve()
        rig = service.rig
        assert isinstance(rig, SimRig)
        started_s = rig.world.time_s
        outcome = session.execute()
        simulated_s = rig.world.time_s - started_s
        time.sleep(0.5)  # the last live messages
        client.stop()
        mcap = service.store.session_dir(session.id) / "recordings" / "0.mcap"
        yield Executed(service, session, outcome, simulated_s, client, mcap, read_mcap(mcap))
    finally:
        client.stop()
        live.close()
        service.close()


def test_the_mcap_sits_beside_the_video_with_every_channel(executed: Executed) -> None:
    assert executed.outcome.goal_reached, executed.outcome.failure
    assert executed.outcome.recording == "recordings/0.mp4"
    assert executed.mcap.is_file() and executed.mcap.with_suffix(".mp4").is_file()
    assert not list(executed.mcap.parent.glob("*.part"))
    assert executed.recording.schemas == TOPICS


def test_camera_frames_come_with_the_calibration_of_the_intrinsics(executed: Executed) -> None:
    rec = executed.recording
    images = rec.values("/camera/front/image")
    assert len(images) >= 20
    assert all(m.format == "jpeg" and m.data[:2] == b"\xff\xd8" and m.frame_id == "front_camera" for m in images)
    calibration = rec.values("/camera/front/calibration")[0]
    rig = executed.service.rig
    assert isinstance(rig, SimRig)
    K = rig.world.camera_intrinsics("front", calibration.width, calibration.height)
    assert (calibration.width, calibration.height) == (480, 360)
    assert list(calibration.K) == pytest.approx(K.ravel().tolist())
    assert calibration.frame_id == "front_camera"


def test_joint_states_at_the_control_rate_of_simulated_time(executed: Executed) -> None:
    rec = executed.recording
    times = rec.times("/joint_states")
    span_s = (times[-1] - times[0]) / 1e9
    assert span_s == pytest.approx(executed.simulated_s, rel=0.05)  # the recording's clock is simulated time
    rate_hz = (len(times) - 1) / span_s
    assert rate_hz >= 50
    first, last = rec.values("/joint_states")[0], rec.values("/joint_states")[-1]
    names = [j.name for j in first.joints]
    assert names == [f"fr3_joint{i}" for i in range(1, 8)] + ["gripper_width"]
    widths = [m.joints[-1].position for m in rec.values("/joint_states")]
    assert max(widths) > 0.03 and min(widths) < max(widths) - 0.02  # the gripper opened and closed
    assert any(abs(a.position - b.position) > 0.1 for a, b in zip(first.joints, last.joints, strict=True)) or (
        max(abs(m.joints[0].position - first.joints[0].position) for m in rec.values("/joint_states")) > 0.1
    )


def test_transforms_chain_world_base_tcp_camera_and_every_marker(executed: Executed) -> None:
    pairs = {(t.parent_frame_id, t.child_frame_id) for m in executed.recording.values("/tf") for t in m.transforms}
    assert {("world", "base"), ("base", "tcp"), ("tcp", "wrist_camera"), ("world", "front_camera")} <= pairs
    markers = {child for parent, child in pairs if parent == "base" and child.startswith("marker_")}
    assert markers == {"marker_1", "marker_2", "marker_3", "marker_4"}
    tcp = [t for m in executed.recording.values("/tf") for t in m.transforms if t.child_frame_id == "tcp"]
    assert len(tcp) == len(executed.recording.times("/joint_states"))


def test_steps_start_and_end_while_the_arm_moves_and_the_chat_is_all_there(executed: Executed) -> None:
    rec = executed.recording
    steps = rec.values("/plan/steps")
    plan = executed.session.plan
    assert plan is not None
    total = len(plan.task_cohesion.task_sequence)
    assert len(steps) == 2 * total
    assert steps[0].message.startswith(f"step 1/{total} ") and steps[0].message.endswith(": start")
    assert steps[-1].message.endswith(": end (done)")
    joints = rec.times("/joint_states")
    assert all(joints[0] - 1e9 <= t <= joints[-1] + 1e9 for t in rec.times("/plan/steps"))
    chat = [m.message for m in rec.values("/chat")]
    turns = executed.service.store.turns(executed.session.id)
    assert chat == [t.text for t in turns]  # every turn, the outcome too
    assert any("Goal reached" in text for text in chat)
    assert [m.name for m in rec.values("/chat")][:1] == ["system (text)"]


def test_the_scene_shows_the_perceived_objects_as_coloured_boxes(executed: Executed) -> None:
    first = executed.recording.values("/scene")[0]
    boxes = {e.id: e.cubes[0] for e in first.entities}
    assert set(boxes) == {
        '<red_cube(marker_id:"3")>',
        '<blue_cube(marker_id:"4")>',
        '<red_case(marker_id:"2")>',
        '<blue_case(marker_id:"1")>',
    }
    red, blue = boxes['<red_cube(marker_id:"3")>'].color, boxes['<blue_case(marker_id:"1")>'].color
    assert red.r > 0.5 > red.b and blue.b > 0.5 > blue.r
    assert len(executed.recording.values("/scene")) >= 2  # the look after the execution too


def test_the_live_server_streamed_the_same_channels_while_executing(executed: Executed) -> None:
    counts = executed.live.counts
    assert executed.live.subprotocol in ("foxglove.sdk.v1", "foxglove.websocket.v1")
    assert counts["/joint_states"] >= 0.5 * len(executed.recording.times("/joint_states"))
    assert counts["/camera/front/image"] >= 10 and counts["/tf"] > 0
    assert counts["/plan/steps"] == len(executed.recording.values("/plan/steps"))
    assert counts["/chat"] > 0 and counts["/scene"] > 0
    assert executed.live.payloads["/camera/front/image"]


def test_export_rebuilds_the_file_from_the_store(executed: Executed, tmp_path: Path) -> None:
    store, sid = executed.service.store, executed.session.id
    path = export_mcap(store, sid, tmp_path / "again.mcap")
    again, original = read_mcap(path), executed.recording
    assert again.schemas == original.schemas
    for topic in ("/joint_states", "/tf", "/plan/steps", "/chat", "/scene"):
        assert again.times(topic) == original.times(topic), topic
    assert [m.message for m in again.values("/chat")] == [m.message for m in original.values("/chat")]
    video_frames = len(again.times("/camera/front/image"))
    assert video_frames >= len(original.times("/camera/front/image")) >= 20
    assert again.times("/camera/front/image")[0] == original.times("/camera/front/image")[0]


def test_export_refuses_bad_input_in_one_line_and_overwrites_nothing(
    executed: Executed, capsys: pytest.CaptureFixture[str]
) -> None:
    root, sid = str(executed.service.store.root), executed.session.id
    before = executed.mcap.read_bytes()

    def refused(*args: str) -> str:
        assert main(["export", *args]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1
        return err

    assert f"{executed.mcap} exists already" in refused(sid, "--out", root)
    assert executed.mcap.read_bytes() == before
    assert f"stored sessions (latest first): {sid}" in refused("nosuchsession", "--out", root)
    idle = executed.service.create_session()
    assert "has no recorded execution" in refused(idle.id, "--out", root)
    assert "recorded runs: 0" in refused(sid, "--run", "5", "--out", root, "--output", str(executed.mcap) + ".x")
    assert "unknown format 'csv'" in refused(sid, "--format", "csv", "--out", root).lower()
    assert "no session database" in refused(sid, "--out", str(Path(root) / "missing"))
