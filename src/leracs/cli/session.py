"""Sub-commands of the chat session: ``chat`` (terminal), ``serve`` (web app) and ``demo``.

``leracs demo`` is the main job: a scripted conversation on the simulated complex
setting ("Sort the blocks in the cases by color", approve, execute) that prints the
conversation and the outcome and writes the images, the plan and the session database
under ``out/demo``. It exits 1 when the goal is not reached.

Also runnable as ``python -m leracs COMMAND``.
"""

from __future__ import annotations

import io
import os
import sys
from pathlib import Path

import typer

from leracs.cli.common import load_deployment, parse_seed, parse_setting
from leracs.errors import UsageError

DEMO_INSTRUCTION = "Sort the blocks in the cases by color"


def _service(
    out: Path,
    *,
    threaded: bool,
    robot: str | None = None,
    planner: str | None = None,
    interpreter: str | None = None,
    setting: str | None = None,
    seed: str | None = None,
    camera: str | None = None,
    robot_address: str | None = None,
    camera_mount: Path | None = None,
    realtime: bool | None = None,
    objects: Path | None = None,
) -> object:
    """The service of the deployment file (``leracs.toml``) with the given flags overriding it."""
    from leracs.session.service import ServiceConfig, SessionService

    if objects is not None and objects.suffix and not objects.is_file():
        raise UsageError(f"object catalogue not found: {objects} (a JSON/YAML file, or thesis, tabletop, fuse_rack)")
    deployment = load_deployment()
    name = deployment.robot if robot is None else robot
    rig = deployment.rig_config(
        name,
        setting=None if setting is None else parse_setting(setting),
        seed=None if seed is None else parse_seed(seed),
        camera=camera,
        address=robot_address or None,
        camera_mount=str(camera_mount) if camera_mount else None,
        realtime=realtime,
    )
    config = ServiceConfig(
        root=out,
        rig=rig,
        planner=deployment.planner if planner is None else planner,
        interpreter=deployment.interpreter if interpreter is None else interpreter,
        threaded=threaded,
        planner_options=deployment.planner_options(),
        objects=str(objects) if objects is not None else None,
    ).validate()
    return SessionService(config)


def chat(
    setting: str | None = typer.Option(None, help="simple, complex (default) or fuse_rack"),
    seed: str | None = typer.Option(None, help="layout seed (a non-negative integer; default 0)"),
    camera: str | None = typer.Option(None, help="wrist (default), top or front; the index for franky"),
    robot: str | None = typer.Option(
        None, help="registered robot (rig): mujoco (simulated, default) or franky (real arm)"
    ),
    robot_address: str | None = typer.Option(None, help="FCI address of the real arm (--robot franky)"),
    camera_mount: Path | None = typer.Option(None, help="camera_mount.json from leracs calibrate (--robot franky)"),
    realtime: bool | None = typer.Option(
        None, help="enforce real-time scheduling on a real-time kernel (--robot franky)"
    ),
    planner: str | None = typer.Option(None, help="registered planner: symbolic (default), openai, llamacpp"),
    interpreter: str | None = typer.Option(None, help="perception (offline, default) or ground_truth"),
    objects: Path | None = typer.Option(
        None, help="object catalogue (JSON/YAML, or thesis, tabletop, fuse_rack) for the perception interpreter"
    ),
    out: Path = typer.Option(Path("out"), help="folder of the session database, images and plans"),
    resume: str = typer.Option("", help="id of a stored session to continue"),
    json_plan: bool = typer.Option(False, "--json", help="print plans as the thesis's JSON"),
) -> None:
    """Chat with the robot in the terminal (thesis Fig. 17); input may be piped."""
    from leracs.session.service import SessionService
    from leracs.ui.terminal import TerminalChat

    service = _service(
        out,
        setting=setting,
        seed=seed,
        camera=camera,
        robot=robot,
        planner=planner,
        interpreter=interpreter,
        threaded=False,
        robot_address=robot_address,
        camera_mount=camera_mount,
        realtime=realtime,
        objects=objects,
    )
    assert isinstance(service, SessionService)
    try:
        session = service.session(resume) if resume else None
        result = TerminalChat(service, show_json=json_plan).run(session)
        typer.echo(f"session {result.session_id}: {result.turns} turns stored in {service.store.root / 'sessions.db'}")
    finally:
        service.close()


def serve(
    host: str = typer.Option("127.0.0.1", help="address to bind; not loopback needs a token"),
    port: int = typer.Option(8000, min=0, max=65535),
    token: str = typer.Option("", envvar="LERACS_TOKEN", help="token every request must carry (or LERACS_TOKEN)"),
    setting: str | None = typer.Option(None, help="simple, complex (default) or fuse_rack"),
    seed: str | None = typer.Option(None, help="layout seed (a non-negative integer; default 0)"),
    camera: str | None = typer.Option(None, help="wrist (default), top or front; the index for franky"),
    robot: str | None = typer.Option(
        None, help="registered robot (rig): mujoco (simulated, default) or franky (real arm)"
    ),
    robot_address: str | None = typer.Option(None, help="FCI address of the real arm (--robot franky)"),
    camera_mount: Path | None = typer.Option(None, help="camera_mount.json from leracs calibrate (--robot franky)"),
    realtime: bool | None = typer.Option(
        None, help="enforce real-time scheduling on a real-time kernel (--robot franky)"
    ),
    planner: str | None = typer.Option(None, help="default planner of new sessions (default symbolic)"),
    interpreter: str | None = typer.Option(None, help="perception (offline, default) or ground_truth"),
    objects: Path | None = typer.Option(
        None, help="object catalogue (JSON/YAML, or thesis, tabletop, fuse_rack) for the perception interpreter"
    ),
    out: Path = typer.Option(Path("out"), help="folder of the session database, images and plans"),
) -> None:
    """Serve the web app (FastAPI + WebSocket): open http://HOST:PORT/ in a browser."""
    import uvicorn

    from leracs.session.service import SessionService
    from leracs.ui.web.app import check_bind, create_app

    secret = token or None
    check_bind(host, secret)
    service = _service(
        out,
        setting=setting,
        seed=seed,
        camera=camera,
        robot=robot,
        planner=planner,
        interpreter=interpreter,
        threaded=True,
        robot_address=robot_address,
        camera_mount=camera_mount,
        realtime=realtime,
        objects=objects,
    )
    assert isinstance(service, SessionService)
    try:
        app = create_app(service, token=secret)
        shown = f"[{host}]" if ":" in host else host
        typer.echo(f"LERACS serving on http://{shown}:{port}/ ({service.rig.describe()}; sessions in {out})", err=True)
        uvicorn.run(app, host=host, port=port, log_level="warning", access_log=False)
    finally:
        service.close()


def demo(
    out: Path = typer.Option(Path("out/demo"), help="folder for everything the demo writes"),
    seed: str = typer.Option("0", help="layout seed of the complex setting"),
    planner: str | None = typer.Option(None, help="registered planner (default symbolic)"),
    interpreter: str | None = typer.Option(None, help="perception (offline, default) or ground_truth"),
    objects: Path | None = typer.Option(
        None, help="object catalogue (JSON/YAML, or thesis, tabletop, fuse_rack) for the perception interpreter"
    ),
) -> None:
    """The main job: a scripted conversation on the simulated complex setting, executed."""
    from leracs.session.service import SessionService
    from leracs.ui.terminal import TerminalChat

    service = _service(
        out,
        setting="complex",
        seed=seed,
        camera="wrist",
        robot="mujoco",
        planner=planner,
        interpreter=interpreter,
        threaded=False,
        objects=objects,
    )
    assert isinstance(service, SessionService)
    # Run detection on the first snapshot, approve it, instruct, approve the plan (it executes).
    script = io.StringIO(f"/detect\n\n{DEMO_INSTRUCTION}\n\n")
    try:
        result = TerminalChat(service, input_stream=script, output=sys.stdout, echo=True).run()
        folder = service.store.session_dir(result.session_id)
        plans = sorted(p.name for p in folder.glob("*.json"))
        typer.echo("")
        database = service.store.root / "sessions.db"
        typer.echo(f"session database: {database} (session {result.session_id}, {result.turns} turns)")
        typer.echo(f"images: {folder / 'images'}")
        typer.echo(f"plans: {', '.join(str(folder / p) for p in plans) or 'none approved'}")
        if not result.goal_reached:
            typer.echo("demo: the goal was not reached", err=True)
            raise typer.Exit(1)
        typer.echo("demo: goal reached")
    finally:
        service.close()


def register(app: typer.Typer) -> None:
    app.command()(chat)
    app.command()(serve)
    app.command()(demo)


def _main() -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    standalone = typer.Typer(name="leracs", add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True)
    register(standalone)
    from leracs.errors import LeracsError

    try:
        standalone(standalone_mode=True, prog_name="leracs")
    except LeracsError as exc:
        print(f"leracs: {exc}", file=sys.stderr)
        sys.exit(2 if isinstance(exc, UsageError) else 1)


if __name__ == "__main__":
    _main()
