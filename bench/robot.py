"""Robot execution figures: pick-and-place and push through the primitives on the simulated arm.

Run as ``.venv/bin/python bench/robot.py [--layouts N]``. Prints ``pick_place_s``,
``push_s`` (wall seconds per primitive sequence), ``realtime_factor`` (simulated seconds per
wall second) and ``pick_place_success`` (fraction over N random layouts of both settings).
"""

from __future__ import annotations

import argparse
import statistics
import time

from leracs.robot import ExecutionContext, Executor
from leracs.robot.markers import GroundTruthMarkers
from leracs.robot.mujoco_robot import MujocoRobot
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
    for i in range(max(4, args.layouts // 4)):
        direction = ("forward", "backward", "left", "right")[i % 4]
        world, ok, wall, sim = run(
            "simple", 2000 + i, ['move_to_marker("3")', 'grasp("open")', f'push("3", "{direction}")']
        )
        world.close()
        push_walls.append(wall)
        sims, walls = sims + sim, walls + wall
    print(f"pick_place_s: {statistics.median(pick_walls):.2f} s")
    print(f"push_s: {statistics.median(push_walls):.2f} s")
    print(f"realtime_factor: {sims / walls:.1f} x")
    print(f"pick_place_success: {successes / trials:.3f}  (over {trials} layouts)")


if __name__ == "__main__":
    main()
