"""A render-only copy of a simulated world for the live view and recordings.

The FR3's visual meshes are 370 000 vertices, about 99% of the scene, and a CPU renderer
(Mesa's llvmpipe) spends its time on them whatever the image size: 160x120 costs as much
as 640x480. Its collision shapes, which franky-sim's model carries beside them (group 3),
are 3 400 vertices. :class:`LightScene` draws each robot body that has collision shapes
with those shapes instead (in the FR3's white), and every other geom as it is (objects,
markers, table), which renders about 4x faster. It also draws a finite ground plane as a
thin box of the same extent: llvmpipe fills a plane (drawn as a grid for its lighting)
about 3 ms slower per 480x360 frame, and from above the two look the same (measured on
the complex setting's front camera, 2 cores: 16.8 ms a frame before, 13.9 after).
``detail="full"`` keeps the visual meshes and the plane.

A LightScene has its own model copy, data and OpenGL context, made by the first render in
the thread that renders; it takes joint positions copied from the world (``qpos``), so the
world itself is never touched outside the rig's thread.
"""

from __future__ import annotations

import copy
from typing import Any

import mujoco
import numpy as np

from leracs.sim.render import OffscreenRenderer

VISUAL_GROUP, COLLISION_GROUP, HIDDEN_GROUP, SHOWN_GROUP = 2, 3, 5, 1
#: Colour of the robot's collision shapes when they stand in for its visual meshes.
ROBOT_RGBA = (0.88, 0.88, 0.9, 1.0)
DETAILS = ("light", "full")


def lighten(model: mujoco.MjModel) -> int:
    """Swap, in *model*, the visual meshes of every body that has collision shapes for those
    shapes; returns how many mesh vertices no longer need drawing."""
    has_collision = {int(model.geom_bodyid[g]) for g in range(model.ngeom) if model.geom_group[g] == COLLISION_GROUP}
    saved = 0
    for g in range(model.ngeom):
        body = int(model.geom_bodyid[g])
        if body not in has_collision:
            continue
        if model.geom_group[g] == VISUAL_GROUP and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            model.geom_group[g] = HIDDEN_GROUP
            saved += int(model.mesh_vertnum[model.geom_dataid[g]])
        elif model.geom_group[g] == COLLISION_GROUP:
            model.geom_group[g] = SHOWN_GROUP
            model.geom_rgba[g] = ROBOT_RGBA
            model.geom_matid[g] = -1
    flatten_planes(model)
    return saved


def flatten_planes(model: mujoco.MjModel) -> int:
    """Turn, in a render-only *model*, every finite plane into a 1 mm box of its extent (the
    top face where the plane was); returns how many. Infinite planes (size 0) stay."""
    changed = 0
    for g in range(model.ngeom):
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        half_x, half_y = float(model.geom_size[g][0]), float(model.geom_size[g][1])
        if half_x <= 0 or half_y <= 0:
            continue
        model.geom_type[g] = mujoco.mjtGeom.mjGEOM_BOX
        model.geom_size[g] = (half_x, half_y, 0.0005)
        # Lower the box by its half height along the plane's normal (the geom's z axis).
        z_axis = np.empty(9)
        mujoco.mju_quat2Mat(z_axis, model.geom_quat[g])
        model.geom_pos[g] -= 0.0005 * z_axis.reshape(3, 3)[:, 2]
        changed += 1
    return changed


class LightScene:
    """Renders a world's cameras from copied joint positions (see the module docstring)."""

    def __init__(self, world: Any, width: int, height: int, detail: str = "light") -> None:
        if detail not in DETAILS:
            raise ValueError(f"unknown detail {detail!r}; choose one of: {', '.join(DETAILS)}")
        self.model = copy.copy(world.model)
        if detail == "light":
            lighten(self.model)
        self.data = mujoco.MjData(self.model)
        self.width, self.height = width, height
        self.cameras: tuple[str, ...] = tuple(world.camera_names)
        self._renderer: OffscreenRenderer | None = None

    def render(self, qpos: np.ndarray, camera: str) -> np.ndarray:
        """RGB (H, W, 3) uint8 of *camera* with the joints at *qpos*."""
        if self._renderer is None:
            self._renderer = OffscreenRenderer(self.model, self.width, self.height)
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)
        return self._renderer.render(self.data, int(self.model.camera(camera).id), "rgb")

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
