"""Arm poses for camera views in tests and benchmarks."""

from __future__ import annotations

import mujoco
import numpy as np

from leracs.sim.world import World

#: FR3 joint angles (rad) of the thesis's "low camera state": TCP at (0.45, 0, 0.45) m,
#: gripper pointing down with the home orientation. Found once with mink
#: (FrameTask on the ``tcp`` site + a small posture task from ``home``, 300 steps of
#: 10 ms with daqp), then hard-coded.
LOW_CAMERA_Q_RAD = (0.0, -0.3497, 0.0, -2.1263, 0.0, 1.7767, -0.7853)


def set_low_camera_state(world: World, q_rad: tuple[float, ...] = LOW_CAMERA_Q_RAD) -> None:
    """Put the arm's joints at *q_rad* (no physics step) so the wrist camera looks down."""
    model, data = world.model, world.data
    for i, q in enumerate(q_rad, start=1):
        joint = model.joint(f"fr3_joint{i}").id
        data.qpos[model.jnt_qposadr[joint]] = q
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)


def tcp_position_m(world: World) -> np.ndarray:
    mujoco.mj_kinematics(world.model, world.data)
    return np.array(world.data.site_xpos[world.model.site("tcp").id])
