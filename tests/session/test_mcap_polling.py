"""The MCAP of a real arm's execution (joints polled, the camera polled; no simulator) and the recording's clock."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from leracs.robot.base import Pose
from leracs.session.events import StepEventModel
from leracs.session.mcap_log import Timeline
from leracs.session.recording import PollingFrameSource, RecordingConfig, start_recording
from leracs.session.rig import RigHost
from tests.session.fakes import FakeRig
from tests.session.mcap_read import read_mcap


class PolledRig(FakeRig):
    """A rig whose wrist camera is polled, as the real arm's is."""

    def recording_source(self, config: RecordingConfig) -> PollingFrameSource:
        return PollingFrameSource(self.live_frame, "camera 0")


def test_a_polled_arm_and_camera_share_one_clock(tmp_path: Path) -> None:
    rig = PolledRig()
    recording = start_recording(RigHost(rig, threaded=False), tmp_path / "0.mp4", RecordingConfig(fps=10))
    assert recording.log is not None
    start = rig.robot.tcp_pose()
    for k in range(25):
        rig.robot.move_to(Pose.at(start.position_m[0] + 0.004 * k, start.position_m[1], start.position_m[2]))
        time.sleep(0.1)
    recording.step(StepEventModel(run=0, index=0, total=1, call="move_to", status="done", at=time.time()))
    assert recording.close() == tmp_path / "0.mcap"
    logged = read_mcap(tmp_path / "0.mcap")
    joints, images = logged.times("/joint_states"), logged.times("/camera/camera_0/image")
    span_s = (joints[-1] - joints[0]) / 1e9
    assert span_s == pytest.approx(2.5, abs=0.5)
    assert (len(joints) - 1) / span_s >= 30  # polled at 50 Hz, on a busy machine a little less
    assert len(images) >= 15 and joints[0] - 2e8 <= images[0] and images[-1] <= joints[-1] + 2e8
    calibration = logged.values("/camera/camera_0/calibration")[0]
    assert (calibration.width, calibration.height) == (64, 48) and calibration.frame_id == "camera_0_camera"
    tcp = [t for m in logged.values("/tf") for t in m.transforms if t.child_frame_id == "tcp"]
    xs = [t.translation.x for t in tcp]
    assert max(xs) - min(xs) == pytest.approx(0.096, abs=0.01)  # the TCP's path, from the polled poses
    (step,) = logged.values("/plan/steps")
    assert step.message == "step 1/1 move_to: end (done)"


def test_the_recording_clock_runs_on_source_time_after_the_first_sample() -> None:
    timeline = Timeline()
    assert timeline.ns_at(100.0) == 100_000_000_000  # before any sample: the wall time itself
    timeline.add(5.0, 1000.0)  # simulated 5 s at Unix 1000 s
    timeline.add(15.0, 1001.0)  # the simulator ran 10x faster than the wall clock
    assert timeline.ns(15.0) == 1010 * 10**9
    assert timeline.ns_at(999.0) == 999 * 10**9
    assert timeline.ns_at(1000.5) == 1000_500_000_000  # after the first sample, before the second
    assert timeline.ns_at(1003.0) == 1012 * 10**9  # after the last: its time plus the wall time since
    assert np.diff([timeline.add(14.0, 1002.0), timeline.ns(15.0)]).tolist() == [0]  # a clock going back holds
