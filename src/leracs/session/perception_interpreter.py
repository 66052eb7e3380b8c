"""The offline interpreter (``perception``): markers, colour and depth -> Environment.

It wraps :class:`leracs.perception.describe.SceneDescriber`, remembering the previous
description so that an object whose marker is now covered (a case with a block in it)
stays listed. One instance serves one rig (one table).
"""

from __future__ import annotations

import threading
from collections.abc import Sequence

import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.describe import ObservedObject, SceneDescriber, SceneDescription
from leracs.perception.markers import annotate, no_markers_message
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.scene.environment import Environment
from leracs.session.components import Observation
from leracs.session.rig import Rig


def marker_map(description: SceneDescription) -> MarkerMap:
    """The robot-side marker map (positions m, yaw rad, kind, size) of a description."""
    return {
        key: MarkerInfo(key, np.asarray(o.position_m, float), float(o.yaw_rad), o.kind, tuple(o.size_m))  # type: ignore[arg-type]
        for key, o in description.marker_map().items()
    }


class PerceptionInterpreter:
    name = "perception"

    def __init__(self, describer: SceneDescriber | None = None) -> None:
        self.describer = describer or SceneDescriber()
        self._remembered: Sequence[ObservedObject] = ()
        self._lock = threading.Lock()

    def describe(self, frame: Frame) -> SceneDescription:
        with self._lock:
            description = self.describer.describe(frame, remembered=self._remembered)
            self._remembered = description.objects
            return description

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        description = self.describe(frame)
        notes = [] if description.detections else [no_markers_message(frame)]
        images = {"rgb": frame.rgb, "annotated": annotate(frame.rgb, description.detections)}
        seen = sorted({d.key for d in description.detections})
        return Observation(
            description.environment, marker_map(description), images, frame.camera, self.name, notes, seen
        )

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        from leracs.perception.marker_segmenter import MarkerSegmenter
        from leracs.session.overlay import detection_overlay

        return detection_overlay(frame, environment, MarkerSegmenter(SceneDescriber(self.describer.detector)))
