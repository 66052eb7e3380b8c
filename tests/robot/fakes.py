"""A kinematic fake arm for executor tests: it teleports, and holds what it closes on."""

from __future__ import annotations

import numpy as np

from leracs.robot.base import GripperState, Pose, Robot, UnreachableError, Workspace
from leracs.robot.markers import MarkerInfo, MarkerMap


class FakeRobot(Robot):
    def __init__(self, objects: MarkerMap, *, unreachable_x_m: float = 9.0) -> None:
        self.workspace = Workspace()
        self.upright = False
        self.objects = {k: v.position_m.copy() for k, v in objects.items()}
        self.pose = Pose.at(0.3, 0.0, 0.5)
        self.width_m = 0.08
        self.held: str | None = None
        self.unreachable_x_m = unreachable_x_m
        self.moves: list[Pose] = []
        self.drop_after_moves: int | None = None

    def home(self) -> None:
        self.move_to(Pose.at(0.3, 0.0, 0.5))

    def move_to(self, pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        self.workspace.check(pose.position_m)
        if pose.position_m[0] > self.unreachable_x_m:
            raise UnreachableError(f"cannot reach x = {pose.position_m[0]:.2f} m")
        delta = pose.position_m - self.pose.position_m
        self.pose = pose
        self.moves.append(pose)
        if self.held is not None:
            self.objects[self.held] = self.objects[self.held] + delta
            if self.drop_after_moves is not None:
                self.drop_after_moves -= 1
                if self.drop_after_moves <= 0:
                    self.held = None

    def open_gripper(self, width_m: float = 0.08) -> None:
        self.width_m = width_m
        self.held = None

    def grasp(self, width_m: float = 0.0, force_n: float = 40.0) -> bool:
        for marker_id, position in self.objects.items():
            if (
                np.linalg.norm(position[:2] - self.pose.position_m[:2]) < 0.01
                and abs(position[2] - self.pose.position_m[2]) < 0.03
            ):
                self.held = marker_id
                self.width_m = 0.045
                return True
        self.width_m = 0.0
        return False

    def gripper_state(self) -> GripperState:
        return GripperState(self.width_m, self.held is not None)

    def joint_positions(self) -> np.ndarray:
        return np.zeros(7)

    def tcp_pose(self) -> Pose:
        return self.pose

    def T_base_camera(self) -> np.ndarray:
        return np.eye(4)


class FakeMarkers:
    def __init__(self, markers: MarkerMap) -> None:
        self._markers = markers

    def markers(self) -> MarkerMap:
        return dict(self._markers)


def marker(marker_id: str, x: float, y: float, z: float, kind: str = "cube") -> MarkerInfo:
    from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind

    k = ObjectKind(kind)
    return MarkerInfo(marker_id, np.array([x, y, z]), 0.0, k, DEFAULT_SIZE_M[k])
