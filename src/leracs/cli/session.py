"""Sub-commands of the chat session: ``chat`` (terminal), ``serve`` (web app) and ``demo``.

``leracs demo`` is the main job: a scripted conversation on the simulated complex
setting ("Sort the blocks in the cases by color", approve, execute) that prints the
conversation and the outcome and writes the images, the plan, the session database and
the execution's recording (MP4, and MCAP for Foxglove: ``mcap: PATH``) under ``out/demo``.
It exits 1 when the goal is not reached. ``serve --foxglove`` and ``chat --foxglove`` also
stream to Foxglove live on a loopback WebSocket (:mod:`leracs.session.foxglove_live`).

Also runnable as ``python -m leracs COMMAND``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from leracs.cli.service_options import ServiceOptions, make_service, service_options
from leracs.errors import UsageError

if TYPE_CHECKING:
    from leracs.session.service import SessionService

DEMO_INSTRUCTION = "Sort the blocks in the cases by color"
DEFAULT_FOXGLOVE_PORT = 8765
FOXGLOVE_HELP = "stream the arm, camera, plan and chat live to Foxglove (WebSocket on 127.0.0.1)"


@service_options()
def chat(
    out: Path = typer.Option(Path("out"), help="folder of the session database, images and plans"),
    resume: str = typer.Option("", help="id of a stored session to continue"),
    json_plan: bool = typer.Option(False, "--json", help="print plans as the thesis's JSON"),
    foxglove: bool = typer.Option(False, "--foxglove", help=FOXGLOVE_HELP),
    foxglove_port: int = typer.Option(DEFAULT_FOXGLOVE_PORT, min=0, max=65535, help="port of --foxglove (0: any)"),
    *,
    options: ServiceOptions,
) -> None:
    """Chat with the robot in the terminal (thesis Fig. 17); input may be piped."""
    from leracs.ui.terminal import TerminalChat

    service = make_service(out, options, threaded=False)
    try:
        # The terminal's rig runs on this thread: the live server streams executions only.
        with _foxglove(service, foxglove, foxglove_port, idle_hz=0.0):
            session = service.session(resume) if resume else None
            result = TerminalChat(service, show_json=json_plan).run(session)
        typer.echo(f"session {result.session_id}: {result.turns} turns stored in {service.store.root / 'sessions.db'}")
    finally:
        service.close()


@service_options()
def serve(
    host: str = typer.Option("127.0.0.1", help="address to bind; not loopback needs a token"),
    port: int = typer.Option(8000, min=0, max=65535),
    token: str = typer.Option("", envvar="LERACS_TOKEN", help="token every request must carry (or LERACS_TOKEN)"),
    out: Path = typer.Option(Path("out"), help="folder of the session database, images and plans"),
    foxglove: bool = typer.Option(False, "--foxglove", help=FOXGLOVE_HELP),
    foxglove_port: int = typer.Option(DEFAULT_FOXGLOVE_PORT, min=0, max=65535, help="port of --foxglove (0: any)"),
    *,
    options: ServiceOptions,
) -> None:
    """Serve the web app (FastAPI + WebSocket): open http://HOST:PORT/ in a browser."""
    import uvicorn

    from leracs.ui.web.app import check_bind, create_app

    secret = token or None
    check_bind(host, secret)
    service = make_service(out, options, threaded=True)
    try:
        app = create_app(service, token=secret)
        shown = f"[{host}]" if ":" in host else host
        typer.echo(f"LERACS serving on http://{shown}:{port}/ ({service.rig.describe()}; sessions in {out})", err=True)
        with _foxglove(service, foxglove, foxglove_port, idle_hz=2.0):
            uvicorn.run(app, host=host, port=port, log_level="warning", access_log=False)
    finally:
        service.close()


@service_options("planner", "interpreter", "objects")
def demo(
    out: Path = typer.Option(Path("out/demo"), help="folder for everything the demo writes"),
    seed: str = typer.Option("0", help="layout seed of the complex setting"),
    *,
    options: ServiceOptions,
) -> None:
    """The main job: a scripted conversation on the simulated complex setting, executed."""
    from leracs.ui.terminal import TerminalChat

    simulated = dataclasses.replace(options, setting="complex", seed=seed, camera="wrist", robot="mujoco")
    service = make_service(out, simulated, threaded=False)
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
        for mcap in sorted((folder / "recordings").glob("*.mcap"), key=lambda p: int(p.stem)):
            typer.echo(f"mcap: {mcap}")
        if not result.goal_reached:
            typer.echo("demo: the goal was not reached", err=True)
            raise typer.Exit(1)
        typer.echo("demo: goal reached")
    finally:
        service.close()


@contextlib.contextmanager
def _foxglove(service: SessionService, enabled: bool, port: int, *, idle_hz: float) -> Iterator[None]:
    """The Foxglove WebSocket server on loopback *port* while the block runs, when *enabled*."""
    if not enabled:
        yield
        return
    from leracs.session.foxglove_live import FoxgloveLive

    live = FoxgloveLive(service, port, idle_hz=idle_hz)
    typer.echo(f"Foxglove live on {live.url} (open it in Foxglove: Open connection, Foxglove WebSocket)", err=True)
    try:
        yield
    finally:
        live.close()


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
