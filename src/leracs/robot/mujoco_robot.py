"""MujocoRobot: the simulated FR3 with its Franka hand, behind the Robot protocol.

Each motion is planned first and executed second. Planning samples a minimum-jerk
Cartesian path (straight line, slerped orientation; "lift" chains up, over and down) and
runs mink differential IK along it on a kinematic copy of the arm (:mod:`leracs.robot.ik`)
every other control tick; a target the IK cannot reach raises UnreachableError before
anything moves. Execution sets the arm's position-actuator targets once per control tick
(with velocity feed-forward, and gravity compensation where the model has none, as the
real arm's controller does) and steps physics in between. A tripped collision reflex
(:mod:`leracs.robot.mujoco_reflex`, the simulated stand-in for the real arm's: a moving
link pressed into the table; it says only that it tripped), or the TCP pushed more than
``blocked_tolerance_m`` off its planned path (normal tracking error is ~2 mm), stops the
arm and raises CollisionError. After the motion the measured TCP must be within
5 mm / 3 degrees of the target, else UnreachableError.
The gripper is :mod:`leracs.robot.mujoco_gripper`.

Like the real arm, it plans and explains with what it was told and what it measures, not
with what only the simulator knows: the "lift" travel height comes from the surroundings the
executor reports (:mod:`leracs.robot.clearance`: perceived markers with their sizes, depth
obstacles, what the hand holds), a grasp holds when the fingers squeeze and stopped apart
(the measured width), and a blocked motion names the nearest object perception knows, or
"an unknown obstacle".

Frames and units: the world frame is the robot base frame; metres, radians, seconds,
newtons; quaternions (w, x, y, z). Nothing is rendered during motions.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np

from leracs.errors import UsageError
from leracs.robot.base import (
    CollisionError,
    GripperState,
    Pose,
    RobotError,
    UnreachableError,
    Workspace,
)
from leracs.robot.clearance import Surroundings, travel_height_m
from leracs.robot.ik import ARM_JOINTS, HOME_RAD, ArmIK
from leracs.robot.mujoco_gripper import GripperMode, MujocoGripper
from leracs.robot.mujoco_reflex import TableReflex
from leracs.robot.trajectory import CartesianSegment, JointSegment, quat_angle_rad, quat_normalized
from leracs.robot.upright import check_upright

APPROACHES = ("direct", "lift")
#: A grasp holds something only if the fingers stop at least this far apart (m).
MIN_GRASP_WIDTH_M = 0.01
#: With a requested width, the fingers must stop within this of it (m).
GRASP_WIDTH_EPSILON_M = 0.01
# A path the IK cannot follow closer than this is treated as unreachable.
_MAX_PATH_DEVIATION_M = 0.03
_MAX_PATH_DEVIATION_RAD = math.radians(10.0)
#: IK is solved every IK_EVERY control ticks; joint targets are interpolated in between.
IK_EVERY = 2
# The IK's own end-of-segment accuracy (the physics check afterwards is looser).
_IK_TOLERANCE_M = 1e-3
_IK_TOLERANCE_RAD = math.radians(0.5)


class SimWorld(Protocol):
    """What MujocoRobot needs of a simulated world (leracs.sim.World provides it)."""

    model: mujoco.MjModel
    data: mujoco.MjData

    def step(self, n: int = 1) -> None: ...


def _fmt(p: np.ndarray) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m"


def _mat_to_quat(mat: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(mat, dtype=float).reshape(9))
    return quat_normalized(quat)


@dataclass(frozen=True)
class MotionLimits:
    """Speeds, heights and tolerances of :class:`MujocoRobot`'s motions.

    max_speed_mps: peak TCP speed of a motion at speed=1.
    max_angular_speed_rps: peak rotation speed of the TCP at speed=1 (rad/s).
    max_joint_speed_rps: peak joint speed of home() (rad/s).
    lift_height_m: least TCP height of the "lift" approach (above the table top).
    clearance_m: gap kept between a held object or the fingertips and the tallest known
    object on the table during "lift".
    position_tolerance_m, angle_tolerance_rad: how close a motion must end.
    blocked_tolerance_m: how far something may push the TCP off its planned path before
    the motion stops with CollisionError (tracking error is ~2 mm).
    upright_tolerance_rad: largest tilt of a target from gripper-down while ``upright`` is
    set (init_constraints sets it); steeper targets raise WorkspaceError.
    """

    max_speed_mps: float = 0.4
    max_angular_speed_rps: float = 1.5
    max_joint_speed_rps: float = 1.0
    lift_height_m: float = 0.20
    clearance_m: float = 0.05
    position_tolerance_m: float = 0.005
    blocked_tolerance_m: float = 0.02
    angle_tolerance_rad: float = math.radians(3.0)
    upright_tolerance_rad: float = math.radians(10.0)

    def __post_init__(self) -> None:
        if min(self.max_speed_mps, self.max_angular_speed_rps, self.max_joint_speed_rps) <= 0.0:
            raise UsageError("maximum speeds must be positive")


class MujocoRobot:
    """The FR3 of a MuJoCo world driven through mink differential IK.

    Args:
        world: the simulated world (model, data, step(n)); its arm must be franky-sim's FR3
            with a ``tcp`` site on the hand and, for T_base_camera, a ``wrist`` camera.
        workspace: box the TCP targets must lie in.
        control_hz: rate at which actuator targets are updated; physics steps in between.
        limits: speeds, heights and tolerances of the motions.
        realtime: sleep so simulated time keeps pace with the wall clock (for viewing).
        camera: name of the camera that T_base_camera reports.
    """

    def __init__(
        self,
        world: SimWorld,
        *,
        workspace: Workspace | None = None,
        control_hz: float = 100.0,
        limits: MotionLimits | None = None,
        realtime: bool = False,
        camera: str = "wrist",
    ) -> None:
        if not 1.0 <= control_hz <= 1000.0:
            raise UsageError(f"control_hz {control_hz} is not allowed; use 1..1000 Hz")
        self.world = world
        self.model, self.data = world.model, world.data
        self.workspace = workspace if workspace is not None else Workspace()
        self.substeps = max(1, round(1.0 / (control_hz * self.model.opt.timestep)))
        self.dt_s = self.substeps * float(self.model.opt.timestep)
        self.control_hz = 1.0 / self.dt_s
        self.limits = limits if limits is not None else MotionLimits()
        self.realtime = realtime
        self.camera = camera
        #: Set by init_constraints: refuse targets tilted more than limits.upright_tolerance_rad.
        self.upright = False
        #: Called after every control tick's physics steps (e.g. a recorder taking frames).
        self.tick_listeners: list[Callable[[], None]] = []
        #: What the executor reports of the table (perceived objects, what the hand holds).
        self.surroundings = Surroundings()

        m = self.model
        joints = [m.joint(n) for n in ARM_JOINTS]
        self._arm_qadr = np.array([j.qposadr[0] for j in joints])
        self._arm_dof = np.array([j.dofadr[0] for j in joints])
        self._arm_act = np.array([self._actuator_of(j.id) for j in joints])
        kp = m.actuator_gainprm[self._arm_act, 0]
        kv = -m.actuator_biasprm[self._arm_act, 2]
        # ctrl = q + (kv / kp) qd turns the actuators' damping into velocity tracking.
        self._velocity_ff_s = np.where(kp > 0, kv / np.maximum(kp, 1e-9), 0.0)
        self._ctrl_range = m.actuator_ctrlrange[self._arm_act].copy()
        # Links with gravcomp are compensated by MuJoCo itself.
        self._gravity_ff = int(getattr(m, "ngravcomp", 0)) == 0
        self._site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tcp")
        if self._site < 0:
            raise RobotError("the world has no site 'tcp' on the hand; MujocoRobot needs it")
        key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
        self.home_rad = np.array(m.key_qpos[key][self._arm_qadr]) if key >= 0 else np.array(HOME_RAD, dtype=float)

        self.reflex = TableReflex(m)
        self.gripper = MujocoGripper(m, self.data)
        self._forward()
        hand = m.body("hand").id
        R_hand = self.data.xmat[hand].reshape(3, 3)
        tcp_pos_in_hand = R_hand.T @ (self.data.site_xpos[self._site] - self.data.xpos[hand])
        tcp_rot_in_hand = R_hand.T @ self.data.site_xmat[self._site].reshape(3, 3)
        self.ik = ArmIK(tcp_pos_in_hand, _mat_to_quat(tcp_rot_in_hand))
        self.ik.posture_task.set_target(self._ik_posture_target(self.home_rad))
        self._check_kinematics()
        self._last_time_s = float(self.data.time)
        self._sync()
        self._rt_origin = (0.0, 0.0)

    # ----------------------------------------------------------------- protocol

    def home(self) -> None:
        """Lift straight up to lift_height_m if lower, then move joint-wise to home."""
        self._start_realtime()
        pose = self.tcp_pose()
        if pose.position_m[2] < self.limits.lift_height_m - 0.01:
            up = pose.position_m.copy()
            up[2] = min(self.limits.lift_height_m, self.workspace.max_m[2])
            self._move_cartesian([(up, pose.quat_wxyz)], speed=1.0, target=up)
        q0 = self._sync()
        segment = JointSegment.between(q0, self.home_rad, max_joint_speed_rps=self.limits.max_joint_speed_rps)
        n = max(1, math.ceil(segment.duration_s / self.dt_s))
        ticks = np.array([segment.sample(k * self.dt_s) for k in range(1, n + 1)])
        tcp = np.array([self.ik.tcp_pose(q)[0] for q in ticks])
        self._execute(ticks, tcp, "home")
        for _ in range(round(1.0 / self.dt_s)):
            if np.max(np.abs(self.joint_positions() - self.home_rad)) < 2e-3:
                break
            self._tick(self.home_rad, np.zeros(7), "home")
        self.ik.set_q(self.home_rad)

    def move_to(self, pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        """Move the TCP to *pose*; ``speed`` scales the peak speeds, 0 < speed <= 1.

        ``"lift"`` rises to a safe height (lift_height_m, or higher to clear the tallest
        known object with what the hand holds, :func:`~leracs.robot.clearance.travel_height_m`),
        moves over and goes down to the target. It travels at the start's or the target's
        height where that is higher, and where that path leaves the arm's reach (a high
        start or target far out), at the safe height, rising or going down at the ends.
        """
        target_p = np.asarray(pose.position_m, dtype=float).reshape(3)
        if not np.all(np.isfinite(target_p)):
            raise UsageError("a target position must be finite")
        try:
            target_q = quat_normalized(pose.quat_wxyz)
        except ValueError as exc:
            raise UsageError(f"target orientation: {exc}") from exc
        if approach not in APPROACHES:
            raise UsageError(f"unknown approach {approach!r}; allowed: {', '.join(APPROACHES)}")
        if not 0.0 < speed <= 1.0:
            raise UsageError(f"speed {speed} is not allowed; use 0 < speed <= 1")
        self.workspace.check(target_p)
        if self.upright:
            check_upright(target_q, self.limits.upright_tolerance_rad)
        self._start_realtime()
        self._sync()
        if approach == "direct":
            self._move_cartesian([(target_p, target_q)], speed=speed, target=target_p)
            return
        start_p, start_q = self.ik.tcp_pose()

        def over(z: float) -> list[tuple[np.ndarray, np.ndarray]]:
            return [
                (np.array([start_p[0], start_p[1], z]), start_q),
                (np.array([target_p[0], target_p[1], z]), target_q),
                (target_p, target_q),
            ]

        low = travel_height_m(
            start_p,
            target_p,
            floor_m=self.limits.lift_height_m,
            clearance_m=self.limits.clearance_m,
            surroundings=self.surroundings,
            max_z_m=self.workspace.max_m[2],
        )
        high = max(low, float(start_p[2]), float(target_p[2]))
        waypoints, planned = over(high), None
        if high > low:
            try:  # travelling at the higher end's height is shorter, but far out it may leave the reach
                planned = self._plan(waypoints, speed)
            except UnreachableError:
                waypoints = over(low)  # planned afresh from the measured joints by _move_cartesian
        self._move_cartesian(waypoints, speed=speed, target=target_p, planned=planned)

    def open_gripper(self, width_m: float = 0.08) -> None:
        """Servo the fingers apart to *width_m* (m); returns when they stop."""
        target = min(width_m, self.gripper.max_width_m)
        self.gripper.command_width(target)
        self._start_realtime()
        still = [0]

        def done() -> bool:
            # At the width, or stalled against something for a while.
            still[0] = still[0] + 1 if abs(self.gripper.speed_mps) < 1e-3 else 0
            return abs(self.gripper.width_m - target) < 1e-3 or still[0] >= 10

        self._hold(done, max_s=1.5, min_s=0.05)

    def grasp(self, width_m: float = 0.0, force_n: float = 40.0) -> bool:
        """Close with *force_n* per finger; True when an object is held between the fingers.

        With width_m > 0 the fingers must also stop within GRASP_WIDTH_EPSILON_M of it.
        The gripper stays closed (squeezing) whatever the result.
        """
        if not 0.0 <= width_m <= self.gripper.max_width_m:
            raise UsageError(f"grasp width {width_m} m is not allowed; use 0..{self.gripper.max_width_m:.3f} m")
        self.gripper.command_force(force_n)
        self._start_realtime()
        still = [0]

        def stopped() -> bool:
            squeezing = self.gripper.mode is GripperMode.SQUEEZING
            still[0] = still[0] + 1 if squeezing and abs(self.gripper.speed_mps) < 5e-3 else 0
            return still[0] >= 5

        self._hold(stopped, max_s=1.5, min_s=0.1)
        state = self.gripper_state()
        if not state.is_grasped:
            return False
        return width_m == 0.0 or abs(state.width_m - width_m) <= GRASP_WIDTH_EPSILON_M

    def gripper_state(self) -> GripperState:
        """The measured width; grasped while the fingers squeeze and stopped apart (as the
        real hand reports it: from the width, not from what touches the fingers)."""
        width = self.gripper.width_m
        holding = self.gripper.mode is GripperMode.SQUEEZING and width > MIN_GRASP_WIDTH_M
        return GripperState(width_m=width, is_grasped=holding)

    def joint_positions(self) -> np.ndarray:
        """Measured arm joint angles (7,) in radians."""
        return np.array(self.data.qpos[self._arm_qadr])

    def tcp_pose(self) -> Pose:
        """Measured TCP pose in the base frame."""
        self._forward()
        return Pose(
            np.array(self.data.site_xpos[self._site]),
            _mat_to_quat(self.data.site_xmat[self._site]),
        )

    def T_base_camera(self) -> np.ndarray:
        """Pose (4, 4) of the wrist camera in the base frame, OpenCV axes (x right, y down)."""
        cam = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, self.camera)
        if cam < 0:
            raise UsageError(f"the world has no camera {self.camera!r}")
        self._forward()
        T = np.eye(4)
        T[:3, :3] = self.data.cam_xmat[cam].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        T[:3, 3] = self.data.cam_xpos[cam]
        return T

    # ----------------------------------------------------------------- internals

    def _actuator_of(self, joint_id: int) -> int:
        m = self.model
        for a in range(m.nu):
            if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and m.actuator_trnid[a, 0] == joint_id:
                return a
        raise RobotError(f"no actuator drives joint {m.joint(joint_id).name}")

    def _ik_posture_target(self, q_arm: np.ndarray) -> np.ndarray:
        q = self.ik.configuration.q.copy()
        q[[self.ik.model.joint(n).qposadr[0] for n in ARM_JOINTS]] = q_arm
        return q

    def _forward(self) -> None:
        forward = getattr(self.world, "forward", None)
        if callable(forward):
            forward()
        else:
            mujoco.mj_forward(self.model, self.data)

    def _check_kinematics(self) -> None:
        """The IK's copy of the arm must put the TCP where the world does."""
        scratch = mujoco.MjData(self.model)
        for offset in (0.0, 0.3):
            scratch.qpos[:] = self.data.qpos
            q = self.home_rad + offset
            scratch.qpos[self._arm_qadr] = q
            mujoco.mj_kinematics(self.model, scratch)
            p, _ = self.ik.tcp_pose(q)
            error = float(np.linalg.norm(p - scratch.site_xpos[self._site]))
            if error > 1e-4:
                raise RobotError(
                    f"the world's arm is not franky-sim's FR3 (TCP {error * 1000:.1f} mm off): "
                    "MujocoRobot needs the FR3 base at the world origin"
                )

    def _sync(self) -> np.ndarray:
        """Start the next command from the measured joints (and notice a world reset)."""
        if self.data.time < self._last_time_s:
            self.gripper.forget_grasp()
        self._last_time_s = float(self.data.time)
        q = self.joint_positions()
        self.ik.set_q(q)
        return self.ik.q_rad

    def _start_realtime(self) -> None:
        self._rt_origin = (float(self.data.time), time.perf_counter())

    def _tick(self, q_cmd: np.ndarray, qd_cmd: np.ndarray, what: str | None, tcp_m: np.ndarray | None = None) -> None:
        """One control period: set targets, step physics. With *what* (a motion's name) a
        tripped reflex, or the TCP pushed more than blocked_tolerance_m off its planned
        position *tcp_m*, stops the arm and raises CollisionError."""
        d = self.data
        lo, hi = self._ctrl_range.T
        d.ctrl[self._arm_act] = np.clip(q_cmd + self._velocity_ff_s * qd_cmd, lo, hi)
        if self._gravity_ff:
            d.qfrc_applied[self._arm_dof] = d.qfrc_bias[self._arm_dof]
        self.gripper.update()
        self.world.step(self.substeps)
        self._last_time_s = float(d.time)
        for listener in self.tick_listeners:
            listener()
        if what is not None:
            if self.reflex.tripped(d):
                tcp = np.array(d.site_xpos[self._site])
                self._halt()
                raise CollisionError(
                    f"the arm's collision reflex stopped it (TCP at {_fmt(tcp)}, "
                    f"{tcp[2] * 1000:.0f} mm above the table top) during {what}"
                )
            if tcp_m is not None:
                tcp = np.array(d.site_xpos[self._site])
                off_m = float(np.linalg.norm(tcp - tcp_m))
                if off_m > self.limits.blocked_tolerance_m:
                    self._halt()
                    raise CollisionError(self._blocked_text(tcp, off_m, what))
        if self.realtime:
            sim0, wall0 = self._rt_origin
            ahead = (d.time - sim0) - (time.perf_counter() - wall0)
            if ahead > 0:
                time.sleep(ahead)

    def _blocked_text(self, tcp_m: np.ndarray, off_m: float, what: str) -> str:
        """A blocked motion in the words of what the arm knows: the nearest perceived object."""
        blocker = self.surroundings.describe_near(tcp_m)
        held = f" holding {self.surroundings.held_label}" if self.surroundings.held_label else ""
        return f"the arm{held} was blocked by {blocker} ({off_m * 1000:.0f} mm off its path) during {what}"

    def _halt(self) -> None:
        """Stop where the arm is (after a collision)."""
        q = self._sync()
        for _ in range(max(1, round(0.1 / self.dt_s))):
            self._tick(q, np.zeros(7), None)

    def _hold(self, until: Callable[[], bool], *, max_s: float, min_s: float = 0.0) -> bool:
        """Keep the arm still and step until *until()* or max_s; True if it came true."""
        q = self._sync()
        zero = np.zeros(7)
        for k in range(1, max(1, math.ceil(max_s / self.dt_s)) + 1):
            self._tick(q, zero, None)
            if k * self.dt_s >= min_s and until():
                return True
        return False

    def _execute(self, ticks: np.ndarray, tcp: np.ndarray, what: str) -> None:
        """Follow joint targets (N, 7), one per control tick; tcp (N, 3) is where each
        should put the TCP."""
        if len(ticks) == 0:
            return
        qd = np.gradient(ticks, self.dt_s, axis=0) if len(ticks) > 1 else np.zeros_like(ticks)
        for q, v, p in zip(ticks, qd, tcp, strict=True):
            self._tick(q, v, what, p)

    def _plan(self, waypoints: list[tuple[np.ndarray, np.ndarray]], speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint targets (N, 7) and the TCP positions (N, 3) they give, along straight
        segments through *waypoints*; raises UnreachableError (nothing has moved yet) if
        the IK cannot follow them."""
        ticks: list[np.ndarray] = []
        tcp: list[np.ndarray] = []
        p_prev, q_prev = self.ik.tcp_pose()
        for p, q in waypoints:
            if np.linalg.norm(p - p_prev) < 1e-3 and quat_angle_rad(q, q_prev) < math.radians(0.5):
                continue
            segment = CartesianSegment.between(
                p_prev,
                q_prev,
                p,
                q,
                max_speed_mps=self.limits.max_speed_mps * speed,
                max_angular_speed_rps=self.limits.max_angular_speed_rps * speed,
            )
            # IK at every IK_EVERY-th tick, joint targets linearly in between.
            ik_dt = IK_EVERY * self.dt_s
            for k in range(1, math.ceil(segment.duration_s / ik_dt) + 1):
                p_k, q_k = segment.sample(k * ik_dt)
                q_before = ticks[-1] if ticks else self.ik.q_rad
                p_before = tcp[-1] if tcp else p_prev
                q_arm = self.ik.step(p_k, q_k, ik_dt)
                p_ik, q_ik = self.ik.tcp_pose()
                for i in range(1, IK_EVERY):
                    ticks.append(q_before + (q_arm - q_before) * (i / IK_EVERY))
                    tcp.append(p_before + (p_ik - p_before) * (i / IK_EVERY))
                ticks.append(q_arm)
                tcp.append(p_ik)
                dev_m = float(np.linalg.norm(p_ik - p_k))
                dev_rad = quat_angle_rad(q_ik, q_k)
                if dev_m > _MAX_PATH_DEVIATION_M or dev_rad > _MAX_PATH_DEVIATION_RAD:
                    raise UnreachableError(
                        f"the arm cannot follow the line to {_fmt(p)} (off by "
                        f"{dev_m * 1000:.0f} mm, {math.degrees(dev_rad):.0f} deg at {_fmt(p_k)})"
                    )
            for q_arm, p_ik in self.ik.converge(p, q, self.dt_s):
                ticks.append(q_arm)
                tcp.append(p_ik)
            err_m, err_rad = self.ik.pose_error(p, q)
            if err_m > _IK_TOLERANCE_M or err_rad > _IK_TOLERANCE_RAD:
                raise UnreachableError(
                    f"no arm configuration reaches {_fmt(p)} with that orientation "
                    f"(closest: {err_m * 1000:.0f} mm, {math.degrees(err_rad):.1f} deg off)"
                )
            p_prev, q_prev = p, q
        return np.array(ticks).reshape(-1, 7), np.array(tcp).reshape(-1, 3)

    def _move_cartesian(
        self,
        waypoints: list[tuple[np.ndarray, np.ndarray]],
        *,
        speed: float,
        target: np.ndarray,
        planned: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Follow *waypoints*, along the joint targets and TCP positions *planned* for them if given."""
        if planned is not None:  # planned from the present joints just now
            start = self.joint_positions()
            ticks, tcp = planned
        else:
            start = self._sync()
            try:
                ticks, tcp = self._plan(waypoints, speed)
            except UnreachableError:
                self.ik.set_q(start)
                raise
        what = f"the move to {_fmt(target)}"
        self._execute(ticks, tcp, what)
        q_final = ticks[-1] if len(ticks) else start
        goal_p, goal_q = waypoints[-1]
        zero = np.zeros(7)
        for _ in range(round(1.0 / self.dt_s)):
            err_m, err_rad = self._measured_error(goal_p, goal_q)
            speed_rps = float(np.max(np.abs(self.data.qvel[self._arm_dof])))
            if err_m < 1e-3 and err_rad < math.radians(0.3) and speed_rps < 0.01:
                break
            self._tick(q_final, zero, what, goal_p)
        err_m, err_rad = self._measured_error(goal_p, goal_q)
        if err_m > self.limits.position_tolerance_m or err_rad > self.limits.angle_tolerance_rad:
            raise UnreachableError(
                f"the TCP stopped {err_m * 1000:.1f} mm, {math.degrees(err_rad):.1f} deg from "
                f"the target {_fmt(goal_p)}; allowed {self.limits.position_tolerance_m * 1000:.0f} mm, "
                f"{math.degrees(self.limits.angle_tolerance_rad):.0f} deg"
            )

    def _measured_error(self, position_m: np.ndarray, quat_wxyz: np.ndarray) -> tuple[float, float]:
        """Distance (m) and angle (rad) of the measured TCP (as of the last step) from a pose."""
        p = self.data.site_xpos[self._site]
        q = _mat_to_quat(self.data.site_xmat[self._site])
        return float(np.linalg.norm(p - position_m)), quat_angle_rad(q, quat_wxyz)
