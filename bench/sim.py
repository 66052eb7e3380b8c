"""Benchmark of the simulated world: render times and physics speed.

Run as ``.venv/bin/python bench/sim.py``. For the complex setting (seed 0) it prints:

    rgb_ms: V ms            median of 30 RGB renders, top camera, 640x480
    depth_ms: V ms          the same for depth
    realtime_factor: V x    simulated seconds per wall second, arm holding its pose,
                            no rendering
    stream_fps: V           frames per second the live view's MJPEG stream delivers over
                            HTTP (front camera, 640x480, asking for 30), rig idle
    stream_fps_executing: V the same while the arm executes (frames from the recorder)
    recording_overhead: V x wall time of executing the demo plan ("Sort the blocks in the
                            cases by color", 13 steps) with the recording (front camera,
                            480x360, 10 fps of simulated time, MP4) over the time without
    mcap_overhead: V x      wall time of executing the demo plan with the recording and its
                            MCAP file (joint states at the control rate, the recorder's frames
                            as JPEG, transforms, steps, scene) over the recording without MCAP
    load_average: V         the machine's 1-minute load average when the figures were taken

Targets on 2 CPU cores: RGB <= 40 ms, physics >= 20x real time, stream >= 10 fps,
recording overhead <= 2, MCAP overhead <= 1.2 (median of ``--mcap-repeats`` pairs, default
5). ``--only mcap_overhead`` (or any of the names above, comma-separated) takes only those
figures.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal

from leracs.scene import make_layout
from leracs.sim import World
from leracs.ui.progress import progress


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


DEMO_INSTRUCTION = "Sort the blocks in the cases by color"


def demo_steps(setting: str, seed: int) -> list[str]:
    """The offline planner's plan for the demo instruction on the true environment."""
    from leracs.planning.registry import PLANNERS
    from leracs.robot.markers import GroundTruthMarkers

    with World.from_layout(make_layout(setting, seed)) as world:
        plan = PLANNERS.create("symbolic").plan(
            DEMO_INSTRUCTION, world.ground_truth_environment(), GroundTruthMarkers(world).markers()
        )
    return list(plan.task_cohesion.task_sequence)


def execute_s(
    setting: str, seed: int, steps: list[str], record_to: Path | None, mcap: bool = False
) -> tuple[float, int]:
    """Wall time (s) of executing *steps* on a fresh simulated rig, recording to *record_to*
    (the recording's frames, and with *mcap* its MCAP file, are written before the clock
    stops); and the frames recorded."""
    from leracs.robot import ExecutionContext, Executor
    from leracs.robot.markers import GroundTruthMarkers
    from leracs.session.recording import RecordingConfig, start_recording
    from leracs.session.rig import SimRigConfig
    from leracs.session.sim_rig import SimRig

    rig = SimRig.create(SimRigConfig(setting=setting, seed=seed, markers="ground_truth"))
    os.environ["LERACS_MCAP"] = "1" if mcap else "0"
    try:
        rig.world.render("wrist", "rgb", 640, 480)  # the renderer's start-up is not execution time
        started = time.perf_counter()
        recording = start_recording(rig, record_to, RecordingConfig()) if record_to else None
        context = ExecutionContext(rig.robot, GroundTruthMarkers(rig.world))
        result = Executor(context).run(steps, recording.step if recording else None)
        frames = 0
        if recording is not None:
            done = recording.stop()
            frames = 0 if done is None else done.frames
            if mcap and recording.close() is None:
                raise SystemExit("no MCAP file was written")
        elapsed = time.perf_counter() - started
        if not result.ok:
            raise SystemExit(f"the demo plan failed: {result.failure}")
        return elapsed, frames
    finally:
        rig.close()


def recording_overhead(setting: str, seed: int, repeats: int) -> tuple[float, int]:
    """Median over *repeats* of (time with recording) / (time without), runs interleaved."""
    steps = demo_steps(setting, seed)
    ratios, frames = [], 0
    with tempfile.TemporaryDirectory() as folder, progress(2 * repeats, "recording overhead") as bar:
        for i in range(repeats):
            plain, _ = execute_s(setting, seed, steps, None)
            bar.advance()
            recorded, frames = execute_s(setting, seed, steps, Path(folder) / f"{i}.mp4")
            bar.advance()
            ratios.append(recorded / plain)
    return statistics.median(ratios), frames


def mcap_overhead(setting: str, seed: int, repeats: int) -> float:
    """Median over *repeats* of (time recording with MCAP) / (time recording without), in one
    process, interleaved."""
    steps = demo_steps(setting, seed)
    ratios = []
    with tempfile.TemporaryDirectory() as folder, progress(2 * repeats, "MCAP overhead") as bar:
        for i in range(repeats):
            # Off-on, then on-off: a machine getting busier or quieter favours neither.
            order = (False, True) if i % 2 == 0 else (True, False)
            times: dict[bool, float] = {}
            for mcap in order:
                times[mcap], _ = execute_s(setting, seed, steps, Path(folder) / f"{i}-{int(mcap)}.mp4", mcap=mcap)
                bar.advance()
            ratios.append(times[True] / times[False])
    return statistics.median(ratios)


@contextmanager
def serving(setting: str) -> Iterator[tuple[str, Any]]:
    """The web app on a free loopback port (uvicorn in a thread); yields its URL and service."""
    import socket

    import uvicorn

    from leracs.session.rig import SimRigConfig
    from leracs.session.service import ServiceConfig, SessionService
    from leracs.ui.web.app import create_app

    with tempfile.TemporaryDirectory() as root, socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = int(probe.getsockname()[1])
        probe.close()
        config = ServiceConfig(root=Path(root), rig=SimRigConfig(setting=setting), interpreter="ground_truth")
        service = SessionService(config)
        server = uvicorn.Server(uvicorn.Config(create_app(service), host="127.0.0.1", port=port, log_level="warning"))
        thread = threading.Thread(target=server.run, daemon=True)
        thread.start()
        while not server.started:
            time.sleep(0.02)
        try:
            yield f"http://127.0.0.1:{port}", service
        finally:
            server.should_exit = True
            thread.join(timeout=10)
            service.close()


def stream_fps(url: str, frames: int, during: Callable[[], None] | None = None) -> float:
    """Frames per second of the MJPEG stream (front camera, asking for 30 fps) over *frames* frames."""
    import httpx

    count, first = 0, 0.0
    with httpx.stream(
        "GET", f"{url}/api/camera/stream.mjpg", params={"camera": "front", "fps": 30, "frames": frames}, timeout=60
    ) as response:
        for chunk in response.iter_bytes():
            count += chunk.count(b"Content-Type: image/jpeg")
            if count and not first:
                first = time.perf_counter()
                if during is not None:
                    during()
    return (count - 1) / max(1e-9, time.perf_counter() - first)


def streams(setting: str, frames: int) -> tuple[float, float]:
    """stream_fps with the rig idle, and while the demo plan executes."""
    with serving(setting) as (url, service):
        idle = stream_fps(url, frames)
        session = service.create_session()
        session.snapshot()
        session.approve()
        session.instruction(DEMO_INSTRUCTION)
        session.approve()
        executing = stream_fps(url, frames, lambda: service.start_execution(session.id))
        deadline = time.monotonic() + 600
        while service.host.busy and time.monotonic() < deadline:
            time.sleep(0.1)
    return idle, executing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", default="complex")
    parser.add_argument("--camera", default="top")
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--physics-s", type=float, default=20.0, help="simulated seconds to step")
    parser.add_argument("--stream-frames", type=int, default=60, help="frames read from the live stream")
    parser.add_argument("--overhead-repeats", type=int, default=3, help="executions with and without recording")
    parser.add_argument(
        "--mcap-repeats", type=int, default=5, help="pairs of executions with and without MCAP (median)"
    )
    parser.add_argument("--only", default="", help="comma-separated figures to take (default: all)")
    args = parser.parse_args()
    only = {name.strip() for name in args.only.split(",") if name.strip()}

    def wanted(*names: str) -> bool:
        return not only or bool(only & set(names))

    if wanted("rgb_ms", "depth_ms", "realtime_factor"):
        with World.from_layout(make_layout(args.setting, 0)) as world:
            rgb = render_ms(world, "rgb", args.camera, args.repeats, 640, 480)
            depth = render_ms(world, "depth", args.camera, args.repeats, 640, 480)
            factor = realtime_factor(world, args.physics_s)
        print(f"rgb_ms: {rgb:.1f} ms")
        print(f"depth_ms: {depth:.1f} ms")
        print(f"realtime_factor: {factor:.1f} x")
    if wanted("stream_fps", "stream_fps_executing"):
        idle, executing = streams(args.setting, args.stream_frames)
        print(f"stream_fps: {idle:.1f}")
        print(f"stream_fps_executing: {executing:.1f}")
    if wanted("recording_overhead", "recording_frames"):
        overhead, frames = recording_overhead(args.setting, 0, args.overhead_repeats)
        print(f"recording_overhead: {overhead:.2f} x")
        print(f"recording_frames: {frames}")
    if wanted("mcap_overhead"):
        print(f"mcap_overhead: {mcap_overhead(args.setting, 0, args.mcap_repeats):.2f} x")
    print(f"load_average: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
