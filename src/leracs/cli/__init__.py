"""The ``leracs`` command: one entry point, a sub-command per job.

Errors the user can fix print one line (``leracs: ...``) and exit with status 2 for bad
usage or 1 for a job that could not be done; no traceback reaches the terminal.
"""

from __future__ import annotations

import sys

import click
import typer

from leracs.errors import LeracsError, UsageError

app = typer.Typer(
    name="leracs",
    help="Instruct a robot arm in plain language: perceive, plan, check, execute.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _register() -> None:
    from leracs.cli import calibrate, experiment, perception, personas, plan, report, robot, session, world

    session.register(app)
    world.register(app)
    perception.register(app)
    plan.register(app)
    robot.register(app)
    calibrate.register(app)
    report.register(app)
    experiment.add_experiment("personas", personas.personas)
    experiment.register(app)


_register()


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        status = app(args=argv, standalone_mode=False, prog_name="leracs")
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except click.exceptions.UsageError as exc:
        print(f"leracs: {exc.format_message()}", file=sys.stderr)
        return 2
    except click.exceptions.Abort:
        print("leracs: aborted", file=sys.stderr)
        return 130
    except UsageError as exc:
        print(f"leracs: {exc}", file=sys.stderr)
        return 2
    except LeracsError as exc:
        print(f"leracs: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("leracs: interrupted", file=sys.stderr)
        return 130
    return status if isinstance(status, int) else 0


def run() -> None:
    sys.exit(main())
