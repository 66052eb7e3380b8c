"""The Environment and the marker positions as the simulation state has them.

States follow from geometry (DESIGN.md §2, thesis state list), checked in this order:

* a fuse holder is ``open()`` when its drawer is pulled out by DRAWER_OPEN_M or more,
  else ``closed()``;
* ``inside_hand()``: the object sits between the finger pads, the fingers are closed on
  it, and it rests on nothing (lifted);
* ``inside_something(<c>)``: its centre lies over the interior of container *c* (a case
  or a drawer's compartment) and its bottom below *c*'s rim;
* ``on_something(<x>)``: its bottom lies on *x*'s top (within 1 cm) with its centre over
  *x*'s footprint; the bus bars count as part of the fuse rail, as the thesis writes;
* ``on_something(<table>)`` otherwise.
"""

from __future__ import annotations

import mujoco
import numpy as np

from leracs.scene.entities import Entity, State
from leracs.scene.environment import Environment
from leracs.scene.layout import ObjectKind
from leracs.sim.arm import FINGER_JOINTS, TCP_SITE
from leracs.sim.markers import MARKER_PLATE_THICKNESS_M
from leracs.sim.objects import DRAWER_OPEN_M, BuiltObject

TABLE = Entity(name="table")
FLOOR = Entity(name="floor")
#: How close (m) a bottom must be to a top to rest on it.
REST_TOLERANCE_M = 0.01
#: How far (m) a centre may lie outside a support's footprint and still rest on it.
FOOTPRINT_MARGIN_M = 0.005
#: The TCP-frame box (m) the centre of a held object lies in (x across the fingers,
#: y along the closing direction).
HELD_BOX_M = (0.03, 0.025)
#: Slack (m) between the finger gap and the object's width when the fingers hold it.
GRIP_SLACK_M = 0.006


class GroundTruth:
    """Reads states and marker poses from the MjData of one built model."""

    def __init__(self, model: mujoco.MjModel, objects: tuple[BuiltObject, ...]) -> None:
        self._model = model
        self._objects = objects
        self._body = [model.body(o.body).id for o in objects]
        self._qadr = [-1 if o.joint is None else int(model.jnt_qposadr[model.joint(o.joint).id]) for o in objects]
        self._marker_geom = [-1 if o.marker_geom is None else model.geom(o.marker_geom).id for o in objects]
        self._tcp = model.site(TCP_SITE).id
        self._fingers = [int(model.jnt_qposadr[model.joint(j).id]) for j in FINGER_JOINTS]
        self._rail = next((i for i, o in enumerate(objects) if o.spec.kind is ObjectKind.FUSE_RAIL), None)

    # ---- poses ---------------------------------------------------------------------
    def _pose(self, data: mujoco.MjData, i: int) -> tuple[np.ndarray, np.ndarray]:
        b = self._body[i]
        return data.xpos[b].copy(), data.xmat[b].reshape(3, 3).copy()

    def _z_extent(self, data: mujoco.MjData, i: int) -> tuple[float, float]:
        """Lowest and highest z (m) of object *i*'s outer box."""
        centre, rot = self._pose(data, i)
        reach = float(np.abs(rot[2, :]) @ np.asarray(self._objects[i].half_size_m))
        return float(centre[2]) - reach, float(centre[2]) + reach

    def _local(self, data: mujoco.MjData, i: int, point: np.ndarray) -> np.ndarray:
        centre, rot = self._pose(data, i)
        return rot.T @ (point - centre)

    def drawer_opening_m(self, data: mujoco.MjData, i: int) -> float:
        adr = self._qadr[i]
        if self._objects[i].spec.kind is not ObjectKind.FUSE_HOLDER or adr < 0:
            raise ValueError(f"{self._objects[i].body} is not a drawer")
        return max(0.0, float(data.qpos[adr]))

    # ---- states --------------------------------------------------------------------
    def environment(self, data: mujoco.MjData) -> Environment:
        """The thesis-format Environment of the current state (kinematics refreshed)."""
        mujoco.mj_kinematics(self._model, data)
        objects = [o.spec.entity for o in self._objects]
        states = {str(o.spec.entity): str(self.state(data, i)) for i, o in enumerate(self._objects)}
        return Environment(
            assets=[TABLE, FLOOR],
            asset_states={str(TABLE): State.on(FLOOR)},
            objects=objects,
            object_states=states,
        )

    def state(self, data: mujoco.MjData, i: int) -> State:
        """State of object *i*; call after mj_kinematics."""
        spec = self._objects[i].spec
        if spec.kind is ObjectKind.FUSE_HOLDER:
            opened = self.drawer_opening_m(data, i) >= DRAWER_OPEN_M - 1e-9
            return State.parse("open()" if opened else "closed()")
        container = self._container_of(data, i)
        support = self._support_of(data, i)
        resting = container is not None and self._rests_in(data, i, container)
        resting = resting or support is not None or self._z_extent(data, i)[0] < REST_TOLERANCE_M
        if not resting and self._held(data, i):
            return State.held()
        if container is not None:
            return State.inside(self._objects[container].spec.entity)
        if support is not None:
            return State.on(self._objects[self._rail_part(support)].spec.entity)
        return State.on(TABLE)

    def _rail_part(self, j: int) -> int:
        """The bus bars rest on the rail and count as part of it."""
        if self._objects[j].spec.kind is ObjectKind.BUS_BARS and self._rail is not None:
            return self._rail
        return j

    def _container_of(self, data: mujoco.MjData, i: int) -> int | None:
        # The footprint centre at the object's lowest point: a tall block standing in a
        # case has its centre above the rim but its bottom inside.
        centre, _ = self._pose(data, i)
        bottom = np.array([centre[0], centre[1], self._z_extent(data, i)[0] + REST_TOLERANCE_M])
        for j, other in enumerate(self._objects):
            interior = other.interior
            if j == i or interior is None:
                continue
            local = self._local(data, j, bottom)
            dx, dy = local[0] - interior.centre_xy_m[0], local[1] - interior.centre_xy_m[1]
            if abs(dx) <= interior.half_xy_m[0] and abs(dy) <= interior.half_xy_m[1] and local[2] < interior.rim_z_m:
                return j
        return None

    def _rests_in(self, data: mujoco.MjData, i: int, j: int) -> bool:
        """Whether object *i* lies on the floor of container *j* (or on what lies there)."""
        interior = self._objects[j].interior
        assert interior is not None
        centre, rot = self._pose(data, j)
        floor_z = float((centre + rot @ np.array([0.0, 0.0, interior.floor_z_m]))[2])
        return self._z_extent(data, i)[0] < floor_z + REST_TOLERANCE_M

    def _support_of(self, data: mujoco.MjData, i: int) -> int | None:
        """The object whose top object *i* rests on, if any (the highest such)."""
        bottom = self._z_extent(data, i)[0]
        centre, _ = self._pose(data, i)
        best: tuple[float, int] | None = None
        for j, other in enumerate(self._objects):
            if j == i:
                continue
            top = self._z_extent(data, j)[1]
            if abs(bottom - top) > REST_TOLERANCE_M:
                continue
            local = self._local(data, j, centre)
            hx, hy, _ = (h + FOOTPRINT_MARGIN_M for h in other.half_size_m)
            over = abs(local[0]) <= hx and abs(local[1]) <= hy
            if over and (best is None or top > best[0]):
                best = (top, j)
        return None if best is None else best[1]

    def _held(self, data: mujoco.MjData, i: int) -> bool:
        spec = self._objects[i].spec
        if not spec.kind.graspable:
            return False
        tcp = data.site_xpos[self._tcp]
        tcp_rot = data.site_xmat[self._tcp].reshape(3, 3)
        centre, rot = self._pose(data, i)
        local = tcp_rot.T @ (centre - tcp)
        half = np.asarray(self._objects[i].half_size_m)
        if abs(local[0]) > HELD_BOX_M[0] or abs(local[1]) > HELD_BOX_M[1]:
            return False
        if abs(local[2]) > float(np.abs(rot.T @ tcp_rot[:, 2]) @ half) + 0.01:
            return False
        width = 2.0 * float(np.abs(rot.T @ tcp_rot[:, 1]) @ half)
        gap = float(data.qpos[self._fingers[0]] + data.qpos[self._fingers[1]])
        return width - 2 * REST_TOLERANCE_M < gap < width + GRIP_SLACK_M

    # ---- markers -------------------------------------------------------------------
    def marker_poses(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        """T_world_marker (4, 4) of every marker: origin at the printed face's centre,
        axes as OpenCV's marker frame (x right, y up, z out of the face); keyed by id."""
        mujoco.mj_kinematics(self._model, data)
        out: dict[str, np.ndarray] = {}
        for obj, geom in zip(self._objects, self._marker_geom, strict=True):
            if geom < 0:
                continue
            rot = data.geom_xmat[geom].reshape(3, 3)
            transform = np.eye(4)
            transform[:3, :3] = rot
            transform[:3, 3] = data.geom_xpos[geom] + rot[:, 2] * (MARKER_PLATE_THICKNESS_M / 2.0)
            out[str(obj.spec.marker_id)] = transform
        return out
