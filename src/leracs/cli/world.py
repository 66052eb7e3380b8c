"""Sub-commands on the simulated world: ``snapshot``."""

from __future__ import annotations

from pathlib import Path

import typer

from leracs.cli import options
from leracs.cli.common import parse_choice, parse_seed, parse_setting


def snapshot(
    setting: options.Setting = "complex",
    seed: options.Seed = "0",
    camera: options.Camera = "top",
    out: Path = typer.Option(Path("out/snapshot"), help="folder for the images and environment"),
    width: options.Width = 640,
    height: options.Height = 480,
) -> None:
    """Render one camera of a seeded setting: rgb, depth, segmentation, ground-truth environment."""
    from leracs.scene.settings import make_layout
    from leracs.sim import CAMERAS, World, write_snapshot

    name = parse_setting(setting)
    seed_value = parse_seed(seed)
    parse_choice("camera", camera, CAMERAS)
    world = World.from_layout(make_layout(name, seed_value))
    try:
        paths = write_snapshot(world, camera, out, width=width, height=height)
    finally:
        world.close()
    for kind, path in paths.items():
        typer.echo(f"{kind}: {path}")


def register(app: typer.Typer) -> None:
    app.command()(snapshot)
