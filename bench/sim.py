"""Benchmark of the simulated world: render times and physics speed.

Run as ``.venv/bin/python bench/sim.py``. For the complex setting (seed 0) it prints:

    rgb_ms: V ms            median of 30 RGB renders, top camera, 640x480
    depth_ms: V ms          the same for depth
    realtime_factor: V x    simulated seconds per wall second, arm holding its pose,
                            no rendering

Targets on 2 CPU cores: RGB <= 40 ms, physics >= 20x real time.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Literal

from leracs.scene import make_layout
from leracs.sim import World


def render_ms(world: World, kind: Literal["rgb", "depth"], camera: str, repeats: int, width: int, height: int) -> float:
    """Median wall time of one render (ms), after a warm-up."""
    for _ in range(3):
        world.render(camera, kind, width, height)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        world.render(camera, kind, width, height)
        times.append(time.perf_counter() - start)
    return 1000.0 * statistics.median(times)


def realtime_factor(world: World, simulated_s: float) -> float:
    """Simulated seconds per wall second with the arm holding the home pose."""
    world.reset()
    steps = round(simulated_s / world.model.opt.timestep)
    start = time.perf_counter()
    world.step(steps)
    return world.time_s / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", default="complex")
    parser.add_argument("--camera", default="top")
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--physics-s", type=float, default=20.0, help="simulated seconds to step")
    args = parser.parse_args()
    with World.from_layout(make_layout(args.setting, 0)) as world:
        rgb = render_ms(world, "rgb", args.camera, args.repeats, 640, 480)
        depth = render_ms(world, "depth", args.camera, args.repeats, 640, 480)
        factor = realtime_factor(world, args.physics_s)
    print(f"rgb_ms: {rgb:.1f} ms")
    print(f"depth_ms: {depth:.1f} ms")
    print(f"realtime_factor: {factor:.1f} x")


if __name__ == "__main__":
    main()
