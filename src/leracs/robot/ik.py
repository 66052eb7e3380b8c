"""Differential inverse kinematics of the FR3 arm with mink.

The solver runs on its own kinematic copy of the arm (franky-sim's ``fr3.xml`` without
geometry, plus a ``tcp`` site), so it never touches the simulated objects and stays fast
(~0.1 ms per step). Tasks: the TCP frame (position + orientation), a light posture task
towards the home configuration for the redundant seventh degree of freedom; limits: joint
ranges and joint speeds; the fingers are frozen. Angles in radians, positions in metres,
quaternions (w, x, y, z).
"""

from __future__ import annotations

import logging
from importlib import resources

import mink
import mujoco
import numpy as np

from leracs.robot.base import UnreachableError
from leracs.robot.trajectory import quat_angle_rad, quat_normalized

ARM_JOINTS: tuple[str, ...] = tuple(f"fr3_joint{i}" for i in range(1, 8))
#: FR3 joint speed limits (rad/s), Franka's datasheet.
MAX_JOINT_SPEED_RPS: tuple[float, ...] = (2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26)
#: FR3 home configuration (rad), the ``home`` keyframe of fr3.xml.
HOME_RAD: tuple[float, ...] = (0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853)

# mink logs a warning on every step when the start is a hair outside a joint range.
logging.getLogger("mink").setLevel(logging.ERROR)


def fr3_xml_path() -> str:
    """Path of the FR3 + Franka hand model shipped by franky-sim."""
    return str(resources.files("franky_sim").joinpath("assets", "fr3.xml"))


def _kinematic_model(tcp_pos_in_hand: np.ndarray, tcp_quat_in_hand: np.ndarray) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(fr3_xml_path())
    # Geometry is irrelevant to kinematics; dropping it skips loading the meshes.
    for geom in list(spec.geoms):
        spec.delete(geom)
    for mesh in list(spec.meshes):
        spec.delete(mesh)
    spec.body("hand").add_site(name="tcp", pos=list(tcp_pos_in_hand), quat=list(tcp_quat_in_hand))
    return spec.compile()


class ArmIK:
    """Differential IK on the arm joints; holds the commanded joint configuration."""

    def __init__(
        self,
        tcp_pos_in_hand: np.ndarray,
        tcp_quat_in_hand: np.ndarray,
        *,
        posture_cost: float = 5e-3,
        lm_damping: float = 1e-3,
    ) -> None:
        self.model = _kinematic_model(tcp_pos_in_hand, tcp_quat_in_hand)
        self._qadr = np.array([self.model.joint(n).qposadr[0] for n in ARM_JOINTS])
        self._dofadr = np.array([self.model.joint(n).dofadr[0] for n in ARM_JOINTS])
        q0 = self.model.qpos0.copy()
        q0[self._qadr] = HOME_RAD
        self.configuration = mink.Configuration(self.model, q0)
        self.frame_task = mink.FrameTask("tcp", "site", position_cost=1.0, orientation_cost=1.0, lm_damping=lm_damping)
        self.posture_task = mink.PostureTask(self.model, cost=posture_cost)
        self.posture_task.set_target(q0)
        self._posture_cost = posture_cost
        others = [d for d in range(self.model.nv) if d not in set(self._dofadr.tolist())]
        self._constraints = [mink.DofFreezingTask(self.model, dof_indices=others)] if others else []
        self._limits = [
            mink.ConfigurationLimit(self.model),
            mink.VelocityLimit(self.model, dict(zip(ARM_JOINTS, MAX_JOINT_SPEED_RPS, strict=True))),
        ]

    @property
    def q_rad(self) -> np.ndarray:
        """Commanded arm joint angles (7,)."""
        return np.asarray(self.configuration.q[self._qadr].copy())

    @property
    def joint_range_rad(self) -> np.ndarray:
        """Joint ranges (7, 2) of the arm."""
        ids = [self.model.joint(n).id for n in ARM_JOINTS]
        return np.asarray(self.model.jnt_range[ids].copy())

    def set_q(self, q_rad: np.ndarray) -> None:
        q = self.configuration.q.copy()
        lo, hi = self.joint_range_rad.T
        q[self._qadr] = np.clip(q_rad, lo, hi)
        self.configuration.update(q)

    def tcp_pose(self, q_rad: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (3,) and quaternion (4,) at *q_rad* (default: the commanded one)."""
        if q_rad is not None:
            self.set_q(q_rad)
        transform = self.configuration.get_transform_frame_to_world("tcp", "site")
        return np.asarray(transform.translation()), quat_normalized(transform.rotation().wxyz)

    def pose_error(self, position_m: np.ndarray, quat_wxyz: np.ndarray) -> tuple[float, float]:
        """Distance (m) and angle (rad) from the commanded TCP pose to a target."""
        p, q = self.tcp_pose()
        return float(np.linalg.norm(p - position_m)), quat_angle_rad(q, quat_normalized(quat_wxyz))

    def step(self, position_m: np.ndarray, quat_wxyz: np.ndarray, dt_s: float) -> np.ndarray:
        """One IK step of dt_s towards the target; returns the new commanded angles (7,)."""
        target = mink.SE3.from_rotation_and_translation(
            mink.SO3(quat_normalized(quat_wxyz)), np.asarray(position_m, float)
        )
        self.frame_task.set_target(target)
        try:
            velocity = mink.solve_ik(
                self.configuration,
                [self.frame_task, self.posture_task],
                dt_s,
                "daqp",
                limits=self._limits,
                constraints=self._constraints,
            )
        except mink.NoSolutionFound as exc:
            raise UnreachableError(
                f"IK found no solution towards ({position_m[0]:.3f}, {position_m[1]:.3f}, {position_m[2]:.3f}) m"
            ) from exc
        self.configuration.integrate_inplace(velocity, dt_s)
        return self.q_rad

    def converge(
        self,
        position_m: np.ndarray,
        quat_wxyz: np.ndarray,
        dt_s: float,
        *,
        tolerance_m: float = 2e-4,
        tolerance_rad: float = 2e-3,
        max_steps: int = 150,
    ) -> list[tuple[np.ndarray, np.ndarray]]:
        """Steps that bring the commanded pose onto a fixed target: (angles (7,), TCP
        position (3,)) after each.

        The posture task is weakened meanwhile so that it cannot hold the TCP off target.
        Stops early once within tolerance; the caller checks :meth:`pose_error` after.
        """
        target_q = quat_normalized(quat_wxyz)
        steps: list[tuple[np.ndarray, np.ndarray]] = []
        self.posture_task.set_cost(self._posture_cost * 0.02)
        try:
            p, q = self.tcp_pose()
            for _ in range(max_steps):
                if np.linalg.norm(p - position_m) <= tolerance_m and quat_angle_rad(q, target_q) <= tolerance_rad:
                    break
                q_arm = self.step(position_m, target_q, dt_s)
                p, q = self.tcp_pose()
                steps.append((q_arm, p))
        finally:
            self.posture_task.set_cost(self._posture_cost)
        return steps
