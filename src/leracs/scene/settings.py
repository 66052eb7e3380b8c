"""The thesis's settings as seeded Layouts, and a registry to choose them by name.

``simple`` and ``complex`` are thesis Fig. 9 / Tables 2-3 (marker ids of DESIGN.md §3);
``fuse_rack`` is the case application of App. 9. Seed 0 is the canonical arrangement; any
other seed picks one of several arrangements (App. 7.2) and jitters it, always returning a
valid layout (no overlaps, reachable, in view).
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass

from leracs.errors import UsageError
from leracs.registry import UnknownNameError
from leracs.scene.layout import DEFAULT_SIZE_M, Layout, ObjectKind, ObjectSpec

#: (name, kind, colour, marker id) of the objects of each tabletop setting.
SIMPLE_OBJECTS: tuple[tuple[str, ObjectKind, str, int], ...] = (
    ("red_cube", ObjectKind.CUBE, "red", 3),
    ("blue_cube", ObjectKind.CUBE, "blue", 4),
    ("red_case", ObjectKind.CASE, "red", 2),
    ("blue_case", ObjectKind.CASE, "blue", 1),
)
COMPLEX_OBJECTS = (
    *SIMPLE_OBJECTS,
    ("yellow_rectangle", ObjectKind.RECTANGLE, "yellow", 5),
    ("green_rectangle", ObjectKind.RECTANGLE, "green", 0),
)

# Arrangements: case slots and block slots as (x, y) in metres. Blocks and cases are
# shuffled over their slots by the seed.
_ARRANGEMENTS: dict[str, tuple[list[tuple[float, float]], list[tuple[float, float]]]] = {
    "cases_back": (
        [(0.60, 0.17), (0.60, -0.17)],
        [(0.40, 0.20), (0.40, -0.20), (0.42, 0.06), (0.42, -0.07)],
    ),
    "cases_left": (
        [(0.40, 0.24), (0.62, 0.22)],
        [(0.38, -0.22), (0.52, -0.20), (0.64, -0.16), (0.50, -0.05)],
    ),
    "cases_right": (
        [(0.40, -0.24), (0.62, -0.22)],
        [(0.38, 0.22), (0.52, 0.20), (0.64, 0.16), (0.50, 0.05)],
    ),
    "cases_front": (
        [(0.40, 0.16), (0.40, -0.16)],
        [(0.62, 0.22), (0.64, 0.07), (0.64, -0.08), (0.60, -0.22)],
    ),
    "cases_apart": (
        [(0.52, 0.25), (0.52, -0.25)],
        [(0.40, 0.06), (0.40, -0.07), (0.60, 0.06), (0.62, -0.07)],
    ),
}


@dataclass(frozen=True)
class Setting:
    """A named family of layouts."""

    name: str
    description: str
    build: Callable[[int], Layout]


def _tabletop(setting: str, objects: tuple[tuple[str, ObjectKind, str, int], ...], seed: int) -> Layout:
    names = list(_ARRANGEMENTS)
    arrangement = names[0] if seed == 0 else names[seed % len(names)]
    rng = random.Random(f"{setting}:{seed}")
    for attempt in range(200):
        jitter = 0.0 if seed == 0 or attempt >= 150 else 1.0
        layout = _arrange(setting, seed, arrangement, objects, rng, jitter, shuffle=seed != 0)
        if not layout.problems():
            return layout
    raise RuntimeError(f"no valid layout for {setting} seed {seed}")  # pragma: no cover


def _arrange(
    setting: str,
    seed: int,
    arrangement: str,
    objects: tuple[tuple[str, ObjectKind, str, int], ...],
    rng: random.Random,
    jitter: float,
    shuffle: bool,
) -> Layout:
    case_slots, block_slots = (list(s) for s in _ARRANGEMENTS[arrangement])
    if shuffle:
        rng.shuffle(case_slots)
        rng.shuffle(block_slots)
    specs: list[ObjectSpec] = []
    for name, kind, colour, marker in objects:
        slots = case_slots if kind is ObjectKind.CASE else block_slots
        x, y = slots.pop(0)
        spread = 0.03 if kind is ObjectKind.CASE else 0.025
        x += jitter * rng.uniform(-spread, spread)
        y += jitter * rng.uniform(-spread, spread)
        yaw = jitter * rng.uniform(-0.35, 0.35)
        specs.append(
            ObjectSpec(
                name=name,
                kind=kind,
                colour=colour,
                size_m=DEFAULT_SIZE_M[kind],
                position_m=(round(x, 4), round(y, 4), 0.0),
                yaw_rad=round(yaw, 4),
                marker_id=marker,
            )
        )
    return Layout(setting=setting, seed=seed, configuration=arrangement, objects=specs)


def simple_layout(seed: int) -> Layout:
    return _tabletop("simple", SIMPLE_OBJECTS, seed)


def complex_layout(seed: int) -> Layout:
    return _tabletop("complex", COMPLEX_OBJECTS, seed)


def fuse_rack_layout(seed: int) -> Layout:
    """App. 9: a rail with bus bars, two drawer-like fuse holders (0 middle, 4 side), a dummy fuse (2)."""
    rng = random.Random(f"fuse_rack:{seed}")
    dx = 0.0 if seed == 0 else rng.uniform(-0.03, 0.03)
    dy = 0.0 if seed == 0 else rng.uniform(-0.04, 0.04)
    rail_x = 0.60 + dx
    rail_h = DEFAULT_SIZE_M[ObjectKind.FUSE_RAIL][2]
    holder = DEFAULT_SIZE_M[ObjectKind.FUSE_HOLDER]
    holder_x = rail_x - 0.03 - holder[0] / 2
    specs = [
        ObjectSpec(
            name="fuse_rail",
            kind=ObjectKind.FUSE_RAIL,
            colour="grey",
            size_m=DEFAULT_SIZE_M[ObjectKind.FUSE_RAIL],
            position_m=(rail_x, dy, 0.0),
            is_asset=True,
        ),
        ObjectSpec(
            name="bus_bars",
            kind=ObjectKind.BUS_BARS,
            colour="copper",
            size_m=DEFAULT_SIZE_M[ObjectKind.BUS_BARS],
            position_m=(rail_x, dy, rail_h),
            is_asset=True,
        ),
        ObjectSpec(
            name="fuse_holder",
            kind=ObjectKind.FUSE_HOLDER,
            colour="black",
            size_m=holder,
            position_m=(holder_x, dy, 0.0),
            marker_id=0,
        ),
        ObjectSpec(
            name="fuse_holder",
            kind=ObjectKind.FUSE_HOLDER,
            colour="black",
            size_m=holder,
            position_m=(holder_x, dy - 0.17, 0.0),
            marker_id=4,
        ),
        ObjectSpec(
            name="dummy_fuse",
            kind=ObjectKind.DUMMY_FUSE,
            colour="white",
            size_m=DEFAULT_SIZE_M[ObjectKind.DUMMY_FUSE],
            position_m=(0.42 + dx, dy + 0.22, 0.0),
            marker_id=2,
        ),
    ]
    return Layout(setting="fuse_rack", seed=seed, configuration="rack", objects=specs)


SETTINGS: dict[str, Setting] = {
    s.name: s
    for s in (
        Setting("simple", "2 cubes and 2 cases, 2 colours (thesis Fig. 9a)", simple_layout),
        Setting("complex", "adds 2 rectangles: 4 colours, 2 shapes (thesis Fig. 9b)", complex_layout),
        Setting(
            "fuse_rack",
            "fuse holders, rail, bus bars and a dummy fuse (thesis App. 9)",
            fuse_rack_layout,
        ),
    )
}


def setting_names() -> list[str]:
    return list(SETTINGS)


def make_layout(setting: str, seed: int = 0) -> Layout:
    """The layout of *setting* for *seed*; a bad name or seed is a :class:`UsageError`."""
    if setting not in SETTINGS:
        raise UnknownNameError("setting", setting, list(SETTINGS))
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UsageError(f"seed must be a non-negative integer, got {seed!r}")
    return SETTINGS[setting].build(seed)


def arrangement_names() -> list[str]:
    return list(_ARRANGEMENTS)
