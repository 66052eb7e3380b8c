"""``leracs experiment ...``: the thesis's experiments, run by themselves in simulation.

``leracs experiment validation`` is the system-validation experiment (thesis Sec. 2.2):
settings x scenarios x trials, one CSV row per trial in ``OUT/results.csv`` (resumable),
the images, plans and events per trial under ``OUT/trials/``, the metrics table and the
wall time at the end.

Other experiments join the same group with :func:`add_experiment` (the persona
experiment as ``experiment personas``)::

    from leracs.cli.experiment import add_experiment
    add_experiment("personas", personas)
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import typer

from leracs.cli.common import command_group, parse_choice, parse_int_list, parse_seed, parse_settings
from leracs.errors import UsageError
from leracs.planning.registry import planner_names

if TYPE_CHECKING:
    from leracs.experiments.validation.spec import UserKind

#: The ``experiment`` command group.
experiment_app = command_group("experiment", "Run the thesis's experiments in simulation.")


def add_experiment(name: str, command: Callable[..., Any]) -> None:
    """Add *command* (a Typer command function) as ``leracs experiment NAME``."""
    experiment_app.command(name)(command)


def _objects(objects: str) -> str | None:
    """``--objects`` as the trials take it (a file as an absolute path; None: the setting's own)."""
    value = objects.strip()
    return str(Path(value).resolve()) if value and Path(value).is_file() else value or None


def validation(
    settings: str = typer.Option("simple,complex", help="settings, comma-separated"),
    trials: int = typer.Option(
        0, min=0, help="trials per scenario (per instruction with --instructions); 0: 5, or 1 with --instructions"
    ),
    planner: str = typer.Option("symbolic", help="registered planner: " + ", ".join(planner_names())),
    seed: str = typer.Option("", help="run seed; each trial's layout seed derives from it (default: drawn fresh)"),
    out: Path = typer.Option(Path("out/validation"), help="output folder (results.csv, trials/); a rerun resumes"),
    scenarios: str = typer.Option("", help="scenario ids, e.g. 1,2 or 1-5 (default: all)"),
    instructions: Path | None = typer.Option(
        None, help="TSV with setting, scenario, instruction[, persona]: run these against the scenarios' goals"
    ),
    workers: int = typer.Option(0, min=0, help="trials at a time; 0: one per CPU"),
    executor: str = typer.Option("local", help="local (processes on this machine) or ray"),
    ray_address: str = typer.Option("", help="Ray cluster address (auto, HOST:PORT); default: a local instance"),
    interpreter: str = typer.Option("perception", help="environment interpreter: perception (offline) or ground_truth"),
    view: str = typer.Option(
        "wrist", help="viewpoint: wrist (the wrist camera at the low camera state), fused (wrist + top) or top"
    ),
    conditions: str = typer.Option(
        "clean",
        help="conditions, comma-separated, each run over the whole trial set: clean, sensor, lighting, "
        "calibration, physics, clutter, disturbance; a+b combines two in one world",
    ),
    recovery: bool = typer.Option(
        True, "--recovery/--no-recovery", help="recover from a disturbed execution (at most 2 times)"
    ),
    markers: str = typer.Option("perception", help="where all_update() reads markers: perception or ground_truth"),
    objects: str = typer.Option(
        "", help="object catalogue: a JSON/YAML file or thesis, tabletop, fuse_rack (default: the setting's own)"
    ),
    rounds: int = typer.Option(4, min=0, max=8, help="feedback rounds per review (thesis: 4)"),
    files: bool = typer.Option(True, "--files/--no-files", help="write images, plans and events per trial"),
    user: str = typer.Option(
        "human",
        help="simulated user: human (short answers and edits, the whole goal only after two) "
        "or restating (the whole goal each time)",
    ),
) -> None:
    """The system-validation experiment: settings x scenarios x trials, scored like the thesis."""
    from leracs.experiments.conditions import parse_conditions
    from leracs.experiments.executors import EXECUTOR_NAMES, default_workers, make_executor
    from leracs.experiments.validation import (
        MARKER_SOURCES,
        USER_KINDS,
        VIEWS,
        Progress,
        ValidationConfig,
        conditions_table,
        metrics_table,
        resolve_seed,
        run_validation,
    )
    from leracs.ui.progress import open_bar

    parse_choice("executor", executor, EXECUTOR_NAMES)
    parse_choice("view", view, VIEWS)
    parse_choice("marker source", markers, MARKER_SOURCES)
    user_kind = cast("UserKind", parse_choice("simulated user", user, USER_KINDS))
    if instructions is not None and not instructions.is_file():
        raise UsageError(f"instructions file not found: {instructions}")
    config = ValidationConfig(
        settings=parse_settings(settings),
        scenarios=parse_int_list("scenarios", scenarios),
        trials=trials or None,
        planner=planner,
        interpreter=interpreter,
        seed=parse_seed(seed) if seed.strip() else None,
        instructions=instructions,
        view=view,
        markers=markers,
        objects=_objects(objects),
        conditions=parse_conditions(conditions),
        recovery=recovery,
        max_rounds=rounds,
        save_files=files,
        user=user_kind,
    )
    config = resolve_seed(config, out)
    typer.echo(f"run seed: {config.seed} (stored in {out / 'run.json'}; --seed {config.seed} runs the same trials)")
    count = workers or default_workers()

    bar = open_bar(None, "validation", stream=sys.stdout)

    def show(event: Progress) -> None:
        width = len(str(event.total))
        head = f"[{event.done:>{width}}/{event.total}] {event.spec.label}:"
        bar.update(event.done, event.total)
        if event.record is None:
            bar.log(f"{head} FAILED - {event.error}")
            return
        r = event.record.result
        line = (
            f"{head} TSE {r.tse:.0f}  EI {r.ei:.2f}  TSG {r.tsg:.2f}  tries {r.tries}  F1 {r.f1:.2f}"
            f"  ({event.record.wall_s:.1f} s wall, {event.record.sim_s:.1f} s robot)"
        )
        bar.log(line + (f"  - {r.stage}: {event.record.note}" if event.record.note else ""))

    pool = make_executor(executor, count, ray_address=ray_address or None)
    try:
        where = f"{pool.name} x{pool.workers}"
        typer.echo(
            f"validation: {', '.join(config.settings)}; planner {planner}; {user} user; {where}; out {out}"
        )
        run = run_validation(config, out, pool, on_progress=show)
    finally:
        bar.close()
        pool.close()
    if run.skipped:
        typer.echo(f"{run.skipped} trials already in {run.results}: skipped")
    if run.rows:
        typer.echo("")
        typer.echo(metrics_table(run.rows, config.settings))
        typer.echo("")
        typer.echo(conditions_table(run.rows, config.conditions))
    typer.echo("")
    typer.echo(
        f"wall time {run.wall_s:.1f} s: {len(run.ran)} trials run, {run.skipped} skipped, {len(run.failed)} failed"
    )
    typer.echo(f"results: {run.results}")
    if run.failed:
        for spec, error in run.failed:
            typer.echo(f"failed: {spec.label}: {error}", err=True)
        typer.echo("rerun the same command to retry the failed trials", err=True)
        raise typer.Exit(1)


add_experiment("validation", validation)


def register(app: typer.Typer) -> None:
    """Add the ``experiment`` group to the ``leracs`` command."""
    app.add_typer(experiment_app, name="experiment")
