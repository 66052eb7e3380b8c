"""The real-arm rig over the Franka network protocol (franky-sim on loopback)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("franky", reason="franky-control is not installed (pip install -e '.[real]')")

from leracs.errors import LeracsError, UsageError
from leracs.perception.camera import Frame
from leracs.session import franky_rig
from leracs.session.rig import RIGS, FrankyRigConfig
from tests.robot.franky_server import start_server


class StillCamera:
    """Stands in for a USB camera: a fixed image, and the pose the rig sets."""

    def __init__(self, index: int) -> None:
        self.index = index
        self.pose: np.ndarray | None = None

    def set_pose(self, T_world_camera: np.ndarray) -> None:
        self.pose = T_world_camera

    def frame(self) -> Frame:
        K = np.array([[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]])
        assert self.pose is not None
        return Frame(rgb=np.zeros((480, 640, 3), np.uint8), K=K, T_world_camera=self.pose, camera=f"opencv{self.index}")

    def close(self) -> None:
        return None


def test_franky_rig_needs_an_address() -> None:
    with pytest.raises(UsageError, match="--robot-address"):
        RIGS.create("franky", FrankyRigConfig(camera="0"))


def test_franky_rig_takes_snapshots_at_the_low_camera_state(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(franky_rig, "OpenCVCamera", StillCamera)
    server = start_server()
    try:
        rig = RIGS.create("franky", FrankyRigConfig(camera="0", address=server.address))
        frame = rig.frame()
        tcp = rig.robot.tcp_pose().position_m
        assert np.linalg.norm(tcp - np.array(franky_rig.MotionConfig().low_camera)) < 0.01
        # The camera pose is the arm's pose times the mount, in the base frame, looking down.
        assert np.allclose(frame.T_world_camera, rig.robot.T_base_camera(), atol=1e-3)
        assert frame.T_world_camera[2, 2] < -0.9
        assert rig.ground_truth() is None
        # The survey looks from either side of the low camera state and comes back to it.
        looks = rig.survey()
        offsets = franky_rig.MotionConfig().survey_offsets_m
        assert len(looks) == len(offsets)
        for look, offset in zip(looks, offsets, strict=True):
            moved_m = look.T_world_camera[:3, 3] - frame.T_world_camera[:3, 3]
            assert np.allclose(moved_m, offset, atol=0.01)
        tcp = rig.robot.tcp_pose().position_m
        assert np.linalg.norm(tcp - np.array(franky_rig.MotionConfig().low_camera)) < 0.01
        with pytest.raises(UsageError, match="choose one of: 0, 1, 2, 3"):
            rig.set_camera("wrist")
        rig.close()
    finally:
        server.stop()


def test_no_camera_is_one_clear_error() -> None:
    server = start_server()
    try:
        with pytest.raises(LeracsError, match="cannot open camera index 3"):
            RIGS.create("franky", FrankyRigConfig(camera="3", address=server.address))
    finally:
        server.stop()
