"""The offline interpreter (``perception``): markers, colour and depth -> Environment.

It wraps :class:`leracs.perception.describe.SceneDescriber`, remembering the previous
description so that an object whose marker is now covered (a case with a block in it)
stays listed. One instance serves one rig (one table).

Where the rig can render its other cameras as they stand (the simulated rig's
``camera_view``), a snapshot is described from the snapshot camera's frame together with
a frame from each of :data:`FUSED_CAMERAS`: a marker cut by the edge of the wrist image,
or hidden in one view under a block, is read from the other, so every object on the table
is found. The first frame stays the one the user sees; each further one is shown as
``annotated_<camera>``.

With ``survey`` (the default), a snapshot also looks from the rig's survey poses (the
wrist camera moved to either side of the low camera state, :meth:`Rig.survey`): an
object outside the view from the low camera state, near the table's edge or the reach
limit, is found there instead of being left for the user to report. A later look (after
an execution) surveys only when a marker seen last time is not seen again and no marker
now seen stands on or in its object (then another view would not show it either); the
survey's frames join the description only where they show a marker the first frames do
not. They are shown as ``annotated_wrist_1``, ``annotated_wrist_2``, ...
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from leracs.errors import LeracsError
from leracs.perception.camera import Camera, Frame, undistorted
from leracs.perception.describe import ObservedObject, SceneDescriber, SceneDescription
from leracs.perception.locate import locate_box
from leracs.perception.markers import annotate, no_markers_message
from leracs.perception.observed import TABLE
from leracs.robot.markers import MarkerInfo, MarkerMap, unmarked_obstacle
from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment
from leracs.session.components import Observation
from leracs.session.rig import Rig

#: Cameras whose frames join the snapshot camera's, where the rig has them.
FUSED_CAMERAS = ("wrist", "top")
#: How much higher (m) than a missing marker a seen one must be to stand on or in it.
_ABOVE_M = 0.01
#: How far (m, in x and y) a marker may stand from the one below it to rest on its object.
_ON_XY_M = 0.035


@runtime_checkable
class ViewingRig(Protocol):
    """A rig that renders any of its cameras without moving the arm (the simulated rig)."""

    @property
    def cameras(self) -> tuple[str, ...]: ...

    def camera_view(self, name: str | None = None) -> Camera: ...


def _beneath_seen(missing: ObservedObject, objects: Sequence[ObservedObject]) -> bool:
    """Whether a marker now seen stands higher within *missing*'s footprint: something was
    put on it or into it, so another view would not show it either."""
    return any(
        o.seen
        and o.entity != missing.entity
        and float(o.position_m[2]) > float(missing.position_m[2]) + _ABOVE_M
        and missing.footprint.contains_xy(o.position_m)
        for o in objects
    )


def _needs_survey(remembered: Sequence[ObservedObject], description: SceneDescription) -> bool:
    """Always on the first look; later, when a marker seen last time is not seen again and
    no marker now seen stands on or in it (a marker moved out of view, or the view's edge
    cut it)."""
    before = [o for o in remembered if o.seen and o.entity.marker_id is not None]
    if not before:
        return True
    seen = set(description.seen_ids)
    return any(o.entity.marker_id not in seen and not _beneath_seen(o, description.objects) for o in before)


def _image_name(images: dict[str, np.ndarray], camera: str, first: str) -> str:
    """``annotated_<camera>``, numbered where that camera (*first*: the snapshot's) gave an image already."""
    if camera != first and f"annotated_{camera}" not in images:
        return f"annotated_{camera}"
    n = 1
    while f"annotated_{camera}_{n}" in images:
        n += 1
    return f"annotated_{camera}_{n}"


def marker_map(description: SceneDescription) -> MarkerMap:
    """The robot-side marker map (positions m, yaw rad, kind, size) of a description, with
    its unknown obstacles as entries without a kind (``obstacle_1``, ...; see
    :func:`leracs.robot.markers.unmarked_obstacle`)."""
    out: MarkerMap = {
        key: MarkerInfo(key, np.asarray(o.position_m, float), float(o.yaw_rad), o.kind, tuple(o.size_m))  # type: ignore[arg-type]
        for key, o in description.marker_map().items()
    }
    for i, f in enumerate(description.obstacles, start=1):
        info = unmarked_obstacle(i, f.centre_xy_m, f.yaw_rad, f.size_m)
        out[info.marker_id] = info
    return out


def hand_is_empty(rig: Rig) -> bool:
    """The rig's gripper measures no grasp (False where the rig has no arm to ask)."""
    gripper_state = getattr(getattr(rig, "robot", None), "gripper_state", None)
    if not callable(gripper_state):
        return False
    try:
        return not gripper_state().is_grasped
    except LeracsError:
        return False


def not_in_an_empty_hand(environment: Environment, markers: MarkerMap) -> Environment:
    """*environment* where the gripper measures no grasp: an object the cameras see resting
    on nothing (``inside_hand()``) stands on what it is over, an object whose marker is
    lower and within a block's half-width of its own (its support's marker is hidden),
    or else on the table. The gripper's width, not the picture, says what the hand holds."""
    changes: dict[Entity, State] = {}
    for obj in environment.objects:
        state = environment.object_states.get(str(obj))
        if state is None or state.kind is not StateKind.INSIDE_HAND:
            continue
        own = markers.get(obj.marker_id) if obj.marker_id is not None else None
        below = []
        if own is not None:
            for other in environment.objects:
                info = markers.get(other.marker_id) if other.marker_id is not None else None
                if info is None or other == obj or info.position_m[2] > own.position_m[2] - _ABOVE_M:
                    continue
                if np.all(np.abs(info.position_m[:2] - own.position_m[:2]) <= _ON_XY_M):
                    below.append((float(info.position_m[2]), other, info.is_container))
        if not below:
            changes[obj] = State.on(TABLE)
            continue
        _, support, container = max(below, key=lambda found: found[0])
        changes[obj] = State.inside(support) if container else State.on(support)
    return environment.with_states(changes)


class PerceptionInterpreter:
    """*fused_cameras*: the cameras to look through as well, where the rig can (see the
    module docstring); ``()`` describes the snapshot frame alone. *survey*: look from the
    rig's survey poses as well."""

    name = "perception"

    def __init__(
        self,
        describer: SceneDescriber | None = None,
        *,
        fused_cameras: Sequence[str] = FUSED_CAMERAS,
        survey: bool = True,
    ) -> None:
        self.describer = describer or SceneDescriber()
        self.fused_cameras = tuple(fused_cameras)
        self.survey = survey
        self._remembered: Sequence[ObservedObject] = ()
        self._frames: list[Frame] = []
        self._lock = threading.Lock()

    @property
    def remembered(self) -> Sequence[ObservedObject]:
        """The objects of the last look (empty before the first)."""
        return self._remembered

    def describe(self, frame: Frame, more: Sequence[Frame] = ()) -> SceneDescription:
        """Describe *frame* (and *more* frames of the same moment) against what was seen last."""
        with self._lock:
            description = self.describer.describe_views([frame, *more], remembered=self._remembered)
            self._remembered = description.objects
            return description

    def more_frames(self, frame: Frame, rig: Rig) -> list[Frame]:
        """Frames of the fused cameras other than *frame*'s, where *rig* can render them."""
        if not isinstance(rig, ViewingRig):
            return []
        names = [c for c in self.fused_cameras if c != frame.camera and c in rig.cameras]
        return [rig.camera_view(name).frame() for name in names]

    def observe(self, frame: Frame, rig: Rig) -> Observation:
        more = self.more_frames(frame, rig)
        with self._lock:
            remembered = self._remembered
            description = self.describer.describe_views([frame, *more], remembered=remembered)
            extra: list[Frame] = []
            used = False
            if self.survey and _needs_survey(remembered, description):
                extra = rig.survey()
                found = [self.describer.detector.detect(undistorted(f)) for f in extra]
                if {d.key for ds in found for d in ds} - set(description.seen_ids):
                    per_frame = [description.detections, *description.more_detections, *found]
                    more, used = more + extra, True
                    description = self.describer.describe_views([frame, *more], per_frame, remembered=remembered)
            self._remembered = description.objects
            self._frames = [frame, *more] if used else [frame, *more, *extra]
        notes = [] if description.seen_ids else [no_markers_message(frame)]
        markers = marker_map(description)
        environment = description.environment
        if environment.held() is not None and hand_is_empty(rig):
            environment = not_in_an_empty_hand(environment, markers)
        images = {"rgb": frame.rgb, "annotated": annotate(frame.rgb, description.detections)}
        for other, detections in zip(more, description.more_detections, strict=True):
            images[_image_name(images, other.camera, frame.camera)] = annotate(other.rgb, detections)
        return Observation(
            environment,
            markers,
            images,
            frame.camera,
            self.name,
            notes,
            description.seen_ids,
        )

    def locate_covered(self, estimates: MarkerMap, environment: Environment) -> MarkerMap:
        """*estimates* of covered case markers (see
        :func:`leracs.session.marker_json.markers_beneath`) moved to where the last
        snapshot's frames show the case by its colour; others as given."""
        out = dict(estimates)
        for key, info in estimates.items():
            entity = environment.by_marker(key)
            if not info.is_container or entity is None or entity.colour is None or info.size_m is None:
                continue
            found = locate_box(self._frames, entity.colour, info.position_m[:2], info.size_m)
            if found is not None:
                position_m = np.array([*found.centre_xy_m, info.position_m[2]])
                out[key] = MarkerInfo(key, position_m, found.yaw_rad, info.kind, info.size_m)
        return out

    def detect(self, frame: Frame, environment: Environment) -> np.ndarray:
        from leracs.perception.marker_segmenter import MarkerSegmenter
        from leracs.session.overlay import detection_overlay

        return detection_overlay(frame, environment, MarkerSegmenter(SceneDescriber(self.describer.detector)))
