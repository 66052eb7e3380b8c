"""The simulated rig: the MuJoCo tabletop of a thesis setting with the FR3 (``--robot mujoco``).

Snapshots with the wrist camera are taken from the low camera state, as the thesis's
arm does (``move_camera_state_low``); the fixed ``top`` and ``front`` cameras need no
motion. During an execution ``all_update()`` reads the markers from the camera through
perception (``markers="perception"``, the default) or from the simulator's state
(``markers="ground_truth"``).
"""

from __future__ import annotations

import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.sim_camera import SimCamera
from leracs.registry import UnknownNameError
from leracs.robot.base import Pose
from leracs.robot.context import MotionConfig
from leracs.robot.markers import GroundTruthMarkers, MarkerMap, MarkerSource
from leracs.robot.mujoco_robot import MujocoRobot
from leracs.scene.environment import Environment
from leracs.scene.settings import make_layout
from leracs.session.recording import RecordingConfig, SimFrameSource
from leracs.session.rig import SimRigConfig
from leracs.session.sim_view import LightScene
from leracs.sim import World

#: How close (m) the TCP must be to the low camera state to take a wrist snapshot without moving.
_AT_POSE_M = 0.01
MARKER_SOURCES = ("perception", "ground_truth")


class SimRig:
    """A World, its MujocoRobot and its cameras."""

    name = "mujoco"

    def __init__(self, world: World, config: SimRigConfig, *, markers: str | None = None) -> None:
        markers = config.markers if markers is None else markers
        if markers not in MARKER_SOURCES:
            raise UnknownNameError("marker source", markers, list(MARKER_SOURCES))
        self.world = world
        self.config = config
        self.markers = markers
        self.motion = MotionConfig()
        self.robot = MujocoRobot(world, realtime=config.realtime)
        self._camera = ""
        self._view: LightScene | None = None
        self.set_camera(config.camera)

    @classmethod
    def create(cls, config: SimRigConfig, *, markers: str | None = None) -> SimRig:
        return cls(World.from_layout(make_layout(config.setting, config.seed)), config, markers=markers)

    @property
    def cameras(self) -> tuple[str, ...]:
        return tuple(self.world.camera_names)

    @property
    def camera(self) -> str:
        return self._camera

    def set_camera(self, name: str) -> None:
        if name not in self.cameras:
            raise UnknownNameError("camera", name, list(self.cameras))
        self._camera = name

    def camera_view(self, name: str | None = None) -> SimCamera:
        return SimCamera(self.world, name or self._camera, width=self.config.width, height=self.config.height)

    def frame(self) -> Frame:
        if self._camera == "wrist":
            self._to_low_camera_state()
        return self.camera_view().frame()

    def survey(self) -> list[Frame]:
        if self._camera != "wrist":
            return []
        frames = []
        for pose in self.motion.survey_poses():
            self.robot.move_to(pose, approach="lift")
            frames.append(self.camera_view().frame())
        self._to_low_camera_state()
        return frames

    def live_frame(self) -> np.ndarray:
        """The present camera image (H, W, 3) uint8, without moving the arm."""
        return self.world.render(self._camera, "rgb", self.config.width, self.config.height)

    def view(self, name: str) -> np.ndarray:
        """Camera *name* now (H, W, 3) uint8 for the live view, drawn as recordings are."""
        if self._view is None:
            self._view = LightScene(self.world, self.config.width, self.config.height)
        return self._view.render(self.world.data.qpos.copy(), name)

    def recording_source(self, config: RecordingConfig) -> SimFrameSource:
        """Executions are recorded with the third-person ``front`` camera."""
        return SimFrameSource(self.world, self.robot, "front", config.width, config.height, config.detail)

    def _to_low_camera_state(self) -> None:
        target = np.asarray(self.motion.low_camera, float)
        if float(np.linalg.norm(self.robot.tcp_pose().position_m - target)) > _AT_POSE_M:
            self.robot.move_to(Pose.at(*self.motion.low_camera), approach="lift")

    def marker_source(self) -> MarkerSource:
        if self.markers == "ground_truth":
            return GroundTruthMarkers(self.world)
        from leracs.session.perception_markers import PerceptionMarkers

        return PerceptionMarkers(self.frame)

    def ground_truth(self) -> Environment | None:
        self.world.forward()
        return self.world.ground_truth_environment()

    def ground_truth_markers(self) -> MarkerMap | None:
        return GroundTruthMarkers(self.world).markers()

    def reinitialise(self) -> None:
        """Rebuild the controller on the present world state and send the arm home."""
        self.robot = MujocoRobot(self.world, realtime=self.config.realtime)
        self.robot.open_gripper()
        self.robot.home()

    def describe(self) -> str:
        c = self.config
        return f"simulated FR3, {c.setting} setting seed {c.seed}, {self._camera} camera {c.width}x{c.height}"

    def close(self) -> None:
        if self._view is not None:
            self._view.close()
        self.world.close()
