"""The Franka hand of a MuJoCo model, driven like the real one: move to a width, or
close at a fixed speed and then squeeze with a force.

franky-sim's hand is one ``general`` actuator on the tendon ``split`` (half the sum of the
two finger joints): force = g * ctrl - k * length - b * speed, ctrl 0..255 for 0..0.08 m,
so as shipped it squeezes only a few newtons. Both commands recompute ctrl every control
tick (:meth:`MujocoGripper.update`):

* width: the servo's own equilibrium g * ctrl = k * target, plus a push through the
  finger joints' friction (~1.1 N as shipped, enough to stall the stock servo short of
  its target) that fades out within a millimetre of the target;
* grasp: ctrl = (k * length - F) / g, which makes the servo's force the constant F: a
  small F (friction plus damping at the closing speed) until the fingers stop on
  something, then twice the asked force (each finger gets half the tendon force).

The actuator's gains are left alone; only its control range is widened below 0 (once,
idempotently), so copies and resets of the world stay consistent.
Widths in metres (sum of both finger openings), forces in newtons, speeds in m/s.
"""

from __future__ import annotations

from enum import Enum

import mujoco
import numpy as np

from leracs.errors import UsageError
from leracs.robot.base import RobotError

HAND_ACTUATOR = "hand"
FINGER_JOINTS = ("finger_joint1", "finger_joint2")
#: Closing speed of the width during a grasp; the real hand's default is 0.1 m/s.
CLOSING_SPEED_MPS = 0.1
# The fingers count as stopped on an object below this fraction of the closing speed.
_STOPPED_FRACTION = 0.25
_MIN_CLOSING_TICKS = 4
#: Fingers still at least this far apart (m) when the slip rule can fire: held objects
#: are at least 1 cm wide (MIN_GRASP_WIDTH_M of MujocoRobot).
_SLIP_MIN_WIDTH_M = 0.008
#: Closing faster than this while squeezing means the held object is gone (m/s; the
#: fingers close at CLOSING_SPEED_MPS before they squeeze).
_SLIP_SPEED_MPS = 3.0 * CLOSING_SPEED_MPS


class GripperMode(Enum):
    WIDTH = "width"
    CLOSING = "closing"
    SQUEEZING = "squeezing"


class MujocoGripper:
    """Width and force commands for the hand actuator; reads the finger joints.

    Call :meth:`update` once per control tick, before stepping physics.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.model, self.data = model, data
        act = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, HAND_ACTUATOR)
        if act < 0:
            raise RobotError(f"the world has no actuator {HAND_ACTUATOR!r} (the Franka hand)")
        self.actuator = int(act)
        joints = [model.joint(n) for n in FINGER_JOINTS]
        self._qadr = np.array([j.qposadr[0] for j in joints])
        self._dofadr = np.array([j.dofadr[0] for j in joints])
        self.max_width_m = float(sum(model.jnt_range[j.id][1] for j in joints))
        self._gain = float(model.actuator_gainprm[self.actuator, 0])
        self._stiffness = -float(model.actuator_biasprm[self.actuator, 1])
        self._damping = -float(model.actuator_biasprm[self.actuator, 2])
        if self._gain <= 0.0 or self._stiffness <= 0.0:
            raise RobotError("the hand actuator is not a position servo (gain, stiffness > 0)")
        # Each finger joint receives half of the tendon force.
        _, hi = model.actuator_forcerange[self.actuator]
        limited = bool(model.actuator_forcelimited[self.actuator]) and hi > 0
        self.max_force_n = 0.5 * float(hi) if limited else 100.0
        friction = float(np.max(model.dof_frictionloss[self._dofadr]))
        joint_damping = float(np.max(model.dof_damping[self._dofadr]))
        tendon_speed = 0.5 * CLOSING_SPEED_MPS
        # Tendon force that closes at the closing speed against friction and damping.
        self._friction_force_n = 2.0 * friction
        self._closing_force_n = self._friction_force_n + (self._damping + 2.0 * joint_damping) * tendon_speed
        lowest = -(2.0 * self.max_force_n + self._closing_force_n) / self._gain
        highest = (self._stiffness * 0.5 * self.max_width_m + self._friction_force_n) / self._gain
        lo, hi = model.actuator_ctrlrange[self.actuator]
        model.actuator_ctrlrange[self.actuator] = (min(float(lo), 1.05 * lowest), max(float(hi), highest))
        self._force_n = 0.0
        self._target_length_m: float | None = None  # None: keep the current control
        self._ticks = 0
        self.mode = GripperMode.WIDTH
        if data.ctrl[self.actuator] < 0.0:  # a copy of a world that was squeezing
            self.mode = GripperMode.SQUEEZING
            squeeze = self._stiffness * 0.5 * self.width_m - self._gain * data.ctrl[self.actuator]
            self._force_n = float(np.clip(0.5 * squeeze, 1e-3, self.max_force_n))

    @property
    def width_m(self) -> float:
        """Distance between the fingers (m), 0 closed .. max_width_m open."""
        return float(np.sum(self.data.qpos[self._qadr]))

    @property
    def speed_mps(self) -> float:
        """Rate of change of the width (m/s)."""
        return float(np.sum(self.data.qvel[self._dofadr]))

    @property
    def force_mode(self) -> bool:
        """Whether the last command was a grasp (closing or squeezing)."""
        return self.mode is not GripperMode.WIDTH

    def command_width(self, width_m: float) -> None:
        """Servo the fingers to *width_m* with the model's own gains."""
        if not 0.0 <= width_m <= self.max_width_m + 1e-9:
            raise UsageError(f"gripper width {width_m} m is not allowed; use 0..{self.max_width_m:.3f} m")
        self._target_length_m = 0.5 * width_m
        self.mode = GripperMode.WIDTH
        self.update()

    def command_force(self, force_n: float) -> None:
        """Close at CLOSING_SPEED_MPS, then squeeze with *force_n* per finger."""
        if not 0.0 < force_n <= self.max_force_n:
            raise UsageError(f"grasp force {force_n} N is not allowed; use (0, {self.max_force_n:.0f}] N")
        self._force_n = force_n
        self._ticks = 0
        self.mode = GripperMode.CLOSING
        self.update()

    def update(self) -> None:
        """Recompute the control of a grasp from the current finger opening."""
        length = 0.5 * self.width_m
        if self.mode is GripperMode.WIDTH:
            if self._target_length_m is None:
                return
            # Servo equilibrium g * ctrl = k * target, plus a push through the joints'
            # friction that fades out within a millimetre of the target.
            error = self._target_length_m - length
            push = self._friction_force_n * float(np.clip(error / 1e-3, -1.0, 1.0))
            self.data.ctrl[self.actuator] = (self._stiffness * self._target_length_m + push) / self._gain
            return
        self._ticks += 1
        if (
            self.mode is GripperMode.SQUEEZING
            and self.speed_mps < -_SLIP_SPEED_MPS
            and self.width_m > _SLIP_MIN_WIDTH_M
        ):
            # Squeezing fingers that close fast have lost what they held, or the object gave
            # way (a cube off the fingers' centre slides onto the second finger): close at
            # the closing speed again, so they stop on it or end shut (a full squeeze would
            # slam them into each other and lock them).
            self.mode = GripperMode.CLOSING
            self._ticks = _MIN_CLOSING_TICKS
            self.update()
            return
        if self.mode is GripperMode.CLOSING and self._ticks > _MIN_CLOSING_TICKS:
            if self.width_m < 1e-3:
                # Closed on nothing: hold the fingers shut; squeezing them into each other
                # would lock them so that they never open again.
                self.mode = GripperMode.WIDTH
                self._target_length_m = 0.0
                self.update()
                return
            if abs(self.speed_mps) < _STOPPED_FRACTION * CLOSING_SPEED_MPS:
                self.mode = GripperMode.SQUEEZING
        tendon_force = 2.0 * self._force_n if self.mode is GripperMode.SQUEEZING else self._closing_force_n
        self.data.ctrl[self.actuator] = (self._stiffness * length - tendon_force) / self._gain

    def forget_grasp(self) -> None:
        """Back to width mode, keeping the current control (after the world was reset)."""
        self.mode = GripperMode.WIDTH
        self._target_length_m = None
