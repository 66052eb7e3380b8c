"""Recordings: frames captioned and written as MP4, from a test source and from the simulator."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import imageio_ffmpeg
import mujoco
import numpy as np
import pytest

from leracs.robot.base import Pose
from leracs.session.live import FrameBus
from leracs.session.recording import (
    Recorder,
    RecordingConfig,
    start_recording,
)
from leracs.session.rig import RigConfig, RigHost
from leracs.session.sim_rig import SimRig
from leracs.session.sim_view import LightScene, lighten
from tests.session.fakes import FakeRig


def read_video(path: Path) -> tuple[dict[str, Any], list[np.ndarray]]:
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]
    frames = [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]
    return meta, frames


class ScriptedSource:
    """Offers *count* flat grey frames at the given times when started (all at once)."""

    camera = "test"
    cameras = ("test",)

    def __init__(self, times_s: list[float], fail_at: int | None = None) -> None:
        self.times_s = times_s
        self.fail_at = fail_at
        self.closed = False
        self._offer: Callable[[Any, float], None] | None = None

    def start(self, offer: Callable[[Any, float], None], period_s: float) -> None:
        self._offer = offer

    def run(self) -> None:
        assert self._offer is not None
        for i, t in enumerate(self.times_s):
            self._offer(i, t)

    def render(self, payload: Any, camera: str) -> np.ndarray:
        if payload == self.fail_at:
            raise RuntimeError("camera unplugged")
        return np.full((120, 160, 3), 40 + 10 * int(payload), np.uint8)

    def stop(self) -> None:
        self._offer = None

    def close_worker(self) -> None:
        self.closed = True


def test_a_recording_has_one_frame_per_period_and_the_caption(tmp_path: Path) -> None:
    source = ScriptedSource([i / 10 for i in range(12)])
    bus = FrameBus()
    recorder = Recorder(tmp_path / "r" / "0.mp4", source, RecordingConfig(fps=10), bus).start()
    recorder.label = '1/2 pick("3")'
    source.run()
    result = recorder.stop()
    assert result is not None and result.frames == 12 and result.path.exists()
    assert not (tmp_path / "r" / "0.part.mp4").exists() and source.closed
    meta, frames = read_video(result.path)
    assert meta["size"] == (160, 120) and meta["fps"] == 10 and len(frames) == 12
    # The caption band at the top is darker and carries white text; the rest is the source's grey.
    first = frames[0].astype(int)
    assert first[60:, :80].mean() == pytest.approx(40, abs=6)
    assert first[:10].max() > 200
    latest = bus.latest("test")
    assert latest is not None and latest.image.shape == (120, 160, 3)


def test_a_source_that_falls_behind_keeps_the_video_in_its_time(tmp_path: Path) -> None:
    source = ScriptedSource([0.0, 0.1, 0.5, 0.6])  # 0.2-0.4 s missing
    recorder = Recorder(tmp_path / "0.mp4", source, RecordingConfig(fps=10)).start()
    source.run()
    result = recorder.stop()
    assert result is not None and result.frames == 7
    assert len(read_video(result.path)[1]) == 7


def test_a_failing_camera_stops_the_recording_not_the_caller(tmp_path: Path) -> None:
    source = ScriptedSource([0.0, 0.1, 0.2, 0.3], fail_at=2)
    recorder = Recorder(tmp_path / "0.mp4", source, RecordingConfig(fps=10)).start()
    source.run()
    result = recorder.stop()
    assert result is not None and result.frames == 2  # what was written before the failure is kept


def test_nothing_offered_writes_no_file(tmp_path: Path) -> None:
    recorder = Recorder(tmp_path / "0.mp4", ScriptedSource([]), RecordingConfig()).start()
    assert recorder.stop() is None
    assert not list(tmp_path.iterdir())


def test_a_rig_without_a_camera_to_record_or_recording_off_records_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    recording = start_recording(RigHost(FakeRig(), threaded=False), tmp_path / "0.mp4")
    assert recording.recorder is None and recording.relative_to(tmp_path) is None
    monkeypatch.setenv("LERACS_RECORD", "0")
    assert RecordingConfig.from_env() is None
    monkeypatch.setenv("LERACS_RECORD", "gif")
    assert RecordingConfig.from_env() == RecordingConfig(gif=True)


@pytest.fixture(scope="module")
def rig() -> Any:
    made = SimRig.create(RigConfig(setting="simple", seed=0, width=320, height=240, markers="ground_truth"))
    yield made
    made.close()


def test_the_simulator_is_recorded_at_simulated_time_with_the_step_caption(rig: SimRig, tmp_path: Path) -> None:
    host = RigHost(rig, threaded=False)
    config = RecordingConfig(fps=10, width=320, height=240, gif=True)
    recording = start_recording(host, tmp_path / "recordings" / "0.mp4", config)
    assert recording.recorder is not None
    recording.caption("1/1 move_to")
    t0 = rig.world.time_s
    pose = rig.robot.tcp_pose()
    rig.robot.move_to(Pose.at(pose.position_m[0] + 0.10, pose.position_m[1] + 0.1, pose.position_m[2]))
    simulated_s = rig.world.time_s - t0
    assert rig.robot.tick_listeners  # the recorder listens while it runs
    result = recording.stop()
    assert not rig.robot.tick_listeners
    assert result is not None
    assert abs(result.frames - (simulated_s * 10 + 1)) <= 1.5
    assert recording.relative_to(tmp_path) == "recordings/0.mp4"
    meta, frames = read_video(result.path)
    assert meta["size"] == (320, 240) and len(frames) == result.frames
    assert float(np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean()) > 0.5  # the arm moved
    assert result.gif is not None and result.gif.stat().st_size > 1000
    latest = host.frames.latest("front")  # the live view saw the recorder's frames
    assert latest is not None and latest.image.shape == (240, 320, 3)


def test_the_light_scene_draws_the_arm_with_its_collision_shapes(rig: SimRig) -> None:
    import copy

    model = copy.copy(rig.world.model)
    saved = lighten(model)
    assert saved > 0.9 * int(rig.world.model.nmeshvert)  # the arm's meshes are nearly all the vertices
    assert (model.geom_group == 1).sum() > (rig.world.model.geom_group == 1).sum()
    plane = int(mujoco.mjtGeom.mjGEOM_PLANE)
    assert (rig.world.model.geom_type == plane).any() and not (model.geom_type == plane).any()
    scene = LightScene(rig.world, 160, 120)
    try:
        light = scene.render(rig.world.data.qpos.copy(), "front").astype(int)
        full = rig.world.render("front", "rgb", 160, 120).astype(int)
        assert light.shape == full.shape
        # Same scene, same camera: the images agree away from the arm's outline.
        assert float(np.median(np.abs(light - full))) < 3
    finally:
        scene.close()
    started = time.perf_counter()
    assert rig.view("top").shape == (240, 320, 3)
    assert time.perf_counter() - started < 30
