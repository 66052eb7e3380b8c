"""Sub-command ``plan``: an instruction -> a checked TaskPlan, saved as JSON.

The environment is the simulated world's ground truth for ``--setting`` and ``--seed``,
the marker map the simulator's marker positions. Every plan is checked before it is
saved. Exit status 0 with a checked plan, 1 when none could be made (the question for the
user is printed and no file is written), 2 for bad usage.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from leracs.cli import options
from leracs.cli.common import load_deployment, parse_seed, parse_setting
from leracs.errors import LeracsError, UsageError
from leracs.planning.registry import planner_names

if TYPE_CHECKING:
    from leracs.robot.markers import MarkerMap
    from leracs.scene.environment import Environment

DEFAULT_OUT_DIR = Path("out/plan")


def plan(
    instruction: str = typer.Argument(
        ..., help='what the robot should do, e.g. "Sort the blocks in the cases by color"'
    ),
    setting: options.Setting = "complex",
    seed: options.Seed = "0",
    planner: str | None = typer.Option(
        None, help="registered planner: " + ", ".join(planner_names()) + " (default: symbolic)"
    ),
    base_url: str | None = typer.Option(None, help="OpenAI-compatible server URL (default: OPENAI_BASE_URL)"),
    model: str | None = typer.Option(None, help="model name, or GGUF file for llamacpp (default: LERACS_MODEL)"),
    out: Path | None = typer.Option(None, help="plan file to write (default: out/plan/<n>.json)"),
    timeout: float | None = typer.Option(None, help="seconds to wait for each model reply (default 120)"),
    retries: int | None = typer.Option(None, help="retries after a timeout or server error (default 2)"),
    repairs: int = typer.Option(2, help="automatic repair rounds after a plan fails the check"),
    context_tokens: int | None = typer.Option(None, help="the model's context window in tokens"),
    max_reply_tokens: int | None = typer.Option(None, help="the most tokens a model reply may have"),
) -> None:
    """Plan an instruction on a seeded setting, check the plan and save it as JSON."""
    from leracs.planning.check import check_plan
    from leracs.planning.llm.decomposer import asks_user
    from leracs.planning.registry import PLANNERS
    from leracs.robot.primitives import REGISTRY

    deployment = load_deployment()
    name = parse_setting(setting)
    seed_value = parse_seed(seed)
    planner = PLANNERS.check(deployment.planner if planner is None else planner)
    if not instruction.strip():
        raise UsageError("the instruction is empty; say what the robot should do")
    if repairs < 0 or (retries is not None and retries < 0):
        raise UsageError("--repairs and --retries must be 0 or more")
    if out is not None and out.is_dir():
        raise UsageError(f"--out {out} is a folder; give a file name such as {out / 'plan.json'}")
    if context_tokens is not None and context_tokens < 1024:
        raise UsageError(f"--context-tokens must be at least 1024, got {context_tokens}")
    if max_reply_tokens is not None and max_reply_tokens < 1:
        raise UsageError(f"--max-reply-tokens must be at least 1, got {max_reply_tokens}")
    options = deployment.planner_options(
        max_repairs=repairs,
        model=model,
        base_url=base_url,
        timeout_s=timeout,
        max_retries=retries,
        context_tokens=context_tokens,
        max_reply_tokens=max_reply_tokens,
    )
    maker = PLANNERS.create(planner, options)
    environment, markers = _scene(name, seed_value)
    typer.echo(f"planner: {planner} ({maker.name})")
    ids = ", ".join(sorted(markers, key=lambda m: (len(m), m)))
    typer.echo(f"scene: {name}, seed {seed_value}: {len(environment.objects)} objects, markers {ids}")

    result = maker.plan(instruction, environment, markers)
    check = check_plan(result, environment, REGISTRY, markers)
    steps = result.task_cohesion.task_sequence
    if steps:
        typer.echo(f"plan: {result.instruction_summary}")
        width = max(len(step) for step in steps)
        for number, (step, words) in enumerate(result.steps, start=1):
            typer.echo(f"  {number:2d}. {step:<{width}}  {words}")
        typer.echo(check.report())
    if asks_user(result) or not steps or not check.ok:
        question = result.question.strip() if asks_user(result) else ""
        typer.echo(f"question: {question or 'no checked plan could be made; please rephrase the instruction'}")
        raise typer.Exit(1)
    target = out if out is not None else _next_free(DEFAULT_OUT_DIR)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(check.checked_plan(result).dumps() + "\n", encoding="utf-8")
    except OSError as exc:
        raise LeracsError(f"cannot write the plan to {target}: {exc.strerror}") from None
    typer.echo(f"saved: {target}")


def _scene(setting: str, seed: int) -> tuple[Environment, MarkerMap]:
    """Ground-truth environment and marker map of the simulated setting."""
    from leracs.robot.markers import GroundTruthMarkers
    from leracs.scene.settings import make_layout
    from leracs.sim import World

    world = World.from_layout(make_layout(setting, seed))
    try:
        return world.ground_truth_environment(), GroundTruthMarkers(world).markers()
    finally:
        world.close()


def _next_free(folder: Path) -> Path:
    """``folder/<n>.json`` with the smallest n not taken (0, 1, 2, ...)."""
    taken = {int(p.stem) for p in folder.glob("*.json") if p.stem.isdigit()} if folder.is_dir() else set()
    n = 0
    while n in taken:
        n += 1
    return folder / f"{n}.json"


def register(app: typer.Typer) -> None:
    app.command()(plan)
