"""The real rig: a Franka arm through franky and a wrist camera through OpenCV (``--robot franky``).

Snapshots are taken at the low camera state, as on the simulated rig; the camera's pose
is the arm's measured TCP pose times the calibrated mount (``camera_mount.json`` from
``leracs calibrate``), so marker positions come out in the robot base frame. There is no
ground truth on a real table: the user checks the environment.
"""

from __future__ import annotations

import logging
import threading
from pathlib import Path

import numpy as np

from leracs.errors import UsageError
from leracs.logs import timed
from leracs.perception.camera import Frame
from leracs.perception.opencv_camera import OpenCVCamera
from leracs.registry import UnknownNameError
from leracs.robot.base import Pose
from leracs.robot.context import MotionConfig
from leracs.robot.franky_robot import FrankyConfig, FrankyRobot
from leracs.robot.markers import MarkerMap, MarkerSource
from leracs.robot.mount import CameraMount
from leracs.scene.environment import Environment
from leracs.session.recording import PollingFrameSource, RecordingConfig
from leracs.session.rig import FrankyRigConfig

log = logging.getLogger(__name__)

#: Camera device indices the rig offers to switch between (the thesis's "change camera index").
CAMERA_INDICES = ("0", "1", "2", "3")


class FrankyRig:
    """A FrankyRobot and an OpenCV camera on its wrist."""

    name = "franky"

    def __init__(self, config: FrankyRigConfig) -> None:
        if not config.address:
            raise UsageError("--robot franky needs --robot-address HOST (the arm's FCI address)")
        self.config = config
        self.motion = MotionConfig()
        mount = CameraMount.load(Path(config.camera_mount)) if config.camera_mount else CameraMount.default()
        with timed(log, f"franky rig: connected to the arm at {config.address}"):
            self.robot = FrankyRobot(FrankyConfig(config.address, realtime=config.realtime), mount=mount)
        self._camera = ""
        self._device: OpenCVCamera | None = None
        self._look_lock = threading.Lock()
        self.set_camera(config.camera if config.camera in CAMERA_INDICES else "0")

    @property
    def world(self) -> None:
        """A real arm has no simulated world."""
        return None

    @property
    def cameras(self) -> tuple[str, ...]:
        return CAMERA_INDICES

    @property
    def camera(self) -> str:
        return self._camera

    def set_camera(self, name: str) -> None:
        if name not in CAMERA_INDICES:
            raise UnknownNameError("camera index", name, list(CAMERA_INDICES))
        if self._device is not None:
            self._device.close()
        self._device = OpenCVCamera(int(name))
        self._camera = name

    def frame(self) -> Frame:
        self.robot.move_to(Pose.at(*self.motion.low_camera), approach="lift")
        return self._look()

    def survey(self) -> list[Frame]:
        frames = []
        for pose in self.motion.survey_poses():
            self.robot.move_to(pose, approach="lift")
            frames.append(self._look())
        self.robot.move_to(Pose.at(*self.motion.low_camera), approach="lift")
        return frames

    def _look(self) -> Frame:
        assert self._device is not None
        with self._look_lock:  # the recorder grabs frames from its own thread
            self._device.set_pose(self.robot.T_base_camera())
            return self._device.frame()

    def recording_source(self, config: RecordingConfig) -> PollingFrameSource:
        """Executions are recorded with the wrist camera, polled from the recorder's thread."""
        return PollingFrameSource(self.live_frame, f"camera {self._camera}")

    def live_frame(self) -> np.ndarray:
        return self._look().rgb

    def marker_source(self) -> MarkerSource:
        from leracs.session.perception_markers import PerceptionMarkers

        return PerceptionMarkers(self.frame)

    def ground_truth(self) -> Environment | None:
        return None

    def ground_truth_markers(self) -> MarkerMap | None:
        return None

    def reinitialise(self) -> None:
        self.robot.connect()
        self.robot.open_gripper()
        self.robot.home()

    def describe(self) -> str:
        return f"Franka arm at {self.config.address}, wrist camera index {self._camera}"

    def close(self) -> None:
        if self._device is not None:
            self._device.close()
        self.robot.close()
