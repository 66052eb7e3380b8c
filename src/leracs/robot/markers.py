"""Marker maps: where each ArUco marker is, and what it is on.

A marker map is filled by ``all_update()`` from a :class:`MarkerSource`: perception in the
product, or :class:`GroundTruthMarkers` (the simulator's own state, for tests and for
runs without a camera). Positions are the marker centres in the robot base frame (m).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from leracs.errors import LeracsError
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind

if TYPE_CHECKING:
    from leracs.sim.world import World


class MarkerError(LeracsError):
    """A marker id that the marker map does not hold."""


@dataclass(frozen=True)
class MarkerInfo:
    """One marker: centre (3,) in m, yaw about z in rad, and the object it is printed on."""

    marker_id: str
    position_m: np.ndarray
    yaw_rad: float = 0.0
    kind: ObjectKind | None = None
    size_m: tuple[float, float, float] | None = None

    @property
    def height_m(self) -> float:
        return self.size_m[2] if self.size_m is not None else 0.045

    @property
    def is_container(self) -> bool:
        return self.kind is not None and self.kind.container

    @property
    def top_z_m(self) -> float:
        """Height of the object's highest point (a case's marker lies on its floor)."""
        z = float(self.position_m[2])
        return z + self.height_m if self.is_container else z

    def moved_to(self, position_m: np.ndarray) -> MarkerInfo:
        return MarkerInfo(self.marker_id, np.asarray(position_m, float), self.yaw_rad, self.kind, self.size_m)


MarkerMap = dict[str, MarkerInfo]

#: Key prefix of an unknown obstacle in a marker map: something perception saw standing on
#: the table that carries no marker. It has no kind, so no primitive takes it and the
#: planner only keeps clear of it; its position is the centre of its top.
UNMARKED_PREFIX = "obstacle_"


def is_unmarked(marker_id: str) -> bool:
    """Whether *marker_id* is an unknown obstacle's key (see UNMARKED_PREFIX)."""
    return marker_id.startswith(UNMARKED_PREFIX)


def unmarked_obstacle(
    index: int, centre_xy_m: tuple[float, float], yaw_rad: float, size_m: tuple[float, float, float]
) -> MarkerInfo:
    """The marker-map entry of unknown obstacle *index* (1, 2, ...): a box of *size_m*
    (x, y, height; m) standing on the table at *centre_xy_m*, turned by *yaw_rad*."""
    key = f"{UNMARKED_PREFIX}{index}"
    position = np.array([centre_xy_m[0], centre_xy_m[1], size_m[2]], float)
    return MarkerInfo(key, position, float(yaw_rad), None, (float(size_m[0]), float(size_m[1]), float(size_m[2])))


def without_explained(markers: MarkerMap, margin_m: float = 0.01) -> MarkerMap:
    """*markers* less the unknown obstacles whose centre lies on a marked object's
    footprint (grown by *margin_m*): that object, seen before its marker was known (a
    case whose marker a block in it covers, added to the environment later)."""
    marked = [m for k, m in markers.items() if not is_unmarked(k) and m.size_m is not None]

    def explained(info: MarkerInfo) -> bool:
        for m in marked:
            assert m.size_m is not None
            c, s = math.cos(m.yaw_rad), math.sin(m.yaw_rad)
            dx, dy = info.position_m[:2] - m.position_m[:2]
            lx, ly = c * dx + s * dy, -s * dx + c * dy
            if abs(lx) <= 0.5 * m.size_m[0] + margin_m and abs(ly) <= 0.5 * m.size_m[1] + margin_m:
                return True
        return False

    return {k: v for k, v in markers.items() if not (is_unmarked(k) and explained(v))}


class MarkerSource(Protocol):
    """Anything that can say where the markers are now."""

    def markers(self) -> MarkerMap: ...


class GroundTruthMarkers:
    """Marker positions read from the simulator's state (not from a camera)."""

    def __init__(self, world: World) -> None:
        self.world = world

    def markers(self) -> MarkerMap:
        self.world.forward()
        out: MarkerMap = {}
        positions = self.world.ground_truth_markers()
        for spec in self.world.layout.objects:
            if spec.marker_id is None:
                continue
            key = str(spec.marker_id)
            if key not in positions:
                continue
            yaw = spec.yaw_rad
            if spec.kind is not ObjectKind.FUSE_HOLDER:
                _, quat = self.world.object_pose(spec)
                yaw = _yaw_of(quat)
            out[key] = MarkerInfo(key, np.asarray(positions[key], float), yaw, spec.kind, spec.size_m)
        return out


class StaticMarkers:
    """A fixed marker map, e.g. read from ``{"3": [x, y, z], ...}`` JSON (metres, base frame)."""

    def __init__(self, markers: MarkerMap) -> None:
        self._markers = dict(markers)

    def markers(self) -> MarkerMap:
        return dict(self._markers)

    @classmethod
    def from_json(cls, path: Path) -> StaticMarkers:
        try:
            data = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise MarkerError(f"cannot read marker map {path}: {exc}") from None
        out: MarkerMap = {}
        for key, value in data.items():
            if isinstance(value, dict):
                kind = ObjectKind(value["kind"]) if value.get("kind") else None
                size = tuple(value["size_m"]) if value.get("size_m") else (DEFAULT_SIZE_M[kind] if kind else None)
                out[str(key)] = MarkerInfo(
                    str(key),
                    np.asarray(value["position_m"], float),
                    float(value.get("yaw_rad", 0.0)),
                    kind,
                    size,
                )
            else:
                if not (isinstance(value, list) and len(value) == 3):
                    raise MarkerError(f"marker {key}: expected [x, y, z] in metres, got {value!r}")
                out[str(key)] = MarkerInfo(str(key), np.asarray(value, float))
        return cls(out)


def _yaw_of(quat_wxyz: np.ndarray) -> float:
    from mink.lie import SO3  # imported when first needed: mink takes seconds to import

    return float(SO3(wxyz=np.asarray(quat_wxyz, float)).compute_yaw_radians())
