"""The forward model: what a plan does to the table, by marker positions (no physics).

:func:`predict` applies primitive calls to a marker map as the primitives move objects
nominally (a pick lifts, a place lands on or in its target, a push moves 5 cm per
direction, a drawer opens by its pull); :func:`predict_plan` does it for a TaskPlan. The
symbolic planner lays out pushes on it, and the judges of the corpus, the scenarios and
the validation read a plan's outcome from it.

Frames and units: the robot base frame (x forward, y left, z up; table top at z = 0),
metres. Positions are marker centres as ``all_update()`` stores them: an object's marker
is its top centre, a container's marker lies on its floor.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from leracs.planning.plan import TaskPlan
from leracs.robot.calls import Call
from leracs.robot.context import MotionConfig
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.robot.primitives import DIRECTION_VECTORS, REGISTRY, case_slot_xy
from leracs.scene.footprint import Footprint
from leracs.scene.layout import DEFAULT_SIZE_M, FUSE_HOLDER_SLOT_FROM_MARKER_M, Layout, ObjectKind

#: Height of a case marker above the table: it lies on the case floor (m).
CASE_MARKER_Z_M = 0.006
_MOTION = MotionConfig()
PUSH_STEP_M = _MOTION.push_step_m


def markers_from_layout(layout: Layout) -> MarkerMap:
    """The marker map ``all_update()`` would store for *layout* (ground truth, no camera)."""
    out: MarkerMap = {}
    for spec in layout.objects:
        if spec.marker_id is None:
            continue
        x, y, z = spec.position_m
        top = CASE_MARKER_Z_M if spec.kind.container else spec.size_m[2]
        key = str(spec.marker_id)
        out[key] = MarkerInfo(key, np.array([x, y, z + top]), spec.yaw_rad, spec.kind, spec.size_m)
    return out


def size_of(info: MarkerInfo) -> tuple[float, float, float]:
    """Outer size (x, y, z) of the object under *info*, defaulting by kind, then to a cube."""
    if info.size_m is not None:
        return info.size_m
    return DEFAULT_SIZE_M.get(info.kind or ObjectKind.CUBE, DEFAULT_SIZE_M[ObjectKind.CUBE])


def footprint_of(info: MarkerInfo, xy_m: np.ndarray | None = None, height_m: float | None = None) -> Footprint:
    """The footprint of *info*'s object, or of it moved to *xy_m*, or of *height_m* with what stands on it."""
    sx, sy, sz = size_of(info)
    centre = info.position_m[:2] if xy_m is None else xy_m
    return Footprint.box(centre, (sx / 2, sy / 2), info.yaw_rad, sz if height_m is None else height_m)


def footprint_radius_m(info: MarkerInfo) -> float:
    sx, sy, _ = size_of(info)
    return 0.5 * math.hypot(sx, sy)


@dataclass
class PredictedWorld:
    """Marker positions (3,) m after some calls, what supports what, what is in the hand."""

    markers: MarkerMap
    support: dict[str, str | None] = field(default_factory=dict)
    held: str | None = None
    handed: str | None = None

    @classmethod
    def start(cls, markers: MarkerMap, held: str | None = None) -> PredictedWorld:
        world = cls(dict(markers), {key: None for key in markers}, held=held)
        for key, info in markers.items():
            if info.is_container:
                continue
            for other, box in markers.items():
                if other != key and box.is_container and _inside_xy(info, box):
                    world.support[key] = other
        return world

    def positions_m(self) -> dict[str, np.ndarray]:
        return {key: info.position_m.copy() for key, info in self.markers.items()}

    def on_table(self, marker_id: str) -> bool:
        return self.held != marker_id and self.support.get(marker_id) is None

    def contents(self, container: str) -> list[str]:
        return [key for key, under in self.support.items() if under == container]

    def apply(self, call: Call) -> None:
        """Change positions as *call* would (nominal motion, no physics)."""
        arg = call.args[0] if call.args else None
        if call.name == "pick" and isinstance(arg, str):
            self.held = arg
            self.support[arg] = "hand"
        elif call.name == "place" and isinstance(arg, str) and self.held is not None:
            self._place(self.held, arg)
            self.held = None
        elif call.name == "push" and isinstance(arg, str) and arg in self.markers:
            directions = call.args[1]
            info = self.markers[arg]
            xy = info.position_m[:2].copy()
            for direction in directions:
                xy = xy + PUSH_STEP_M * DIRECTION_VECTORS[direction]
            self.markers[arg] = info.moved_to(np.array([xy[0], xy[1], info.position_m[2]]))
        elif call.name == "opendrawer" and isinstance(arg, str) and arg in self.markers:
            info = self.markers[arg]
            moved = info.position_m.copy()
            moved[0] -= _MOTION.drawer_pull_m
            self.markers[arg] = info.moved_to(moved)
        elif call.name == "hand_over":
            self.handed = self.held

    def _place(self, held: str, target: str) -> None:
        goal = self.markers.get(target)
        item = self.markers.get(held)
        if goal is None or item is None:
            return
        xy, bottom = placement_m(goal, [self.markers[k] for k in self.contents(target) if k != held], item)
        self.markers[held] = item.moved_to(np.array([xy[0], xy[1], bottom + item.height_m]))
        self.support[held] = target

    def copy(self) -> PredictedWorld:
        return PredictedWorld(dict(self.markers), dict(self.support), self.held, self.handed)

    def base_of(self, marker_id: str) -> str | None:
        """The object on the table that *marker_id* stands on or in (itself if on the table)."""
        seen: set[str] = set()
        key: str | None = marker_id
        while key is not None and key not in seen:
            seen.add(key)
            under = self.support.get(key)
            if under is None:
                return key
            if under == "hand":
                return None
            key = under
        return None

    def column_base(self, marker_id: str) -> str | None:
        """The lowest object of the column *marker_id* stands in: itself on the table or in
        a container, or the object it is stacked on (None while it is in the hand)."""
        seen: set[str] = set()
        key = marker_id
        while key not in seen:
            seen.add(key)
            under = self.support.get(key)
            if under == "hand":
                return None
            if under is None or under not in self.markers or self.markers[under].is_container:
                return key
            key = under
        return None

    def footprints(self, exclude: Iterable[str] = ()) -> dict[str, Footprint]:
        """What stands where, by marker id of the column's lowest object: each container at
        its wall height, each column on the table or in a container as tall as its top
        (a tower is one footprint; a rectangle in a case is its own, inside the case's)."""
        skip = set(exclude)
        tops: dict[str, float] = {}
        for key, info in self.markers.items():
            if info.is_container:
                continue
            base = self.column_base(key)
            if base is not None:
                tops[base] = max(tops.get(base, 0.0), info.top_z_m)
        out: dict[str, Footprint] = {}
        for key, info in self.markers.items():
            if key in skip:
                continue
            if info.is_container:
                if self.support.get(key) is None:
                    out[key] = footprint_of(info)
            elif key in tops:
                out[key] = footprint_of(info, height_m=tops[key])
        return out

    def obstacles(self, exclude: Iterable[str] = ()) -> list[Footprint]:
        """Footprints standing on the table now, except *exclude* (see :meth:`footprints`)."""
        return list(self.footprints(exclude).values())


def placement_m(
    target: MarkerInfo, contents: Sequence[MarkerInfo] = (), held: MarkerInfo | None = None
) -> tuple[np.ndarray, float]:
    """Where ``place`` puts an object on or into *target*: centre (2,) and the height of its
    bottom (m), as the primitive does (a two-slot case fills the slot away from *contents*)."""
    c, s = math.cos(target.yaw_rad), math.sin(target.yaw_rad)
    along_x = np.array([c, s])
    if target.kind is ObjectKind.FUSE_HOLDER:
        dx, _, dz = FUSE_HOLDER_SLOT_FROM_MARKER_M
        return target.position_m[:2] + dx * along_x, float(target.position_m[2]) + dz
    if target.is_container:
        return case_slot_xy(target, contents, held, _MOTION), float(target.position_m[2])
    return target.position_m[:2].copy(), target.top_z_m


def predict(calls: Sequence[Call], markers: MarkerMap, held: str | None = None) -> PredictedWorld:
    """Where every marker is after *calls*, starting from *markers*."""
    world = PredictedWorld.start(markers, held)
    for call in calls:
        world.apply(call)
    return world


def _inside_xy(item: MarkerInfo, box: MarkerInfo) -> bool:
    half = 0.5 * min(size_of(box)[0], size_of(box)[1])
    close = float(np.linalg.norm(item.position_m[:2] - box.position_m[:2])) < half
    return close and float(item.position_m[2]) < box.top_z_m + 0.05


def predict_plan(plan: TaskPlan, markers: MarkerMap) -> PredictedWorld:
    """Where every marker is after *plan*'s calls, from *markers* (the marker map at its
    start; an object the plan starts holding stays in the hand until placed)."""
    calls = REGISTRY.parse_all(list(plan.task_cohesion.task_sequence))
    held = plan.environment_before.held()
    return predict(calls, markers, held.marker_id if held is not None else None)
