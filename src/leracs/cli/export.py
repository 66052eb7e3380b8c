"""``leracs export SESSION --format mcap``: rebuild a stored execution's MCAP file for Foxglove."""

from __future__ import annotations

from pathlib import Path

import typer

from leracs.cli.common import parse_choice

FORMATS = ("mcap",)


def export(
    session: str = typer.Argument(..., help="id of a stored session (see GET /api/sessions or the chat's last line)"),
    format: str = typer.Option("mcap", "--format", help="mcap (for Foxglove)"),
    run: int | None = typer.Option(None, min=0, help="execution run of the session (default: the latest recorded)"),
    out: Path = typer.Option(Path("out"), help="folder of the session database"),
    output: Path | None = typer.Option(
        None, help="file to write (default: OUT/SESSION/recordings/RUN.mcap); it must not exist"
    ),
) -> None:
    """Rebuild an execution's MCAP (camera, joints, transforms, steps, chat, scene) from the store."""
    from leracs.errors import UsageError
    from leracs.session.mcap_journal import export_mcap
    from leracs.session.store import DB_NAME, Store, check_session_id

    parse_choice("format", format, FORMATS)
    check_session_id(session)
    if not (out / DB_NAME).is_file():
        raise UsageError(f"no session database {out / DB_NAME}; give the --out folder the sessions were stored in")
    store = Store(out)
    try:
        runs = store.recorded_runs(session) if store.has_session(session) else []
        chosen = run if run is not None else (runs[-1] if runs else 0)
        target = output or store.session_dir(session) / "recordings" / f"{chosen}.mcap"
        path = export_mcap(store, session, target, run)
    finally:
        store.close()
    typer.echo(f"mcap: {path}")


def register(app: typer.Typer) -> None:
    app.command()(export)
