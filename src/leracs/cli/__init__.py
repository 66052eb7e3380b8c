"""The ``leracs`` command: one entry point, a sub-command per job.

Errors the user can fix print one line (``leracs: ...``) and exit with status 2 for bad
usage or 1 for a job that could not be done; no traceback reaches the terminal.

Typer 0.29 and newer vendor click as ``typer._click`` while older ones use ``click``
itself, so the exception classes are looked up on the Typer that is installed
(:func:`_click_exceptions`) rather than imported from ``click``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import ModuleType

import typer

from leracs import logs
from leracs.cli.common import command_group
from leracs.errors import LeracsError, UsageError

app = command_group("leracs", "Instruct a robot arm in plain language: perceive, plan, check, execute.")


@app.callback()
def _options(
    verbose: int = typer.Option(
        0,
        "--verbose",
        "-v",
        count=True,
        help="log connects, timings, retries and choices to stderr (-vv: debug; or LERACS_LOG=debug)",
    ),
    config: Path | None = typer.Option(
        None, "--config", help="deployment file (robot, camera, planner, model); default $LERACS_CONFIG, ./leracs.toml"
    ),
) -> None:
    """Instruct a robot arm in plain language: perceive, plan, check, execute.

    LERACS_LOG=debug|info|warning|error sets the log level as well."""
    from leracs.cli.common import set_config_file

    logs.configure(verbose)
    set_config_file(config)


def _register() -> None:
    from leracs.cli import calibrate, experiment, export, perception, personas, plan, report, robot, session, world

    session.register(app)
    world.register(app)
    perception.register(app)
    plan.register(app)
    robot.register(app)
    calibrate.register(app)
    report.register(app)
    export.register(app)
    experiment.add_experiment("personas", personas.personas)
    experiment.register(app)


_register()


def _click_exceptions() -> ModuleType:
    """The ``exceptions`` module of the click that the installed Typer parses with."""
    usage = next(cls for cls in typer.BadParameter.__mro__ if cls.__name__ == "UsageError")
    return sys.modules[usage.__module__]


_CLICK = _click_exceptions()


def _classes(*names: str) -> tuple[type[BaseException], ...]:
    """Those of ``typer.<name>`` and ``<click>.exceptions.<name>`` that this install has."""
    found = [getattr(module, name, None) for name in names for module in (typer, _CLICK)]
    return tuple(dict.fromkeys(cls for cls in found if isinstance(cls, type) and issubclass(cls, BaseException)))


_EXIT = _classes("Exit")
_ABORT = _classes("Abort")
_NO_ARGS_IS_HELP = _classes("NoArgsIsHelpError")


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _usage_message(exc: BaseException) -> str:
    """``leracs plan: No such option: --bogus (see 'leracs plan --help')``."""
    message = _one_line(exc.format_message()) if hasattr(exc, "format_message") else _one_line(str(exc))
    ctx = getattr(exc, "ctx", None)
    path = getattr(ctx, "command_path", "") or "leracs"
    return f"{path}: {message} (see '{path} --help')"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        status = app(args=argv, standalone_mode=False, prog_name="leracs")
    except _EXIT as exc:
        return int(getattr(exc, "exit_code", 0))
    except _NO_ARGS_IS_HELP as exc:
        # A group called without a sub-command: its help is the answer (click's own exit 2).
        print(str(getattr(exc, "message", exc)), file=sys.stderr)
        return 2
    except _CLICK.UsageError as exc:
        print(_usage_message(exc), file=sys.stderr)
        return 2
    except _CLICK.ClickException as exc:
        print(f"leracs: error: {_one_line(exc.format_message())}", file=sys.stderr)
        return int(getattr(exc, "exit_code", 1))
    except _ABORT:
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
