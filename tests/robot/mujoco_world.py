"""A bare MuJoCo tabletop for testing MujocoRobot without leracs.sim.

franky-sim's FR3 as shipped (no gravity compensation, stock gripper gains), a ``tcp``
site and a ``wrist`` camera on the hand, a table with its top at z = 0, and the blocks and
cases of a Layout as plain boxes. It has only what MujocoRobot needs: model, data, step(n).
"""

from __future__ import annotations

from pathlib import Path

import franky_sim
import mujoco
import numpy as np

from leracs.scene.layout import Layout, ObjectKind, ObjectSpec

CASE_WALL_M = 0.006


def _add_object(spec: mujoco.MjSpec, obj: ObjectSpec) -> None:
    sx, sy, sz = obj.size_m
    x, y, z = obj.position_m
    quat = [np.cos(obj.yaw_rad / 2), 0.0, 0.0, np.sin(obj.yaw_rad / 2)]
    body = spec.worldbody.add_body(name=f"obj_{obj.name}_{obj.marker_id}", pos=[x, y, z + sz / 2], quat=quat)
    body.add_freejoint()
    box = mujoco.mjtGeom.mjGEOM_BOX
    if obj.kind is ObjectKind.CASE:
        w = CASE_WALL_M
        parts = (
            ((0, 0, -sz / 2 + w / 2), (sx / 2, sy / 2, w / 2)),
            ((sx / 2 - w / 2, 0, 0), (w / 2, sy / 2, sz / 2)),
            ((-sx / 2 + w / 2, 0, 0), (w / 2, sy / 2, sz / 2)),
            ((0, sy / 2 - w / 2, 0), (sx / 2, w / 2, sz / 2)),
            ((0, -sy / 2 + w / 2, 0), (sx / 2, w / 2, sz / 2)),
        )
        for pos, half in parts:
            body.add_geom(type=box, pos=list(pos), size=list(half), mass=0.1, rgba=[0.2, 0.2, 0.8, 1])
    else:
        body.add_geom(type=box, size=[sx / 2, sy / 2, sz / 2], mass=0.08, condim=4, rgba=[0.8, 0.1, 0.1, 1])


class MinimalWorld:
    """model, data and step(n) of a bare tabletop built from *layout*."""

    def __init__(self, layout: Layout) -> None:
        assets = Path(franky_sim.__file__).parent / "assets"
        spec = mujoco.MjSpec.from_file(str(assets / "fr3.xml"))
        spec.meshdir = str(assets / "meshes")
        spec.option.timestep = 0.002
        hand = spec.body("hand")
        hand.add_site(name="tcp", pos=[0.0, 0.0, 0.1034])
        # MuJoCo cameras look along their -z: turn it onto the hand's approach axis (+z).
        hand.add_camera(name="wrist", pos=[0.06, 0.0, 0.04], quat=[0.0, 1.0, 0.0, 0.0], fovy=60.0)
        spec.worldbody.add_geom(
            name="table",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.7, 0.8, 0.02],
            pos=[0.35, 0.0, -0.02],
        )
        for obj in layout.objects:
            _add_object(spec, obj)
        self.layout = layout
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        key = self.model.key("home").id
        self.data.qpos[:9] = self.model.key_qpos[key][:9]
        self.data.ctrl[:] = self.model.key_ctrl[key]
        mujoco.mj_forward(self.model, self.data)

    def step(self, n: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep=n)

    def object_position_m(self, spec: ObjectSpec) -> np.ndarray:
        return np.array(self.data.body(f"obj_{spec.name}_{spec.marker_id}").xpos)
