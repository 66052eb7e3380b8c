"""Larger tabletop scenes for measuring the planner: N objects, a valid Layout.

Cases stand in a row at the back of the table; in front of them three rows of blocks,
9-10 cm apart: cubes, then rectangles, then cubes again, in 7 columns 12 cm apart. The
Franka hand, 20 cm long, reaches down to every block: the robot turns its finger axis
along the row (where the neighbours are furthest), and only cubes stand there.
The first objects of each kind take the colours of :data:`leracs.scene.entities.COLOURS`
in order, and later ones repeat them from the end of the list. Marker ids start at 0 for
the cases and go on with the blocks. Every layout passes :meth:`Layout.problems`.
"""

from __future__ import annotations

from leracs.errors import UsageError
from leracs.scene.entities import COLOURS
from leracs.scene.layout import DEFAULT_SIZE_M, Layout, ObjectKind, ObjectSpec

_CASE_SLOTS_M = ((0.645, 0.28), (0.645, -0.28), (0.645, 0.095), (0.645, -0.095))
_ROWS = ((0.50, ObjectKind.CUBE), (0.40, ObjectKind.RECTANGLE), (0.31, ObjectKind.CUBE))
_COLUMNS_Y_M = (0.0, 0.12, -0.12, 0.24, -0.24, 0.36, -0.36)
#: Block spots in filling order: the first two rows column by column, then the third.
_SPOTS = [(x, y, kind) for y in _COLUMNS_Y_M for x, kind in _ROWS[:2]] + [
    (_ROWS[2][0], y, _ROWS[2][1]) for y in _COLUMNS_Y_M
]
MAX_OBJECTS = len(_CASE_SLOTS_M) + len(_SPOTS)


def _colour(index: int) -> str:
    """The colour of the *index*-th object of a kind: the list in order, then backwards."""
    n = len(COLOURS)
    return COLOURS[index] if index < n else COLOURS[n - 1 - (index - n) % n]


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
    counts: dict[ObjectKind, int] = {}
    for x, y, kind in _SPOTS[: n_objects - n_cases]:
        colour = _colour(counts.get(kind, 0))
        counts[kind] = counts.get(kind, 0) + 1
        specs.append(_spec(f"{colour}_{kind.value}", kind, colour, (x, y), marker))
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
