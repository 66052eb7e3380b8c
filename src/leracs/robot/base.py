"""The Robot protocol: the narrow interface every arm (simulated or real) implements.

Frames and units: poses are in the robot base frame (= the world frame of the simulated
table), positions in metres, orientations as unit quaternions (w, x, y, z); the tool
centre point (TCP) is the point between the fingertips. Gripper widths in metres, forces
in newtons, durations in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from leracs.errors import LeracsError

if TYPE_CHECKING:
    from leracs.robot.clearance import Surroundings

#: Gripper pointing straight down (TCP z axis = world -z), fingers along world y.
Q_DOWN = np.array([0.0, 1.0, 0.0, 0.0])


class RobotError(LeracsError):
    """A motion or gripper command failed; ``reason`` is a short machine-readable tag."""

    def __init__(self, message: str, reason: str = "robot_error") -> None:
        super().__init__(message)
        self.reason = reason


class UnreachableError(RobotError):
    def __init__(self, message: str) -> None:
        super().__init__(message, reason="unreachable")


class WorkspaceError(RobotError):
    def __init__(self, message: str) -> None:
        super().__init__(message, reason="outside_workspace")


class CollisionError(RobotError):
    def __init__(self, message: str) -> None:
        super().__init__(message, reason="collision")


@dataclass(frozen=True)
class Pose:
    """A pose in the robot base frame: position (m) and quaternion (w, x, y, z)."""

    position_m: np.ndarray
    quat_wxyz: np.ndarray = field(default_factory=lambda: Q_DOWN.copy())

    @staticmethod
    def at(x: float, y: float, z: float, quat_wxyz: np.ndarray | None = None) -> Pose:
        return Pose(
            np.array([x, y, z], dtype=float),
            Q_DOWN.copy() if quat_wxyz is None else np.asarray(quat_wxyz, float),
        )

    def moved(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> Pose:
        return Pose(self.position_m + np.array([dx, dy, dz]), self.quat_wxyz.copy())


@dataclass(frozen=True)
class GripperState:
    width_m: float
    is_grasped: bool


@dataclass
class Workspace:
    """Axis-aligned box the TCP must stay in (robot base frame, m)."""

    min_m: tuple[float, float, float] = (0.20, -0.45, 0.005)
    max_m: tuple[float, float, float] = (0.80, 0.45, 0.70)

    def contains(self, p: np.ndarray) -> bool:
        return bool(np.all(p >= np.array(self.min_m) - 1e-9) and np.all(p <= np.array(self.max_m) + 1e-9))

    def contains_xy(self, p: np.ndarray) -> bool:
        """Whether *p*'s x and y lie in the box (its height aside: an object on the table)."""
        low, high = np.array(self.min_m[:2]), np.array(self.max_m[:2])
        return bool(np.all(p[:2] >= low - 1e-9) and np.all(p[:2] <= high + 1e-9))

    def check(self, p: np.ndarray) -> None:
        if not self.contains(p):
            raise WorkspaceError(
                f"target ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m is outside the workspace "
                f"x {self.min_m[0]}..{self.max_m[0]}, y {self.min_m[1]}..{self.max_m[1]}, "
                f"z {self.min_m[2]}..{self.max_m[2]} m"
            )


@runtime_checkable
class Robot(Protocol):
    """What the primitives need from an arm."""

    workspace: Workspace
    #: True: refuse targets that do not point the gripper down (set by init_constraints).
    upright: bool
    #: What is known of the table (set by the executor before every step): the "lift"
    #: travel height and blocked-motion messages come from it (leracs.robot.clearance).
    surroundings: Surroundings

    def home(self) -> None:
        """Move to the home joint configuration."""

    def move_to(self, pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        """Move the TCP to *pose*. ``approach="lift"`` goes up, over and down
        (clearing obstacles); ``"direct"`` moves in a straight line. Raises RobotError."""

    def open_gripper(self, width_m: float = 0.08) -> None: ...

    def grasp(self, width_m: float = 0.0, force_n: float = 40.0) -> bool:
        """Close on an object; True when something is held between the fingers."""

    def gripper_state(self) -> GripperState: ...

    def joint_positions(self) -> np.ndarray:
        """Arm joint angles (7,) in radians."""

    def tcp_pose(self) -> Pose: ...

    def T_base_camera(self) -> np.ndarray:
        """Pose (4, 4) of the arm's (wrist) camera in the base frame, OpenCV camera axes."""
