"""Scripted pick-and-place with MujocoRobot alone: every block of a layout into a case.

Run as ``.venv/bin/python bench/robot_motion.py [--seeds N] [--settings simple,complex]``.
For each seed and setting it builds the world, then picks each block (cubes and standing
rectangles) and puts it into a case (alternating between the cases, at most two blocks
per case), using ground-truth object poses. It prints

    pick_place_s: V s        mean wall-clock seconds per pick-and-place
    realtime_factor: V x     simulated seconds per wall-clock second
    pick_place_success: V    fraction of blocks that end inside their case

plus the failures, if any. No rendering.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from leracs.robot.base import Pose, RobotError
from leracs.robot.mujoco_robot import MujocoRobot
from leracs.scene.entities import StateKind
from leracs.scene.layout import ObjectKind, ObjectSpec
from leracs.scene.settings import make_layout
from leracs.sim import World

#: Height of the case floor's top above the case bottom (m), see leracs.sim.objects.
CASE_FLOOR_M = 0.006
#: Gap between a released block's bottom and what it is put on (m).
RELEASE_GAP_M = 0.012
#: How far below the object's top the fingers close (m).
GRASP_BELOW_TOP_M = 0.0225


def down_quat(yaw_rad: float) -> np.ndarray:
    """Gripper pointing down, turned by *yaw_rad* about the world z axis (w, x, y, z)."""
    return np.array([0.0, math.cos(yaw_rad / 2), math.sin(yaw_rad / 2), 0.0])


def object_yaw_rad(world: World, spec: ObjectSpec) -> float:
    """Yaw of an object about z, folded into [-45, 45] deg (blocks are square in plan)."""
    _, q = world.object_pose(spec)
    w, x, y, z = q
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return (yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4


#: Half the length of the Franka hand along its finger axis (m).
HAND_HALF_SPAN_M = 0.11


def grasp_yaw_rad(world: World, block: ObjectSpec) -> float:
    """Of the two grasps of a square block (fingers on either pair of faces), the one
    whose hand, ~22 cm long along the finger axis, stays furthest from other objects."""
    centre = world.object_position_m(block)
    base = object_yaw_rad(world, block)
    others = [world.object_position_m(o)[:2] - centre[:2] for o in world.layout.objects if o != block]

    def clearance(yaw: float) -> float:
        # Fingers open along the gripper's y axis: world direction (-sin yaw, cos yaw).
        axis = np.array([-math.sin(yaw), math.cos(yaw)])
        gaps = [np.linalg.norm(d - np.clip(d @ axis, -HAND_HALF_SPAN_M, HAND_HALF_SPAN_M) * axis) for d in others]
        return float(min(gaps, default=1.0))

    options = (base, base + math.pi / 2 if base < 0 else base - math.pi / 2)
    return max(options, key=clearance)


def inside_case(world: World, block: ObjectSpec, case: ObjectSpec) -> bool:
    """The block's centre over the case's interior and its bottom below the case's rim."""
    b = world.object_position_m(block)
    c, _ = world.object_pose(case)
    yaw = object_yaw_rad(world, case)
    rel = np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]]) @ (b[:2] - c[:2])
    half_interior = case.size_m[0] / 2 - CASE_FLOOR_M
    rim_z = c[2] + case.size_m[2] / 2
    return bool(np.all(np.abs(rel) < half_interior) and b[2] - block.size_m[2] / 2 < rim_z)


def pick_place(robot: MujocoRobot, world: World, block: ObjectSpec, case: ObjectSpec, slot_y_m: float) -> str | None:
    """Pick *block* and release it in *case* (offset slot_y_m in the case's frame); the
    reason it failed, or None."""
    centre = world.object_position_m(block)
    top_z = centre[2] + block.size_m[2] / 2
    grasp_z = top_z - GRASP_BELOW_TOP_M
    quat = down_quat(grasp_yaw_rad(world, block))
    robot.open_gripper()
    robot.move_to(Pose(np.array([centre[0], centre[1], top_z + 0.06]), quat), approach="lift")
    robot.move_to(Pose(np.array([centre[0], centre[1], grasp_z]), quat), speed=0.5)
    if not robot.grasp(force_n=40.0):
        return "grasp failed"
    robot.move_to(Pose(np.array([centre[0], centre[1], top_z + 0.06]), quat), speed=0.6)
    case_pos, _ = world.object_pose(case)
    case_yaw = object_yaw_rad(world, case)
    offset = np.array([-math.sin(case_yaw), math.cos(case_yaw), 0.0]) * slot_y_m
    target = case_pos + offset
    hang = grasp_z - centre[2] + block.size_m[2] / 2  # TCP above the block's bottom
    case_bottom = case_pos[2] - case.size_m[2] / 2
    release_z = case_bottom + CASE_FLOOR_M + RELEASE_GAP_M + hang
    place_quat = down_quat(case_yaw)
    robot.move_to(Pose(np.array([target[0], target[1], release_z + 0.05]), place_quat), approach="lift")
    robot.move_to(Pose(np.array([target[0], target[1], release_z]), place_quat), speed=0.5)
    if not robot.gripper_state().is_grasped:
        return "dropped on the way"
    robot.open_gripper()
    robot.move_to(Pose(np.array([target[0], target[1], release_z + 0.08]), place_quat), speed=0.6)
    if not inside_case(world, block, case):
        return f"ended at {np.round(world.object_position_m(block), 3).tolist()}"
    state = world.ground_truth_environment().state_of(block.entity)
    if state is None or state.kind is not StateKind.INSIDE_SOMETHING or state.target != case.entity:
        print(f"# note: {block.name} is inside {case.name} but the ground truth says {state}")
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="layouts per setting (seeds 0..N-1)")
    parser.add_argument("--settings", default="simple,complex", help="comma-separated setting names")
    args = parser.parse_args()

    wall_total = sim_total = cpu_total = 0.0
    attempts, successes = 0, 0
    failures: list[str] = []
    for setting in args.settings.split(","):
        for seed in range(args.seeds):
            layout = make_layout(setting, seed)
            world = World.from_layout(layout)
            robot = MujocoRobot(world)
            blocks = [o for o in layout.objects if o.kind in (ObjectKind.CUBE, ObjectKind.RECTANGLE)]
            cases = [o for o in layout.objects if o.kind is ObjectKind.CASE]
            for i, block in enumerate(blocks):
                case = cases[i % len(cases)]
                slot = -0.03 if (i // len(cases)) % 2 == 0 else 0.03
                attempts += 1
                sim0, wall0, cpu0 = world.data.time, time.perf_counter(), time.process_time()
                try:
                    reason = pick_place(robot, world, block, case, slot)
                except RobotError as exc:
                    reason = f"{exc.reason}: {exc}"
                    robot.open_gripper()
                    robot.home()
                wall_total += time.perf_counter() - wall0
                cpu_total += time.process_time() - cpu0
                sim_total += world.data.time - sim0
                if reason is None:
                    successes += 1
                else:
                    failures.append(f"{setting} seed {seed}: {block.name} -> {case.name}: {reason}")
            world.close()
    for line in failures:
        print(f"# failed: {line}")
    print(f"pick_place_s: {wall_total / max(attempts, 1):.3f} s")
    print(f"realtime_factor: {sim_total / max(wall_total, 1e-9):.1f} x")
    print(f"pick_place_success: {successes / max(attempts, 1):.3f}")
    # Per CPU second: what the wall-clock factor would be on an otherwise idle machine.
    print(f"# realtime_factor_cpu: {sim_total / max(cpu_total, 1e-9):.1f} x over {attempts} pick-and-places")


if __name__ == "__main__":
    main()
