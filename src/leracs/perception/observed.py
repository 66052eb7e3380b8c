"""What perception reports: observed objects (each with its :class:`Footprint`), scene
descriptions, and the per-frame view (image, colour classes, world points) the
describers read from."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from leracs.perception.camera import Frame, project
from leracs.perception.markers import MarkerDetection
from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment
from leracs.scene.footprint import Footprint
from leracs.scene.layout import MARKER_SIZE_M, ObjectKind

TABLE = Entity(name="table")
FLOOR = Entity(name="floor")
FUSE_RAIL = Entity(name="fuse_rail")
BUS_BARS = Entity(name="bus_bars")
#: Edge of a marker plate (black square and white quiet zone), m.
MARKER_PLATE_M = MARKER_SIZE_M * 8.0 / 6.0


@dataclass(frozen=True)
class ObservedObject:
    """One object as perception sees it.

    position_m: (3,) the marker centre (world, m), or for an unmarked fixture the centre
    of its top; yaw_rad: the object's x axis about world z; footprint: its box;
    seen: False when kept from an earlier description because no frame shows it now;
    camera: the camera of the frame it was read from; colour_confidence: the share of
    the object's pixels that voted for its colour.
    """

    entity: Entity
    kind: ObjectKind
    colour: str | None
    position_m: np.ndarray
    yaw_rad: float
    footprint: Footprint
    state: State
    seen: bool = True
    opening_m: float | None = None
    height_residual_m: float = 0.0
    camera: str = ""
    colour_confidence: float = 1.0

    @property
    def marker_id(self) -> str | None:
        return self.entity.marker_id

    @property
    def size_m(self) -> tuple[float, float, float]:
        return self.footprint.size_m

    @property
    def top_z_m(self) -> float:
        return self.footprint.top_z_m


@dataclass(frozen=True)
class SceneDescription:
    """What the frames show: the objects, the markers of the first frame (pixel corners
    in that frame) and those of each further frame, in frame order, and the unknown
    obstacles (unmarked things standing on the table, seen in depth; see
    :mod:`leracs.perception.obstacles`)."""

    objects: tuple[ObservedObject, ...]
    detections: tuple[MarkerDetection, ...] = field(default=())
    more_detections: tuple[tuple[MarkerDetection, ...], ...] = field(default=())
    obstacles: tuple[Footprint, ...] = field(default=())

    @property
    def seen_ids(self) -> list[str]:
        """Ids of the markers detected in any frame, by number."""
        found = {d.key for d in self.detections} | {d.key for more in self.more_detections for d in more}
        return sorted(found, key=int)

    @property
    def environment(self) -> Environment:
        """The thesis-format Environment: table on the floor, each object with its state."""
        return Environment(
            assets=[TABLE, FLOOR],
            asset_states={str(TABLE): State.on(FLOOR)},
            objects=[o.entity for o in self.objects],
            object_states={str(o.entity): o.state for o in self.objects},
        )

    def marker_map(self) -> dict[str, ObservedObject]:
        """Marked objects by marker id. Each has ``marker_id``, ``position_m`` (3,),
        ``yaw_rad``, ``kind`` and ``size_m``: what a robot-side marker source needs."""
        return {o.entity.marker_id: o for o in self.objects if o.entity.marker_id is not None}

    def by_marker(self, marker_id: str | int) -> ObservedObject | None:
        return self.marker_map().get(str(marker_id))


@dataclass
class View:
    """One frame with its colour classes, world points (H, W, 3) or None, the
    white-balanced image colours are read from, and the CIELAB colour (3,) of the table
    in it (None when no colour fills enough of the image)."""

    frame: Frame
    classes: np.ndarray
    points: np.ndarray | None
    balanced: np.ndarray | None = None
    background_lab: np.ndarray | None = None

    def roi(self, corners_world: np.ndarray, pad_px: int = 2) -> tuple[slice, slice] | None:
        uv = project(corners_world, self.frame.K, self.frame.T_world_camera)
        uv = uv[np.all(np.isfinite(uv), axis=1)]
        if len(uv) == 0:
            return None
        h, w = self.classes.shape
        x0 = int(max(0, math.floor(uv[:, 0].min()) - pad_px))
        x1 = int(min(w, math.ceil(uv[:, 0].max()) + pad_px + 1))
        y0 = int(max(0, math.floor(uv[:, 1].min()) - pad_px))
        y1 = int(min(h, math.ceil(uv[:, 1].max()) + pad_px + 1))
        if x1 <= x0 or y1 <= y0:
            return None
        return slice(y0, y1), slice(x0, x1)


def box_corners(centre_xy: np.ndarray, yaw: float, half_x: float, half_y: float, z0: float, z1: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    out = []
    for dx in (-half_x, half_x):
        for dy in (-half_y, half_y):
            for z in (z0, z1):
                out.append([centre_xy[0] + c * dx - s * dy, centre_xy[1] + s * dx + c * dy, z])
    return np.asarray(out)


def plate_mask(d: MarkerDetection, shape: tuple[int, int], scale: float = 8.0 / 6.0, grow_px: int = 1) -> np.ndarray:
    quad = d.centre_px + scale * (d.corners_px - d.centre_px)
    mask: np.ndarray = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(quad).astype(np.int32), 1)
    if grow_px > 0:
        mask = np.asarray(cv2.dilate(mask, np.ones((2 * grow_px + 1, 2 * grow_px + 1), np.uint8)))
    return mask.astype(bool)

