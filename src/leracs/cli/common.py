"""Option parsing shared by the sub-commands: names and numbers checked with one-line errors."""

from __future__ import annotations

from leracs.errors import UsageError
from leracs.scene.settings import setting_names


def parse_setting(name: str) -> str:
    if name not in setting_names():
        raise UsageError(f"unknown setting {name!r}; choose one of: {', '.join(setting_names())}")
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


def parse_choice(kind: str, value: str, allowed: list[str] | tuple[str, ...]) -> str:
    if value not in allowed:
        raise UsageError(f"unknown {kind} {value!r}; choose one of: {', '.join(allowed)}")
    return value
