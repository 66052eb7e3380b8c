"""Perturbations of a simulated world: what a real table does differently from the model.

Used by the validation experiment's conditions (:mod:`leracs.experiments.conditions`):
object physics (friction, mass), object sizes and poses in a Layout, and the changes a
person or a slipping grasp makes to the table during an execution. Lengths in metres,
angles in radians; every function changes only what it is given.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from leracs.scene.layout import REACH_MAX_M, REACH_MIN_M, VISIBLE_AREA_M, Layout, ObjectKind, ObjectSpec
from leracs.sim.world import World

#: Where an object taken away from the table is put: on the floor, far out of view (m).
TAKEN_AWAY_M = (-0.6, 1.2, -0.70)


def object_geoms(world: World, spec: ObjectSpec) -> list[int]:
    """Ids of the geoms of *spec*'s body and of the bodies below it."""
    root = world.body_id(spec)
    model = world.model
    out: list[int] = []
    for geom in range(model.ngeom):
        body = int(model.geom_bodyid[geom])
        while body not in (0, root):
            body = int(model.body_parentid[body])
        if body == root:
            out.append(geom)
    return out


def scale_friction(world: World, spec: ObjectSpec, factor: float) -> None:
    """Multiply the sliding friction of *spec*'s geoms by *factor*."""
    for geom in object_geoms(world, spec):
        world.model.geom_friction[geom, 0] *= factor


def scale_mass(world: World, spec: ObjectSpec, factor: float) -> None:
    """Multiply the mass and inertia of *spec*'s bodies by *factor* (same density shape)."""
    root = world.body_id(spec)
    model = world.model
    for body in range(model.nbody):
        b = body
        while b not in (0, root):
            b = int(model.body_parentid[b])
        if b == root:
            model.body_mass[body] *= factor
            model.body_inertia[body] *= factor
    mujoco.mj_setConst(model, world.data)


def set_mass(world: World, spec: ObjectSpec, mass_kg: float) -> None:
    """Give *spec* a total mass of *mass_kg* (its inertia scaled alike)."""
    body = world.body_id(spec)
    total = float(world.model.body_subtreemass[body])
    scale_mass(world, spec, mass_kg / total if total > 0 else 1.0)


def resized(spec: ObjectSpec, factor: float) -> ObjectSpec:
    """*spec* with every extent multiplied by *factor* (its footprint centre kept)."""
    sx, sy, sz = spec.size_m
    return spec.model_copy(update={"size_m": (sx * factor, sy * factor, sz * factor)})


def rotated(spec: ObjectSpec, delta_rad: float) -> ObjectSpec:
    return spec.model_copy(update={"yaw_rad": float(spec.yaw_rad + delta_rad)})


def moved(spec: ObjectSpec, x_m: float, y_m: float, z_m: float | None = None) -> ObjectSpec:
    z = spec.position_m[2] if z_m is None else z_m
    return spec.model_copy(update={"position_m": (float(x_m), float(y_m), float(z))})


def replace_objects(layout: Layout, objects: list[ObjectSpec]) -> Layout:
    return layout.model_copy(update={"objects": objects})


def footprint_clear(spec: ObjectSpec, others: list[ObjectSpec], gap_m: float = 0.01) -> bool:
    """Whether *spec*'s footprint circle keeps *gap_m* from every floor object in *others*."""
    x, y, _ = spec.position_m
    for other in others:
        if other is spec or other.position_m[2] > 1e-6 or other.is_asset:
            continue
        ox, oy, _ = other.position_m
        if math.hypot(x - ox, y - oy) < spec.footprint_radius_m + other.footprint_radius_m + gap_m:
            return False
    return True


# ---- changes during an execution ---------------------------------------------------------
def shift_object(world: World, spec: ObjectSpec, dx_m: float, dy_m: float, settle_steps: int = 200) -> np.ndarray:
    """Slide a free object by (dx, dy) on its support (a person moving it); returns its new centre."""
    position, quat = world.object_pose(spec)
    target = position + np.array([dx_m, dy_m, 0.002])
    world.set_object_pose(spec, target, quat)
    world.step(settle_steps)
    return world.object_position_m(spec)


def take_away(world: World, spec: ObjectSpec) -> None:
    """Remove a free object from the table (put it on the floor, far out of every view)."""
    world.set_object_pose(spec, np.asarray(TAKEN_AWAY_M, float) + np.array([0.0, 0.1 * (spec.marker_id or 0), 0.0]))
    world.forward()


def upright_quat(quat_wxyz: np.ndarray) -> np.ndarray:
    """The yaw of *quat_wxyz* alone, as a quaternion (w x y z): the pose standing upright."""
    w, x, y, z = (float(v) for v in quat_wxyz)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.array([math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)])


def free_spot(
    world: World,
    spec: ObjectSpec,
    near_xy_m: np.ndarray,
    *,
    gap_m: float = 0.01,
    max_m: float = 0.20,
    area_m: tuple[float, float, float, float] = VISIBLE_AREA_M,
    reach_m: tuple[float, float] = (REACH_MIN_M, REACH_MAX_M),
) -> np.ndarray | None:
    """The point (x, y) on the table nearest *near_xy_m* (on rings of 1 cm, at most *max_m*
    away) where *spec* stands clear of every other object by *gap_m*, inside *area_m* (x0,
    x1, y0, y1) and *reach_m* (from the arm's base); None when there is none."""
    others = [
        (world.object_position_m(o)[:2], o.footprint_radius_m)
        for o in world.layout.objects
        if o != spec and not o.is_asset
    ]
    radius = spec.footprint_radius_m
    x0, x1, y0, y1 = area_m
    centre = np.asarray(near_xy_m, float)[:2]
    for ring in range(round(max_m / 0.01) + 1):
        distance = 0.01 * ring
        for k in range(max(1, 6 * ring)):
            angle = 2.0 * math.pi * k / max(1, 6 * ring)
            xy = centre + distance * np.array([math.cos(angle), math.sin(angle)])
            inside = x0 + radius <= xy[0] <= x1 - radius and y0 + radius <= xy[1] <= y1 - radius
            if not inside or not reach_m[0] <= float(np.hypot(*xy)) <= reach_m[1]:
                continue
            if all(float(np.linalg.norm(xy - p)) > radius + r + gap_m for p, r in others):
                return xy
    return None


def drop_held(world: World, spec: ObjectSpec) -> np.ndarray:
    """Let a held object slip out of the hand: it lands upright on the table below the hand,
    or on the nearest clear spot (not inside or on another object); returns where it lies."""
    position, quat = world.object_pose(spec)
    xy = free_spot(world, spec, position[:2])
    xy = position[:2] if xy is None else xy
    half_z = 0.5 * spec.size_m[2]
    world.set_object_pose(spec, np.array([xy[0], xy[1], half_z + 0.003]), upright_quat(quat))
    world.forward()
    return world.object_position_m(spec)


class Slip:
    """A held object that leaves the fingers once, during a motion.

    Add :meth:`tick` to the arm's per-control-tick listeners; :meth:`arm` starts the count:
    *after_ticks* ticks later the object that hangs in the hand is dropped
    (:func:`drop_held`). ``slipped`` is then the object and where it landed."""

    def __init__(self, world: World, after_ticks: int = 60) -> None:
        if after_ticks < 1:
            raise ValueError(f"after_ticks must be at least 1, got {after_ticks}")
        self.world = world
        self.after_ticks = after_ticks
        self._left = -1
        self.slipped: tuple[ObjectSpec, np.ndarray] | None = None

    @property
    def armed(self) -> bool:
        return self._left > 0

    def arm(self) -> None:
        """Start counting (once: a slip that happened or is counting is not armed again)."""
        if self._left == -1:
            self._left = self.after_ticks

    def tick(self) -> None:
        if self._left <= 0:
            return
        self._left -= 1
        if self._left == 0:
            held = [s for s in self.world.layout.objects if not s.is_asset and holds(self.world, s)]
            if held:
                self.slipped = (held[0], drop_held(self.world, held[0]))


def holds(world: World, spec: ObjectSpec, tolerance_m: float = 0.06) -> bool:
    """Whether *spec* hangs near the TCP above the table (in the hand)."""
    tcp_m, _ = world.tcp_pose()
    position = world.object_position_m(spec)
    return bool(np.linalg.norm(position - tcp_m) < tolerance_m and position[2] > spec.size_m[2])


def free_kinds() -> tuple[ObjectKind, ...]:
    return (ObjectKind.CUBE, ObjectKind.RECTANGLE, ObjectKind.CASE, ObjectKind.DUMMY_FUSE)
