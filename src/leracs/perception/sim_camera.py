"""A camera of the simulated world (:class:`leracs.sim.World`): rgb and depth renders with
the camera's intrinsics and its current pose (the wrist camera moves with the arm)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.errors import CameraError

if TYPE_CHECKING:
    from leracs.sim.world import World


class SimCamera:
    """Camera *camera* (``wrist``, ``top`` or ``front``) of *world* at width x height px."""

    def __init__(
        self, world: World, camera: str = "top", *, width: int = 640, height: int = 480, depth: bool = True
    ) -> None:
        if camera not in world.camera_names:
            raise CameraError(f"unknown camera {camera!r}; choose one of: {', '.join(world.camera_names)}")
        self.world = world
        self.name = camera
        self.width, self.height = width, height
        self.with_depth = depth

    def frame(self) -> Frame:
        rgb = self.world.render(self.name, "rgb", self.width, self.height)
        depth = self.world.render(self.name, "depth", self.width, self.height) if self.with_depth else None
        return Frame(
            rgb=np.ascontiguousarray(rgb),
            depth=None if depth is None else np.asarray(depth, np.float32),
            K=self.world.camera_intrinsics(self.name, self.width, self.height),
            T_world_camera=self.world.T_world_camera(self.name),
            camera=self.name,
        )

    def segmentation(self) -> np.ndarray:
        """The simulator's ground-truth segmentation (H, W) int32 of this view."""
        return np.asarray(self.world.render(self.name, "segmentation", self.width, self.height))

    def close(self) -> None:
        """The world belongs to the caller; nothing to free here."""
