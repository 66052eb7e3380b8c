"""Options that several sub-commands take, with one help text and one range each:
``setting: options.Setting = "complex"``."""

from __future__ import annotations

from typing import Annotated

import typer

Setting = Annotated[str, typer.Option(help="simple, complex or fuse_rack")]
Seed = Annotated[str, typer.Option(help="layout seed (a non-negative integer)")]
Camera = Annotated[str, typer.Option(help="wrist, top or front")]
Width = Annotated[int, typer.Option(min=32, max=4096, help="image width (px)")]
Height = Annotated[int, typer.Option(min=32, max=4096, help="image height (px)")]
