"""Robot execution figures: pick-and-place and push through the primitives on the simulated arm.

Run as ``.venv/bin/python bench/robot.py [--layouts N] [--pushes N]``. Prints ``pick_place_s``,
``push_s`` (wall seconds per primitive sequence), ``realtime_factor`` (simulated seconds per
wall second), ``pick_place_success`` (fraction over N random layouts of both settings), and
per push direction ``push_error_mm_<direction>`` (median and largest distance in the table
plane from where one 5 cm push means to put the red cube, ground truth) and
``push_turn_deg_<direction>`` (median and largest turn of the cube about z).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from leracs.robot import ExecutionContext, Executor
from leracs.robot.markers import GroundTruthMarkers
from leracs.robot.mujoco_robot import MujocoRobot
from leracs.robot.primitives import DIRECTION_VECTORS
from leracs.scene.entities import StateKind
from leracs.scene.settings import make_layout
from leracs.sim import World

HEAD = ["all_update()", "init_constraints()"]


def run(setting: str, seed: int, steps: list[str]) -> tuple[World, bool, float, float]:
    world = World.from_layout(make_layout(setting, seed))
    context = ExecutionContext(robot=MujocoRobot(world), source=GroundTruthMarkers(world))
    sim0, wall0 = world.time_s, time.perf_counter()
    result = Executor(context).run([*HEAD, *steps])
    return world, result.ok, time.perf_counter() - wall0, world.time_s - sim0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--layouts", type=int, default=20, help="random layouts per setting")
    parser.add_argument("--pushes", type=int, default=20, help="single pushes of the red cube (simple layouts)")
    args = parser.parse_args()
    pick_walls, push_walls, sims, walls, successes, trials = [], [], 0.0, 0.0, 0, 0
    for setting, blocks in (("simple", ["3", "4"]), ("complex", ["3", "4", "5", "0"])):
        for i in range(args.layouts):
            block, case = blocks[i % len(blocks)], ("2", "1")[(i // len(blocks)) % 2]
            steps = [
                f'move_to_marker("{block}")',
                'grasp("open")',
                f'pick("{block}")',
                f'move_to_marker("{case}")',
                f'place("{case}")',
            ]
            world, ok, wall, sim = run(setting, 1000 + i, steps)
            env = world.ground_truth_environment()
            state = env.state_of(env.by_marker(block))  # type: ignore[arg-type]
            ok = ok and state is not None and state.kind is StateKind.INSIDE_SOMETHING
            world.close()
            successes += ok
            trials += 1
            pick_walls.append(wall)
            sims, walls = sims + sim, walls + wall
    errors: dict[str, list[float]] = {d: [] for d in DIRECTION_VECTORS}
    turns: dict[str, list[float]] = {d: [] for d in DIRECTION_VECTORS}
    for i in range(max(4, args.pushes)):
        direction = tuple(DIRECTION_VECTORS)[i % 4]
        cube = make_layout("simple", 2000 + i).by_marker(3)
        before = World.from_layout(make_layout("simple", 2000 + i))
        start, q0 = before.object_pose(cube)
        before.close()
        world, ok, wall, sim = run(
            "simple", 2000 + i, ['move_to_marker("3")', 'grasp("open")', f'push("3", "{direction}")']
        )
        end, q1 = world.object_pose(cube)
        world.close()
        wanted = start[:2] + 0.05 * DIRECTION_VECTORS[direction]
        errors[direction].append(1000.0 * float(np.linalg.norm(end[:2] - wanted)))
        turns[direction].append(abs(math.degrees(_yaw(q1) - _yaw(q0) + math.pi) % 360.0 - 180.0))
        push_walls.append(wall)
        sims, walls = sims + sim, walls + wall
    print(f"pick_place_s: {statistics.median(pick_walls):.2f} s")
    print(f"push_s: {statistics.median(push_walls):.2f} s")
    print(f"realtime_factor: {sims / walls:.1f} x")
    print(f"pick_place_success: {successes / trials:.3f}  (over {trials} layouts)")
    for direction in DIRECTION_VECTORS:
        e, t = errors[direction], turns[direction]
        print(f"push_error_mm_{direction}: {statistics.median(e):.1f} (max {max(e):.1f}, {len(e)} pushes)")
        print(f"push_turn_deg_{direction}: {statistics.median(t):.1f} (max {max(t):.1f})")


def _yaw(quat_wxyz: np.ndarray) -> float:
    w, x, y, z = (float(v) for v in quat_wxyz)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


if __name__ == "__main__":
    main()
