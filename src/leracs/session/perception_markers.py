"""A marker source that looks through the camera: what ``all_update()`` reads during execution.

Each call takes a frame (the rig moves a wrist camera to its low camera state first) and
describes it with perception; markers not seen keep their stored positions in the
executor's map (:meth:`leracs.robot.context.ExecutionContext.update_markers`). The
objects read on one call are expected on the next (see
:meth:`leracs.perception.describe.SceneDescriber.describe_views`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from leracs.perception.camera import Frame
from leracs.perception.describe import SceneDescriber
from leracs.perception.observed import ObservedObject
from leracs.robot.markers import MarkerMap
from leracs.session.perception_interpreter import marker_map


class PerceptionMarkers:
    def __init__(self, frame: Callable[[], Frame], describer: SceneDescriber | None = None) -> None:
        self._frame = frame
        self.describer = describer or SceneDescriber()
        #: The objects the last look read (the session's snapshot before the first call).
        self.read: Sequence[ObservedObject] = ()

    def markers(self) -> MarkerMap:
        description = self.describer.describe(self._frame(), expected=self.read)
        self.read = description.objects
        return marker_map(description)
