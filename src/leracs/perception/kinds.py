"""What perception knows of each kind of object: its size and where its marker sits.

These are the measures of the objects the thesis's settings use (and the simulator
builds); a real setup with other objects gets its own table. Heights are above the
object's bottom, offsets along the object's x axis (the marker's x axis), metres.
"""

from __future__ import annotations

from dataclasses import dataclass

from leracs.scene.layout import CASE_WALL_M, DEFAULT_SIZE_M, ObjectKind

#: Thickness of the printed marker plate standing proud of the face it is on (m).
PLATE_PROUD_M = 0.0005


@dataclass(frozen=True)
class Interior:
    """The open inside of a container relative to its marker (m): centre along the
    marker's x, half extents along x and y, floor height above the container's bottom."""

    centre_x_m: float
    half_x_m: float
    half_y_m: float
    floor_z_m: float


@dataclass(frozen=True)
class KindModel:
    """Size (x, y, z) m; marker face height above the bottom; the footprint centre from the
    marker along x (m); an interior for containers; which colours it comes in."""

    kind: ObjectKind
    size_m: tuple[float, float, float]
    marker_height_m: float
    centre_from_marker_x_m: float = 0.0
    interior: Interior | None = None
    colours: str = "chromatic"  # "chromatic", "black" or "achromatic"

    @property
    def height_m(self) -> float:
        return self.size_m[2]


#: Fuse holder: the marker sits on the drawer's solid front block (HOLDER_FRONT_BLOCK_M
#: long); the handle reaches HOLDER_HANDLE_REACH_M in front of that block; the static
#: cover starts at the holder's centre; the compartment runs from the front block to the
#: back wall (HOLDER_BACK_M thick, incl. its gap) between walls HOLDER_SIDE_M thick (housing
#: and tray together), on a floor HOLDER_FLOOR_M above the holder's bottom. At
#: DRAWER_OPEN_M pulled out (towards -x) the drawer counts as open.
HOLDER_FRONT_BLOCK_M = 0.04
HOLDER_HANDLE_REACH_M = 0.06
HOLDER_BACK_M = 0.008
HOLDER_SIDE_M = 0.012
HOLDER_FLOOR_M = 0.005
DRAWER_OPEN_M = 0.04
#: Slack on the opening below which a drawer still counts as closed (m).
DRAWER_OPEN_SLACK_M = 0.003

_CUBE = DEFAULT_SIZE_M[ObjectKind.CUBE]
_RECT = DEFAULT_SIZE_M[ObjectKind.RECTANGLE]
_CASE = DEFAULT_SIZE_M[ObjectKind.CASE]
_HOLDER = DEFAULT_SIZE_M[ObjectKind.FUSE_HOLDER]
_FUSE = DEFAULT_SIZE_M[ObjectKind.DUMMY_FUSE]

KIND_MODELS: dict[ObjectKind, KindModel] = {
    m.kind: m
    for m in (
        KindModel(ObjectKind.CUBE, _CUBE, _CUBE[2] + PLATE_PROUD_M),
        KindModel(ObjectKind.RECTANGLE, _RECT, _RECT[2] + PLATE_PROUD_M),
        KindModel(
            ObjectKind.CASE,
            _CASE,
            CASE_WALL_M + PLATE_PROUD_M,
            interior=Interior(0.0, _CASE[0] / 2 - CASE_WALL_M, _CASE[1] / 2 - CASE_WALL_M, CASE_WALL_M),
        ),
        KindModel(
            ObjectKind.FUSE_HOLDER,
            _HOLDER,
            _HOLDER[2] + PLATE_PROUD_M,
            centre_from_marker_x_m=_HOLDER[0] / 2 - HOLDER_FRONT_BLOCK_M / 2,
            # The compartment behind the front block, closed at the cover.
            interior=Interior(
                centre_x_m=_HOLDER[0] / 2 - HOLDER_BACK_M / 2,
                half_x_m=_HOLDER[0] / 2 - (HOLDER_FRONT_BLOCK_M + HOLDER_BACK_M) / 2,
                half_y_m=_HOLDER[1] / 2 - HOLDER_SIDE_M,
                floor_z_m=HOLDER_FLOOR_M,
            ),
            colours="black",
        ),
        KindModel(ObjectKind.DUMMY_FUSE, _FUSE, _FUSE[2] + PLATE_PROUD_M, colours="achromatic"),
    )
}
#: Kinds that can carry a marker, lowest marker first.
MARKED_KINDS: tuple[ObjectKind, ...] = tuple(sorted(KIND_MODELS, key=lambda k: KIND_MODELS[k].marker_height_m))

RAIL_SIZE_M = DEFAULT_SIZE_M[ObjectKind.FUSE_RAIL]
BUS_BARS_SIZE_M = DEFAULT_SIZE_M[ObjectKind.BUS_BARS]


#: How far behind a closed drawer's marker the cover starts (m).
DRAWER_COVER_FROM_MARKER_M = KIND_MODELS[ObjectKind.FUSE_HOLDER].centre_from_marker_x_m


def model_of(kind: ObjectKind) -> KindModel:
    return KIND_MODELS[kind]
