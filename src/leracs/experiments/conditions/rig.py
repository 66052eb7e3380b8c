"""The simulated rig of a trial under a condition: every frame perception sees (snapshots
and ``all_update()`` alike) passes through the condition's :meth:`frame` hook.

A trial records its executions only when it keeps its files (``record``): rendering and
encoding the video costs about as much CPU as the simulation (a 2x slower trial)."""

from __future__ import annotations

from leracs.experiments.conditions.base import Condition
from leracs.perception.camera import Frame
from leracs.perception.sim_camera import SimCamera
from leracs.session.recording import RecordingConfig, SimFrameSource
from leracs.session.rig import RigConfig
from leracs.session.sim_rig import SimRig
from leracs.sim.world import World


class ConditionCamera:
    """A simulated camera whose frames the condition changes."""

    def __init__(self, camera: SimCamera, condition: Condition) -> None:
        self.camera = camera
        self.condition = condition
        self.name = camera.name

    def frame(self) -> Frame:
        return self.condition.frame(self.camera.frame())

    def close(self) -> None:
        self.camera.close()


class ConditionRig(SimRig):
    """A :class:`~leracs.session.sim_rig.SimRig` seen through *condition*."""

    def __init__(
        self, world: World, config: RigConfig, condition: Condition, *, markers: str | None = None, record: bool = True
    ) -> None:
        self.condition = condition
        self.record = record
        #: the latest frame perception was given (the snapshot's, after a snapshot)
        self.last_frame: Frame | None = None
        super().__init__(world, config, markers=markers)

    def frame(self) -> Frame:
        self.last_frame = super().frame()
        return self.last_frame

    def camera_view(self, name: str | None = None) -> ConditionCamera:  # type: ignore[override]
        return ConditionCamera(super().camera_view(name), self.condition)

    def recording_source(self, config: RecordingConfig) -> SimFrameSource | None:  # type: ignore[override]
        """The ``front`` camera's video of each execution, or None (no recording) when not recording."""
        return super().recording_source(config) if self.record else None
