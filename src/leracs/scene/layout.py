"""Layout: what physically stands on the table.

Frames and units: the world frame is the robot's base frame (x forward towards the user,
y to the robot's left, z up) with the table top at z = 0; lengths in metres, angles in
radians. A Layout is pure data: :mod:`leracs.sim` builds a MuJoCo world from it and the
ground-truth Environment follows from the simulated state.
"""

from __future__ import annotations

import math
from enum import StrEnum

from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError
from leracs.scene.entities import Entity

#: Edge of the black ArUco square on every object, in metres (the white border adds
#: one cell on each side). Kept smaller than the 4.5 cm cube face so the colour shows.
MARKER_SIZE_M = 0.03
#: ArUco dictionary of the markers printed on the objects.
MARKER_DICTIONARY = "DICT_4X4_50"

#: The hand-eye calibration board (ObjectKind.MARKER_BOARD): a ChArUco board of
#: BOARD_SQUARES (columns, rows) chessboard squares with ArUco markers in the white ones,
#: centred on the plate with a white margin. Its dictionary differs from the objects', so
#: a board marker is never taken for an object's. Lengths in metres.
BOARD_DICTIONARY = "DICT_5X5_100"
BOARD_SQUARES = (5, 5)
BOARD_SQUARE_M = 0.036
BOARD_MARKER_M = 0.027

#: Reach of the arm used to check layouts: footprint centres lie in this ring.
REACH_MIN_M = 0.30
REACH_MAX_M = 0.75
#: The part of the table the top camera sees, (x_min, x_max, y_min, y_max).
VISIBLE_AREA_M = (0.28, 0.74, -0.36, 0.36)

COLOUR_RGBA: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.10, 0.10, 1.0),
    "blue": (0.10, 0.25, 0.85, 1.0),
    "yellow": (0.95, 0.85, 0.10, 1.0),
    "green": (0.10, 0.65, 0.20, 1.0),
    "grey": (0.55, 0.55, 0.58, 1.0),
    "copper": (0.72, 0.45, 0.20, 1.0),
    "white": (0.92, 0.92, 0.92, 1.0),
    "black": (0.10, 0.10, 0.10, 1.0),
}


class UnknownObjectError(LeracsError, KeyError):
    """No object with the asked name or marker id (a KeyError too, for dict-like use)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


#: Fuse holder geometry relative to its marker, in the holder's frame (x towards the back
#: of the drawer; the drawer opens towards -x), metres: the middle of the handle bar, and
#: the bottom centre of the compartment where a fuse goes. The simulated drawer is built
#: to match (tests/sim check it).
FUSE_HOLDER_HANDLE_FROM_MARKER_M = (-0.07, 0.0, -0.02)
FUSE_HOLDER_SLOT_FROM_MARKER_M = (0.066, 0.0, -0.045)


class ObjectKind(StrEnum):
    CUBE = "cube"
    RECTANGLE = "rectangle"
    CASE = "case"
    FUSE_HOLDER = "fuse_holder"
    FUSE_RAIL = "fuse_rail"
    BUS_BARS = "bus_bars"
    DUMMY_FUSE = "dummy_fuse"
    #: The flat, static hand-eye calibration board (an asset; see BOARD_SQUARES).
    MARKER_BOARD = "marker_board"

    @property
    def graspable(self) -> bool:
        return self in (ObjectKind.CUBE, ObjectKind.RECTANGLE, ObjectKind.DUMMY_FUSE)

    @property
    def container(self) -> bool:
        return self in (ObjectKind.CASE, ObjectKind.FUSE_HOLDER)


#: Thickness (m) of a case's walls and floor.
CASE_WALL_M = 0.006

#: Outer size (x, y, z) in metres of each kind as the settings use it.
DEFAULT_SIZE_M: dict[ObjectKind, tuple[float, float, float]] = {
    ObjectKind.CUBE: (0.045, 0.045, 0.045),
    ObjectKind.RECTANGLE: (0.045, 0.045, 0.09),
    ObjectKind.CASE: (0.15, 0.15, 0.05),
    ObjectKind.FUSE_HOLDER: (0.14, 0.09, 0.05),
    ObjectKind.FUSE_RAIL: (0.06, 0.60, 0.02),
    ObjectKind.BUS_BARS: (0.02, 0.56, 0.015),
    ObjectKind.DUMMY_FUSE: (0.045, 0.045, 0.045),
    ObjectKind.MARKER_BOARD: (0.20, 0.20, 0.004),
}


class ObjectSpec(BaseModel):
    """One physical thing on the table."""

    model_config = ConfigDict(frozen=True)

    name: str = Field(description="entity name without marker, e.g. red_cube")
    kind: ObjectKind
    colour: str
    size_m: tuple[float, float, float] = Field(description="outer extent along x, y, z (m)")
    position_m: tuple[float, float, float] = Field(
        description="centre of the footprint on its support, world frame (m); z of the bottom"
    )
    yaw_rad: float = 0.0
    marker_id: int | None = None
    is_asset: bool = Field(default=False, description="not manipulable (listed as an object by the thesis)")
    open_m: float = Field(default=0.0, description="how far a drawer is pulled out (m)")

    @property
    def entity(self) -> Entity:
        return Entity(name=self.name, marker_id=None if self.marker_id is None else str(self.marker_id))

    @property
    def footprint_radius_m(self) -> float:
        return 0.5 * math.hypot(self.size_m[0], self.size_m[1])


class Layout(BaseModel):
    """The objects of one configuration of a setting."""

    model_config = ConfigDict(frozen=True)

    setting: str
    seed: int
    configuration: str = Field(description="name of the arrangement this seed used")
    objects: list[ObjectSpec]

    def by_marker(self, marker_id: int) -> ObjectSpec:
        for spec in self.objects:
            if spec.marker_id == marker_id:
                return spec
        known = ", ".join(str(m) for m in self.marker_ids())
        raise UnknownObjectError(f"no object with marker {marker_id}; markers: {known}")

    def by_name(self, name: str) -> ObjectSpec:
        for spec in self.objects:
            if spec.name == name:
                return spec
        names = ", ".join(s.name for s in self.objects)
        raise UnknownObjectError(f"no object named {name}; names: {names}")

    def marker_ids(self) -> list[int]:
        return sorted(s.marker_id for s in self.objects if s.marker_id is not None)

    def problems(self) -> list[str]:
        """Why this layout is not valid (overlaps, out of reach, out of view); empty if valid."""
        out: list[str] = []
        floor = [s for s in self.objects if s.position_m[2] <= 1e-6 and s.kind is not ObjectKind.BUS_BARS]
        for i, a in enumerate(floor):
            x, y, _ = a.position_m
            reach = math.hypot(x, y)
            if not a.is_asset and not REACH_MIN_M <= reach <= REACH_MAX_M:
                out.append(f"{a.name} at {reach:.2f} m is out of reach ({REACH_MIN_M}-{REACH_MAX_M} m)")
            x0, x1, y0, y1 = VISIBLE_AREA_M
            if not a.is_asset and not (x0 <= x <= x1 and y0 <= y <= y1):
                out.append(f"{a.name} at ({x:.2f}, {y:.2f}) is outside the camera's view")
            for b in floor[i + 1 :]:
                # Rack parts (assets) are built as one unit with what they hold.
                if not (a.is_asset or b.is_asset) and _overlap(a, b):
                    out.append(f"{a.name} overlaps {b.name}")
        return out


def _corners(spec: ObjectSpec, margin_m: float) -> list[tuple[float, float]]:
    hx, hy = spec.size_m[0] / 2 + margin_m, spec.size_m[1] / 2 + margin_m
    c, s = math.cos(spec.yaw_rad), math.sin(spec.yaw_rad)
    x, y, _ = spec.position_m
    return [(x + c * dx - s * dy, y + s * dx + c * dy) for dx, dy in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]


def _overlap(a: ObjectSpec, b: ObjectSpec, margin_m: float = 0.015) -> bool:
    """Separating-axis test of two yawed footprints, each grown by *margin_m*."""
    pa, pb = _corners(a, margin_m), _corners(b, margin_m)
    for poly in (pa, pb):
        for i in range(4):
            (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % 4]
            nx, ny = y2 - y1, x1 - x2
            proj_a = [nx * px + ny * py for px, py in pa]
            proj_b = [nx * px + ny * py for px, py in pb]
            if max(proj_a) < min(proj_b) or max(proj_b) < min(proj_a):
                return False
    return True
