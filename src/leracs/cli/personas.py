"""``leracs experiment personas``: the AI persona experiment (thesis Sec. 2.2.2, 3.2).

Hooked into the ``experiment`` group with :func:`register` (or
``add_experiment("personas", personas)`` of :mod:`leracs.cli.experiment`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import typer

from leracs.cli.common import parse_int_list, parse_settings
from leracs.planning.registry import planner_names


def personas(
    ctx: typer.Context,
    personas: int = typer.Option(5, "--personas", min=1, help="number of personas (spread over the five types)"),
    settings: str = typer.Option("simple,complex", help="settings, comma-separated"),
    planner: str = typer.Option("symbolic", help="registered planner: " + ", ".join(planner_names())),
    persona_model: str = typer.Option(
        "offline", help="who plays the personas: offline (profiles, no LLM) or BACKEND[:MODEL], e.g. openai:gpt-4o"
    ),
    out: Path = typer.Option(Path("out/personas"), help="output folder (persona_results.csv, sessions/, report/)"),
    scenarios: str = typer.Option("", help="scenario numbers, e.g. 1,2 or 1-5 (default: all)"),
    base_url: str = typer.Option("", help="OpenAI-compatible server of the persona model (default: OPENAI_BASE_URL)"),
    api_key: str = typer.Option("", help="API key of the persona model (default: OPENAI_API_KEY)"),
    timeout: float = typer.Option(120.0, min=1.0, help="seconds per persona-model reply"),
    personas_file: Path | None = typer.Option(None, help="use these personas (JSON written by an earlier run)"),
    interpreter: str = typer.Option("perception", help="environment interpreter: perception or ground_truth"),
    objects: str = typer.Option(
        "", help="object catalogue for perception: a JSON/YAML file or thesis, tabletop, fuse_rack (default: thesis)"
    ),
    robot: str = typer.Option("mujoco", help="robot registry name"),
    camera: str = typer.Option("top", help="snapshot camera: top (sees the whole table) or wrist"),
    seed: int = typer.Option(0, min=0, help="run seed; a scenario's table is seed + scenario number"),
    bfi_repeats: int = typer.Option(10, min=1, help="BFI-10 sittings per persona (thesis: 10)"),
    candidate_sets: int = typer.Option(3, min=1, help="persona sets generated; the most varied is kept (thesis: 3)"),
    execute: bool = typer.Option(False, "--execute/--no-execute", help="also execute approved plans in simulation"),
    workers: int = typer.Option(1, min=1, help="personas run at a time (one worker process each)"),
    executor: str = typer.Option("local", help="local or ray"),
    report: bool = typer.Option(True, "--report/--no-report", help="write report/ (Table 4, Fig. 16)"),
) -> None:
    """The AI persona experiment: personas reach each scenario's goal through the chat."""
    from leracs.experiments.personas.runner import PersonaRunConfig, rates_text, run_experiment
    from leracs.planning.chat.registry import ChatOptions

    # The options are named as the config's fields: taken by name, not copied one by one.
    names = {f.name for f in dataclasses.fields(PersonaRunConfig)}
    given = {name: value for name, value in ctx.params.items() if name in names}
    given.update(
        settings=parse_settings(settings),
        scenarios=parse_int_list("--scenarios", scenarios),
        chat=ChatOptions(base_url=base_url or None, api_key=api_key or None, timeout_s=timeout),
        objects=objects.strip() or None,
    )
    config = PersonaRunConfig(**given)
    config.validate()
    typer.echo(f"personas: {personas} x {', '.join(config.settings)}; planner {planner}; persona model {persona_model}")
    summary = run_experiment(config, echo=typer.echo)
    typer.echo("")
    typer.echo(rates_text(summary.rows))
    typer.echo(f"wall time {summary.wall_s:.1f} s; results: {summary.results}")
    if summary.report is not None:
        typer.echo(f"report: {summary.report}")
    if any(r.failed for r in summary.rows):
        typer.echo("some trials failed; rerun the same command to retry them", err=True)
        raise typer.Exit(1)


def register(experiment_app: typer.Typer) -> None:
    """Add ``personas`` to the ``experiment`` sub-app."""
    experiment_app.command("personas")(personas)
