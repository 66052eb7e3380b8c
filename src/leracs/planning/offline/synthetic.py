"""Larger tabletop scenes for measuring the planner: N objects, a valid Layout.

Cases stand in a row at the back of the table; cubes and rectangles on a 8 × 9 cm grid in
front of them, in the colours of :data:`leracs.scene.entities.COLOURS` (cycling when
there are more objects than colours). Marker ids start at 0 for the cases and go on with
the blocks. Every layout passes :meth:`Layout.problems`.
"""

from __future__ import annotations

from leracs.errors import UsageError
from leracs.scene.entities import COLOURS
from leracs.scene.layout import DEFAULT_SIZE_M, Layout, ObjectKind, ObjectSpec

_CASE_SLOTS_M = ((0.645, 0.28), (0.645, -0.28), (0.645, 0.095), (0.645, -0.095))
_ROWS_X_M = (0.49, 0.41, 0.33)
_COLUMNS_Y_M = (0.0, 0.09, -0.09, 0.18, -0.18, 0.27, -0.27)
MAX_OBJECTS = len(_CASE_SLOTS_M) + len(_ROWS_X_M) * len(_COLUMNS_Y_M)


def synthetic_layout(n_objects: int) -> Layout:
    """A valid layout of *n_objects* (4 to 25): 2-4 cases, the rest cubes and rectangles."""
    if not 4 <= n_objects <= MAX_OBJECTS:
        raise UsageError(f"a synthetic scene holds 4 to {MAX_OBJECTS} objects, not {n_objects}")
    n_cases = min(4, max(2, n_objects // 6))
    specs: list[ObjectSpec] = []
    marker = 0
    for (x, y), colour in zip(_CASE_SLOTS_M[:n_cases], COLOURS, strict=False):
        specs.append(_spec(f"{colour}_case", ObjectKind.CASE, colour, (x, y), marker))
        marker += 1
    grid = [(x, y) for x in _ROWS_X_M for y in _COLUMNS_Y_M]
    for index in range(n_objects - n_cases):
        kind = ObjectKind.CUBE if index % 2 == 0 else ObjectKind.RECTANGLE
        colour = COLOURS[(index // 2) % len(COLOURS)]
        specs.append(_spec(f"{colour}_{kind.value}", kind, colour, grid[index], marker))
        marker += 1
    layout = Layout(setting=f"synthetic_{n_objects}", seed=0, configuration="grid", objects=specs)
    problems = layout.problems()
    if problems:  # pragma: no cover - the slots above are fixed and valid
        raise AssertionError(f"synthetic layout is invalid: {problems[0]}")
    return layout


def _spec(name: str, kind: ObjectKind, colour: str, xy: tuple[float, float], marker: int) -> ObjectSpec:
    return ObjectSpec(
        name=name, kind=kind, colour=colour, size_m=DEFAULT_SIZE_M[kind],
        position_m=(xy[0], xy[1], 0.0), marker_id=marker,
    )
