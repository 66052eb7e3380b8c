"""Option parsing shared by the sub-commands: names and numbers checked with one-line errors."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from leracs.errors import UsageError
from leracs.registry import UnknownNameError
from leracs.scene.settings import setting_names

if TYPE_CHECKING:
    from leracs.session.deployment import Deployment


def parse_setting(name: str) -> str:
    if name not in setting_names():
        raise UnknownNameError("setting", name, setting_names())
    return name


def parse_seed(text: str) -> int:
    if not text.strip().isdigit():
        raise UsageError(f"seed must be a non-negative integer, got {text!r}")
    return int(text)


def parse_seeds(text: str) -> list[int]:
    """``0-49`` or ``1,3,5`` or ``7``."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            lo, _, hi = part.partition("-")
            a, b = parse_seed(lo), parse_seed(hi)
            if b < a:
                raise UsageError(f"empty seed range {part!r}; write low-high, e.g. 0-49")
            seeds.extend(range(a, b + 1))
        else:
            seeds.append(parse_seed(part))
    return seeds


def parse_int_list(kind: str, text: str) -> tuple[int, ...] | None:
    """``1,2,5`` or ``1-3`` -> (1, 2, 5), each once; empty text -> None (all)."""
    if not text.strip():
        return None
    values: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        low, dash, high = part.partition("-")
        if not low.isdigit() or (dash and not high.isdigit()):
            raise UsageError(f"{kind} must be numbers such as 1,2,5 or 1-3, got {text!r}")
        first, last = int(low), int(high) if dash else int(low)
        if last < first:
            raise UsageError(f"empty {kind} range {part!r}; write low-high, e.g. 1-3")
        values.extend(range(first, last + 1))
    return tuple(dict.fromkeys(values))


def parse_settings(text: str) -> tuple[str, ...]:
    """``simple,complex`` -> the setting names, each checked and each once."""
    names = tuple(dict.fromkeys(parse_setting(p.strip()) for p in text.split(",") if p.strip()))
    if not names:
        raise UsageError("--settings is empty; give e.g. simple,complex")
    return names


def parse_choice(kind: str, value: str, allowed: list[str] | tuple[str, ...]) -> str:
    """*value* if it is one of *allowed* (for choices that are not registered backends)."""
    if value not in allowed:
        raise UnknownNameError(kind, value, list(allowed))
    return value


def command_group(name: str, help: str, **settings: Any) -> typer.Typer:
    """A Typer group that shows its help when called bare and leaves errors to
    :mod:`leracs.cli` (one line, no traceback, no completion commands, plain help)."""
    options: dict[str, Any] = {
        "no_args_is_help": True,
        "add_completion": False,
        "pretty_exceptions_enable": False,
        "rich_markup_mode": None,
    }
    return typer.Typer(name=name, help=help, **(options | settings))


#: The ``--config FILE`` given before the sub-command (None: $LERACS_CONFIG or ./leracs.toml).
_CONFIG_FILE: list[Path | None] = [None]


def set_config_file(path: Path | None) -> None:
    _CONFIG_FILE[0] = path


def load_deployment() -> Deployment:
    """The deployment file the command line names (see :mod:`leracs.session.deployment`)."""
    from leracs.session.deployment import load_deployment as load

    return load(_CONFIG_FILE[0])
