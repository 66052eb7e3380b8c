"""One look at the table: markers -> scene description -> grounded masks, with timings.

This is what ``leracs detect`` and the benchmark run; the robot's all_update() can use
:func:`marker_readings` of a :class:`Perception` as its marker source.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from leracs.perception.camera import Camera, Frame, undistorted
from leracs.perception.catalogue import Catalogue, packaged_catalogue
from leracs.perception.describe import ObservedObject, SceneDescriber, SceneDescription
from leracs.perception.markers import MarkerDetection, MarkerDetector, annotate, no_markers_message
from leracs.perception.segmenter import Segment, Segmenter, overlay
from leracs.perception.table_frame import camera_positions, table_from_camera
from leracs.scene.entities import Entity
from leracs.scene.environment import Environment

if TYPE_CHECKING:
    from leracs.sim.world import World


@dataclass(frozen=True)
class Perception:
    """The result of one frame: detections, description, segments, and ms per stage."""

    frame: Frame
    detections: tuple[MarkerDetection, ...]
    description: SceneDescription
    segments: tuple[Segment, ...]
    timings_ms: dict[str, float] = field(default_factory=dict)
    #: For a frame with no camera pose: the table frame it was described in, else None.
    T_table_camera: np.ndarray | None = None

    @property
    def environment(self) -> Environment:
        return self.description.environment

    @property
    def labels(self) -> list[str]:
        return [str(o) for o in self.environment.objects]

    def annotated(self) -> np.ndarray:
        """The frame with marker outlines, ids and world positions drawn (H, W, 3)."""
        return annotate(self.frame.rgb, self.detections)

    def segmented(self) -> np.ndarray:
        """The frame with the grounded masks, boxes, labels and scores drawn (H, W, 3)."""
        return overlay(self.frame.rgb, self.segments)

    def message(self) -> str | None:
        """A one-line note for the user when the frame shows no marker, else None."""
        return None if self.detections else no_markers_message(self.frame)

    def marker_table(self) -> list[tuple[str, float, float, float]]:
        """(id, x, y, z) in metres, one row per detected marker, by id: world frame, or the
        camera frame for a frame with no camera pose."""
        rows = {d.key: d for d in self.detections}
        out = []
        for key, d in sorted(rows.items(), key=lambda kv: int(kv[0])):
            p = d.position_m if self.T_table_camera is None else camera_positions(d.position_m, self.T_table_camera)[0]
            out.append((key, float(p[0]), float(p[1]), float(p[2])))
        return out


def perceive(
    frame: Frame,
    *,
    detector: MarkerDetector | None = None,
    segmenter: Segmenter | None = None,
    labels: Sequence[str] | None = None,
    remembered: Sequence[ObservedObject] = (),
    catalogue: Catalogue | None = None,
) -> Perception:
    """Detect, describe and ground *frame*; labels default to the described objects.

    *catalogue*: the objects to expect (default: the thesis's). A frame with no camera
    pose (``has_pose`` False) is described in a table frame found from the markers
    (:mod:`leracs.perception.table_frame`); :attr:`Perception.T_table_camera` says which."""
    from leracs.perception.marker_segmenter import MarkerSegmenter

    detector = detector or MarkerDetector()
    t0 = time.perf_counter()
    frame = undistorted(frame)
    detections = detector.detect(frame)
    T_table_camera = None
    if not frame.has_pose:
        T_table_camera = table_from_camera(detections, catalogue or packaged_catalogue())
        if T_table_camera is not None:
            frame = replace(frame, T_world_camera=np.linalg.inv(T_table_camera))
            detections = detector.detect(frame)
    t1 = time.perf_counter()
    description = SceneDescriber(detector, catalogue).describe(frame, detections, remembered=remembered)
    t2 = time.perf_counter()
    wanted = list(labels) if labels is not None else [str(o.entity) for o in description.objects if o.seen]
    chosen = segmenter or MarkerSegmenter(SceneDescriber(detector))
    if isinstance(chosen, MarkerSegmenter):
        segments = chosen.segment(frame, wanted, description)
    else:
        segments = chosen.segment(frame, wanted)
    t3 = time.perf_counter()
    timings = {"detect_ms": 1e3 * (t1 - t0), "describe_ms": 1e3 * (t2 - t1), "segment_ms": 1e3 * (t3 - t2)}
    return Perception(frame, tuple(detections), description, tuple(segments), timings, T_table_camera)


def perceive_camera(camera: Camera, **options: object) -> Perception:
    """:func:`perceive` on the next frame of *camera*."""
    return perceive(camera.frame(), **options)  # type: ignore[arg-type]


def marker_readings(description: SceneDescription) -> dict[str, ObservedObject]:
    """Per marker id: ``position_m`` (3,) m, ``yaw_rad``, ``kind`` and ``size_m`` of the
    object it is on (what a robot-side MarkerSource wraps into its MarkerInfo)."""
    return description.marker_map()


def world_entities(world: World) -> dict[int, Entity]:
    """Segmentation id -> Entity of the simulator's objects."""
    by_name: dict[str, Entity] = {}
    for spec in world.layout.objects:
        key = spec.name if spec.marker_id is None else f"{spec.name}_{spec.marker_id}"
        by_name[key] = spec.entity
    return {i: by_name[name] for i, name in world.segmentation_names().items() if name in by_name}
