"""The strengthened gripper holds a block while the arm moves; the block is inside_hand()."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from leracs.sim import World
from leracs.sim.arm import GRIPPER_ACTUATOR, GRIPPER_CLOSED_CTRL, GRIPPER_OPEN_CTRL

from .helpers import drive_arm, move_tcp, solve_ik

MakeWorld = Callable[..., World]


@pytest.mark.parametrize("name", ["red_cube", "yellow_rectangle"])
def test_a_grasped_block_is_lifted_swung_and_held(make_world: MakeWorld, name: str) -> None:
    world = make_world("complex")
    block = world.layout.by_name(name)
    gripper = world.model.actuator(GRIPPER_ACTUATOR).id
    _, down = world.tcp_pose()
    top = world.object_position_m(block) + np.array([0.0, 0.0, block.size_m[2] / 2])
    grip_point = top - np.array([0.0, 0.0, 0.02])
    move_tcp(world, grip_point + np.array([0.0, 0.0, 0.08]), down)
    drive_arm(world, solve_ik(world, grip_point, down), 0.5)
    world.step(50)
    world.data.ctrl[gripper] = GRIPPER_CLOSED_CTRL
    world.step(250)
    assert str(world.ground_truth_environment().state_of(block.entity)) == "on_something(<table>)"
    drive_arm(world, solve_ik(world, grip_point + np.array([0.0, 0.0, 0.2]), down), 0.8)
    world.step(100)
    assert str(world.ground_truth_environment().state_of(block.entity)) == "inside_hand()"
    tcp, rotation = world.tcp_pose()
    held_at = rotation.T @ (world.object_position_m(block) - tcp)
    # Swing the base joint and the elbow back and forth for 2 s.
    lifted = world.arm_joint_positions()
    for k in range(1000):
        phase = np.sin(2 * np.pi * k / 1000)
        world.data.ctrl[0] = lifted[0] + 0.5 * phase
        world.data.ctrl[3] = lifted[3] + 0.2 * phase
        world.step()
    world.data.ctrl[:7] = lifted
    world.step(300)
    tcp, rotation = world.tcp_pose()
    slip = rotation.T @ (world.object_position_m(block) - tcp) - held_at
    assert np.linalg.norm(slip) < 0.002
    assert str(world.ground_truth_environment().state_of(block.entity)) == "inside_hand()"
    # Opening the hand drops it back onto the table.
    world.data.ctrl[gripper] = GRIPPER_OPEN_CTRL
    world.step(500)
    assert str(world.ground_truth_environment().state_of(block.entity)) == "on_something(<table>)"
    assert world.warnings() == {}


def test_an_open_gripper_around_a_block_does_not_hold_it(make_world: MakeWorld) -> None:
    world = make_world("simple")
    cube = world.layout.by_name("red_cube")
    tcp, _ = world.tcp_pose()
    world.set_object_pose(cube, tcp, (1.0, 0.0, 0.0, 0.0))
    assert str(world.ground_truth_environment().state_of(cube.entity)) != "inside_hand()"
