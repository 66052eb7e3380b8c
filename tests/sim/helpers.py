"""Arm helpers for the sim tests: a small IK, driving the actuators, the low camera state."""

from __future__ import annotations

import mujoco
import numpy as np

from leracs.sim import World

#: The "low camera state": TCP above the middle of the table, gripper pointing down.
LOW_CAMERA_TCP_M = np.array([0.45, 0.0, 0.45])


def move_tcp(world: World, target_m: np.ndarray, rotation: np.ndarray, iterations: int = 400) -> None:
    """Damped least-squares IK on the arm joints (within their limits); teleports the arm
    to the solution and fails the test if there is none."""
    model, data = world.model, world.data
    site = model.site("tcp").id
    joints = [model.joint(f"fr3_joint{i}").id for i in range(1, 8)]
    low, high = model.jnt_range[joints, 0], model.jnt_range[joints, 1]
    jac_p, jac_r = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    q = world.arm_joint_positions()
    err = np.ones(6)
    for _ in range(iterations):
        world.set_arm_joint_positions(q)
        pos, rot = data.site_xpos[site], data.site_xmat[site].reshape(3, 3)
        err = np.concatenate([target_m - pos, 0.5 * sum(np.cross(rot[:, i], rotation[:, i]) for i in range(3))])
        if np.linalg.norm(err) < 1e-7:
            break
        mujoco.mj_jacSite(model, data, jac_p, jac_r, site)
        jac = np.vstack([jac_p, jac_r])[:, :7]
        dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), err)
        dq *= min(1.0, 0.2 / max(np.abs(dq).max(), 1e-12))
        q = np.clip(q + dq, low + 1e-3, high - 1e-3)
    assert np.linalg.norm(err) < 1e-5, f"no IK solution for {target_m}"
    world.set_arm_joint_positions(q)


def solve_ik(world: World, target_m: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Arm joint angles (7,) that put the TCP at *target_m* with *rotation*; *world* is untouched."""
    scratch = world.copy()
    try:
        move_tcp(scratch, target_m, rotation)
        return scratch.arm_joint_positions()
    finally:
        scratch.close()


def drive_arm(world: World, q_target: np.ndarray, duration_s: float) -> None:
    """Move the position actuators' targets linearly to *q_target* over *duration_s*."""
    start = world.arm_joint_positions()
    steps = max(1, round(duration_s / world.model.opt.timestep))
    for k in range(1, steps + 1):
        world.data.ctrl[:7] = start + (q_target - start) * k / steps
        world.step()


def low_camera_state(world: World) -> None:
    """Put the arm in the low camera state, keeping the home orientation (pointing down)."""
    _, rotation = world.tcp_pose()
    move_tcp(world, LOW_CAMERA_TCP_M, rotation)
