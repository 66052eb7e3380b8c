"""``leracs execute``: run a saved plan (the thesis's output dict) on a robot."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from leracs.cli.common import parse_seed, parse_setting
from leracs.errors import LeracsError, UsageError


def read_task_sequence(path: Path) -> list[str]:
    """The task_sequence of a plan file: a full TaskPlan dict, or just its task_cohesion."""
    from leracs.scene import jsonish

    try:
        text = path.read_text()
    except OSError as exc:
        raise UsageError(f"cannot read plan {path}: {exc.strerror}") from None
    data: Any = jsonish.loads(text)
    cohesion = data.get("task_cohesion", data) if isinstance(data, dict) else None
    steps = cohesion.get("task_sequence") if isinstance(cohesion, dict) else None
    if not isinstance(steps, list) or not all(isinstance(s, str) for s in steps):
        raise UsageError(f"{path} holds no task_cohesion.task_sequence list of steps")
    return steps


def execute(
    plan: Path = typer.Argument(..., help="plan JSON (the thesis's output dict)"),
    robot: str = typer.Option("mujoco", help="mujoco (simulated, default) or franky (real arm)"),
    robot_address: str = typer.Option("", help="FCI address of the real arm (franky)"),
    markers: Path | None = typer.Option(None, help='marker map {"3": [x, y, z], ...} in metres, base frame'),
    setting: str = typer.Option("complex", help="simulated setting (mujoco)"),
    seed: str = typer.Option("0", help="simulated layout seed (mujoco)"),
    realtime: bool = typer.Option(False, help="enforce real-time scheduling (real-time kernels only)"),
    camera_mount: Path | None = typer.Option(None, help="camera_mount.json written by leracs calibrate (franky)"),
    out: Path = typer.Option(Path("out"), help="folder for the recording: OUT/PLAN-NAME/recordings/N.mp4 and .mcap"),
) -> None:
    """Run a saved plan step by step; exit 0 when every step succeeded, 1 otherwise.

    The simulated run is recorded under OUT (never beside the plan), numbered from 0."""
    from leracs.robot import REGISTRY, ExecutionContext, Executor, StepStatus
    from leracs.robot.backends import ROBOTS
    from leracs.robot.dryrun import dry_run
    from leracs.robot.markers import GroundTruthMarkers, MarkerSource, StaticMarkers
    from leracs.session.recording import record_world

    ROBOTS.check(robot)
    steps = read_task_sequence(plan)
    try:
        calls = REGISTRY.parse_all(steps)
    except LeracsError as exc:
        typer.echo(f"plan refused: {exc}", err=True)
        raise typer.Exit(1) from None

    world = None
    source: MarkerSource
    if robot == "mujoco" and markers is None:
        from leracs.scene.settings import make_layout
        from leracs.sim import World

        world = World.from_layout(make_layout(parse_setting(setting), parse_seed(seed)))
        source = GroundTruthMarkers(world)
        check = dry_run(calls, world.ground_truth_environment(), REGISTRY)
        if not check.ok:
            for issue in check.issues:
                typer.echo(f"plan refused: {issue}", err=True)
            raise typer.Exit(1)
        typer.echo(f"simulated {setting} setting, seed {seed}; markers from the simulator's ground truth")
    elif markers is not None:
        source = StaticMarkers.from_json(markers)
    else:
        raise UsageError("--robot franky needs --markers MARKERS.json (or use the simulated robot)")

    offered = {"world": world, "address": robot_address or None, "realtime": realtime, "camera_mount": camera_mount}
    arm = ROBOTS.create(ROBOTS.config_from(robot, offered))
    context = ExecutionContext(robot=arm, source=source)
    _preflight(context, calls)
    recording = record_world(world, arm, next_recording(out, plan)) if world is not None else None

    def show(event: Any) -> None:
        if recording is not None:
            recording.step(event)
        if event.status is StepStatus.RUNNING:
            return
        mark = {"done": "ok", "failed": "FAILED", "cancelled": "cancelled"}[event.status.value]
        line = f"[{event.index + 1}/{event.total}] {event.call}: {mark} ({event.duration_s:.1f} s)"
        typer.echo(line + (f" - {event.message}" if event.message else ""))

    result = Executor(context).run(calls, on_event=show)
    recorded = recording.stop() if recording is not None else None
    if recorded is not None:
        typer.echo(f"recording: {recorded.path} ({recorded.frames} frames)")
    mcap = recording.close() if recording is not None else None
    if mcap is not None:
        typer.echo(f"mcap: {mcap}")
    if world is not None:
        typer.echo(world.ground_truth_environment().dumps())
        world.close()
    typer.echo(f"{result.completed} of {result.total} steps done")
    raise typer.Exit(0 if result.ok else 1)


def next_recording(out: Path, plan: Path) -> Path:
    """``OUT/<plan name>/recordings/<n>.mp4`` with the first n that has neither an MP4 nor an MCAP."""
    folder = out / (plan.stem or "plan") / "recordings"
    n = 0
    while (folder / f"{n}.mp4").exists() or (folder / f"{n}.mcap").exists():
        n += 1
    return folder / f"{n}.mp4"


def _preflight(context: Any, calls: list[Any]) -> None:
    """Refuse, before anything moves, a plan whose markers are unknown or outside the workspace."""
    known = context.source.markers()
    workspace = context.config.workspace
    for index, call in enumerate(calls, start=1):
        for arg, spec in zip(call.args, _arg_types(call.name), strict=False):
            if spec != "marker_id":
                continue
            if arg not in known:
                ids = ", ".join(sorted(known, key=int)) or "none"
                typer.echo(
                    f'plan refused: step {index} {call}: unknown marker "{arg}"; markers: {ids}',
                    err=True,
                )
                raise typer.Exit(1)
            if not workspace.contains(known[arg].position_m):
                p = known[arg].position_m
                typer.echo(
                    f"plan refused: step {index} {call}: marker {arg} at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m "
                    "is outside the workspace",
                    err=True,
                )
                raise typer.Exit(1)


def _arg_types(name: str) -> list[str]:
    from leracs.robot import REGISTRY

    return [a.type.value for a in REGISTRY.get(name).args]


def register(app: typer.Typer) -> None:
    app.command()(execute)
