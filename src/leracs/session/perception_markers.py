"""A marker source that looks through the camera: what ``all_update()`` reads during execution.

Each call takes a frame (the rig moves a wrist camera to its low camera state first) and
describes it with perception; markers not seen keep their stored positions in the
executor's map (:meth:`leracs.robot.context.ExecutionContext.update_markers`).
"""

from __future__ import annotations

from collections.abc import Callable

from leracs.perception.camera import Frame
from leracs.perception.describe import SceneDescriber
from leracs.robot.markers import MarkerMap
from leracs.session.perception_interpreter import marker_map


class PerceptionMarkers:
    def __init__(self, frame: Callable[[], Frame], describer: SceneDescriber | None = None) -> None:
        self._frame = frame
        self.describer = describer or SceneDescriber()

    def markers(self) -> MarkerMap:
        return marker_map(self.describer.describe(self._frame()))
