"""FrankyRobot: a real Franka FR3 or Panda behind the Robot protocol, through franky.

franky-control (libfranka in a binary wheel) speaks the arm's network protocol; the same
code drives franky-sim on a loopback address in tests. Every call runs with a timeout so
a hung arm cannot hang the chat; reflex errors are recovered from and reported; targets
outside the workspace, or not upright once constraints are set, are refused before
anything moves. Install with ``pip install -e '.[real]'``.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from leracs.robot.base import (
    GripperState,
    Pose,
    RobotError,
    UnreachableError,
    Workspace,
)
from leracs.robot.clearance import Surroundings, travel_height_m
from leracs.robot.mount import CameraMount
from leracs.robot.upright import check_upright

T = TypeVar("T")

#: The FR3's ready pose (rad), as franky-sim and Franka Desk use it.
HOME_Q = (0.0, 0.0, 0.0, -1.5708, 0.0, 1.5708, 0.7854)


@dataclass
class FrankyConfig:
    """Connection and safety settings (speeds are fractions of the arm's limits)."""

    address: str
    realtime: bool = False
    dynamics_factor: float = 0.2
    timeout_s: float = 20.0
    connect_timeout_s: float = 10.0
    #: Least TCP height of a "lift" move; higher to clear the tallest known object.
    safe_height_m: float = 0.25
    #: Gap kept between the fingertips (or what the hand holds) and the tallest known object.
    clearance_m: float = 0.05
    reach_tolerance_m: float = 0.01
    upright_tolerance_deg: float = 10.0
    gripper_speed_mps: float = 0.05
    grasp_epsilon_m: float = 0.005
    held_min_width_m: float = 0.004


def _require_franky() -> Any:
    try:
        import franky
    except ImportError:  # pragma: no cover - depends on the installed extras
        raise RobotError(
            "the real-arm backend needs franky-control: pip install -e '.[real]'",
            reason="not_installed",
        ) from None
    return franky


class FrankyRobot:
    """A Franka arm over the network; ``address`` is the FCI host (robot or franky-sim)."""

    def __init__(
        self,
        config: FrankyConfig,
        *,
        workspace: Workspace | None = None,
        mount: CameraMount | None = None,
    ) -> None:
        self.config = config
        self.workspace = workspace or Workspace()
        self.mount = mount or CameraMount.default()
        self.upright = False
        #: What the executor reports of the table (perceived objects, what the hand holds).
        self.surroundings = Surroundings()
        self._franky = _require_franky()
        self._robot: Any = None
        self._gripper: Any = None
        self._closed_on_object = False
        self.connect()

    # ---- connection -----------------------------------------------------------------
    def connect(self) -> None:
        """(Re)connect to the arm and its gripper."""
        franky = self._franky
        realtime = franky.RealtimeConfig.Enforce if self.config.realtime else franky.RealtimeConfig.Ignore

        def open_both() -> tuple[Any, Any]:
            robot = franky.Robot(self.config.address, realtime_config=realtime)
            robot.relative_dynamics_factor = self.config.dynamics_factor
            robot.recover_from_errors()
            return robot, franky.Gripper(self.config.address)

        self._robot, self._gripper = self._call(
            open_both, f"connecting to {self.config.address}", self.config.connect_timeout_s
        )

    def _call(self, fn: Callable[[], T], what: str, timeout_s: float | None = None) -> T:
        """Run *fn* on a worker thread; a call that does not return in time is an error."""
        limit = self.config.timeout_s if timeout_s is None else timeout_s
        box: dict[str, Any] = {}

        def work() -> None:
            try:
                box["value"] = fn()
            except Exception as exc:
                box["error"] = exc

        thread = threading.Thread(target=work, name=f"franky: {what}", daemon=True)
        thread.start()
        thread.join(limit)
        if thread.is_alive():
            self._robot = None
            raise RobotError(
                f"{what} timed out after {limit:g} s: the arm at {self.config.address} stopped answering; reconnect",
                reason="timeout",
            )
        if "error" in box:
            raise self._translate(box["error"], what) from None
        return box["value"]

    def _translate(self, exc: Exception, what: str) -> RobotError:
        franky = self._franky
        if isinstance(exc, RobotError):
            return exc
        if isinstance(exc, franky.ControlException | franky.CommandException):
            tripped = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            try:
                if self._robot is not None:
                    self._robot.recover_from_errors()
                    tripped += "; recovered, the arm is ready again"
            except Exception as again:
                tripped += f"; recovery failed too ({again})"
            return RobotError(f"{what} stopped by a reflex: {tripped}", reason="reflex")
        if isinstance(exc, franky.NetworkException):
            self._robot = None
            return RobotError(
                f"{what}: lost the connection to {self.config.address} ({exc})",
                reason="connection_lost",
            )
        return RobotError(f"{what} failed: {type(exc).__name__}: {exc}", reason="robot_error")

    def _arm(self) -> Any:
        if self._robot is None:
            raise RobotError(f"not connected to {self.config.address}; reconnect first", reason="connection_lost")
        return self._robot

    # ---- Robot protocol ---------------------------------------------------------------
    def home(self) -> None:
        franky = self._franky
        arm = self._arm()
        self._call(lambda: arm.move(franky.JointMotion(list(HOME_Q))), "moving home")

    def move_to(self, pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        franky = self._franky
        arm = self._arm()
        current = self.tcp_pose()
        targets = [pose]
        if approach == "lift":
            # The same travel height as MujocoRobot's, from what perception reported.
            up = travel_height_m(
                current.position_m,
                pose.position_m,
                floor_m=self.config.safe_height_m,
                clearance_m=self.config.clearance_m,
                surroundings=self.surroundings,
                max_z_m=self.workspace.max_m[2],
            )
            targets = [
                Pose(np.array([current.position_m[0], current.position_m[1], up]), current.quat_wxyz),
                Pose(np.array([pose.position_m[0], pose.position_m[1], up]), pose.quat_wxyz),
                pose,
            ]
        for target in targets:
            self.check_target(target)
        waypoints = [franky.CartesianWaypoint(self._affine(t)) for t in targets]
        factor = franky.RelativeDynamicsFactor(min(max(speed, 0.05), 1.0))
        motion = franky.CartesianWaypointMotion(waypoints, relative_dynamics_factor=factor)
        p = pose.position_m
        self._call(lambda: arm.move(motion), f"moving to ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m")
        reached = self.tcp_pose().position_m
        error = float(np.linalg.norm(reached - pose.position_m))
        if error > self.config.reach_tolerance_m:
            raise UnreachableError(
                f"target ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m not reached: {error * 1000:.0f} mm away"
            )

    def check_target(self, pose: Pose) -> None:
        """Refuse a target outside the workspace, or not upright once constraints are on."""
        self.workspace.check(pose.position_m)
        if self.upright:
            check_upright(pose.quat_wxyz, math.radians(self.config.upright_tolerance_deg))

    def open_gripper(self, width_m: float = 0.08) -> None:
        gripper = self._gripper
        width = min(width_m, 0.08)
        self._call(
            lambda: gripper.move(width, self.config.gripper_speed_mps),
            f"opening the gripper to {width * 1000:.0f} mm",
        )
        self._closed_on_object = False

    def grasp(self, width_m: float = 0.0, force_n: float = 40.0) -> bool:
        gripper = self._gripper
        cfg = self.config
        self._call(
            lambda: gripper.grasp(
                width_m,
                cfg.gripper_speed_mps,
                force_n,
                epsilon_inner=cfg.grasp_epsilon_m,
                epsilon_outer=0.08,
            ),
            f"grasping with {force_n:g} N",
        )
        width = float(self._call(lambda: gripper.width, "reading the gripper width"))
        self._closed_on_object = width > cfg.held_min_width_m
        return self._closed_on_object

    def gripper_state(self) -> GripperState:
        gripper = self._gripper
        width = float(self._call(lambda: gripper.width, "reading the gripper width"))
        held = self._closed_on_object and width > self.config.held_min_width_m
        return GripperState(width, held)

    def joint_positions(self) -> np.ndarray:
        arm = self._arm()
        return np.asarray(self._call(lambda: arm.current_joint_state.position, "reading the joint state"), float)

    def tcp_pose(self) -> Pose:
        arm = self._arm()
        affine = self._call(
            lambda: arm.current_cartesian_state.pose.end_effector_pose,
            "reading the end-effector pose",
        )
        x, y, z, w = (float(v) for v in affine.quaternion)
        return Pose(np.asarray(affine.translation, float), np.array([w, x, y, z]))

    def T_base_camera(self) -> np.ndarray:
        return self.tcp_pose_matrix() @ self.mount.T_tcp_camera

    def tcp_pose_matrix(self) -> np.ndarray:
        pose = self.tcp_pose()
        out = np.eye(4)
        out[:3, :3] = _quat_to_matrix(pose.quat_wxyz)
        out[:3, 3] = pose.position_m
        return out

    def _affine(self, pose: Pose) -> Any:
        w, x, y, z = (float(v) for v in pose.quat_wxyz)
        return self._franky.Affine([float(v) for v in pose.position_m], [x, y, z, w])

    def close(self) -> None:
        self._robot = None
        self._gripper = None


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    from mink.lie import SO3  # imported when first needed: mink takes seconds to import

    return np.asarray(SO3(wxyz=np.asarray(q, float) / np.linalg.norm(q)).as_matrix())
