"""Shared parts of the object builders: names, materials, boxes, marker plates.

Body frames: every object's main body has its origin at the centre of its outer box
(footprint centre, half its height above its bottom) and its x axis along the object's
yaw. Names: body ``obj_<name>_<marker_id>`` (``obj_<name>`` without a marker), its
geoms ``<body>/<part>``, its joint ``<body>/free`` or ``<body>/slide``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from leracs.scene.layout import COLOUR_RGBA, ObjectKind, ObjectSpec
from leracs.sim.errors import SimError
from leracs.sim.markers import MARKER_PLATE_M, MARKER_PLATE_THICKNESS_M, marker_texture_rgb

#: A point or size in a body frame (m).
Vec3 = tuple[float, float, float]

#: Masses of the free objects (kg).
MASS_KG: dict[ObjectKind, float] = {
    ObjectKind.CUBE: 0.075,
    ObjectKind.RECTANGLE: 0.10,
    ObjectKind.DUMMY_FUSE: 0.06,
    ObjectKind.CASE: 0.5,
    ObjectKind.FUSE_HOLDER: 0.2,
}
#: Sliding, torsional and rolling friction of object geoms, and their contact dimension
#: (4 = with torsional friction, so a block held by its sides does not spin out).
OBJECT_FRICTION = (1.0, 0.01, 0.0001)
OBJECT_CONDIM = 4
#: Stiffer contacts than MuJoCo's default (time constant 0.02 s), and priority over the
#: fingers' and the table's parameters: a held block then creeps < 1 mm in the hand
#: when the arm swings, instead of ~4 mm.
OBJECT_SOLREF = (0.005, 1.0)
OBJECT_PRIORITY = 1


@dataclass(frozen=True)
class Interior:
    """The open inside of a container, in its main body's frame (m)."""

    centre_xy_m: tuple[float, float]
    half_xy_m: tuple[float, float]
    floor_z_m: float
    rim_z_m: float


@dataclass(frozen=True)
class BuiltObject:
    """What the builder made for one ObjectSpec."""

    spec: ObjectSpec
    body: str
    bodies: tuple[str, ...]
    joint: str | None
    marker_geom: str | None
    #: Half extents of the main body's outer box about its origin, body frame (m).
    half_size_m: tuple[float, float, float]
    interior: Interior | None = None
    #: Drawer only: handle bar centre, and where a fuse goes (centre of its footprint on
    #: the compartment floor), in the drawer frame (m).
    handle_m: tuple[float, float, float] | None = None
    slot_m: tuple[float, float, float] | None = None


def body_name(spec: ObjectSpec) -> str:
    return f"obj_{spec.name}" if spec.marker_id is None else f"obj_{spec.name}_{spec.marker_id}"


def segment_name(spec: ObjectSpec) -> str:
    """Name of the object in segmentation maps, e.g. ``red_cube_3``."""
    return body_name(spec).removeprefix("obj_")


def yaw_quat(yaw_rad: float) -> list[float]:
    return [math.cos(yaw_rad / 2.0), 0.0, 0.0, math.sin(yaw_rad / 2.0)]


def colour_material(spec: mujoco.MjSpec, colour: str) -> str:
    """Name of a matte material of *colour* (one of COLOUR_RGBA), created on first use."""
    if colour not in COLOUR_RGBA:
        raise SimError(f"unknown colour {colour!r}; known: {', '.join(COLOUR_RGBA)}")
    name = f"mat_{colour}"
    if spec.material(name) is None:
        spec.add_material(name=name, rgba=list(COLOUR_RGBA[colour]), specular=0.1, shininess=0.1)
    return name


def marker_material(spec: mujoco.MjSpec, marker_id: int) -> str:
    """Name of the material carrying marker *marker_id*'s texture (built in memory)."""
    name = f"mat_marker_{marker_id}"
    if spec.material(name) is None:
        try:
            rgb = marker_texture_rgb(marker_id)
        except ValueError as exc:
            raise SimError(str(exc)) from None
        add_image_material(spec, name, rgb)
    return name


def add_image_material(spec: mujoco.MjSpec, name: str, rgb: np.ndarray) -> None:
    """Add material *name* (mat_...) showing image *rgb* (H, W, 3) uint8, with its texture."""
    texture = spec.add_texture(
        name=f"tex_{name.removeprefix('mat_')}",
        type=mujoco.mjtTexture.mjTEXTURE_CUBE,
        width=rgb.shape[1],
        height=rgb.shape[0],
        nchannel=3,
    )
    texture.data = np.ascontiguousarray(rgb).tobytes()
    material = spec.add_material(name=name, specular=0.0, shininess=0.0, reflectance=0.0)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture.name


def add_box(
    body: mujoco.MjsBody,
    name: str,
    centre_m: tuple[float, float, float],
    half_m: tuple[float, float, float],
    material: str,
    *,
    mass_kg: float | None = None,
    collide: bool = True,
) -> mujoco.MjsGeom:
    """A box geom; *mass_kg* None gives a massless geom (static or visual-only parts)."""
    geom = body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=list(centre_m),
        size=list(half_m),
        material=material,
    )
    if mass_kg is None:
        geom.mass = 0.0
        geom.density = 0.0
    else:
        geom.mass = mass_kg
    if collide:
        geom.friction = list(OBJECT_FRICTION)
        geom.condim = OBJECT_CONDIM
        geom.solref = list(OBJECT_SOLREF)
        geom.priority = OBJECT_PRIORITY
    else:
        geom.contype = 0
        geom.conaffinity = 0
        geom.group = 2
    return geom


def add_box_between(
    body: mujoco.MjsBody,
    name: str,
    corners_m: tuple[Vec3, Vec3],
    material: str,
    mass_kg: float | None,
) -> mujoco.MjsGeom:
    """A colliding box geom between two opposite corners (low, high) in the body frame."""
    lo, hi = corners_m
    centre = ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2)
    half = ((hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, (hi[2] - lo[2]) / 2)
    return add_box(body, name, centre, half, material, mass_kg=mass_kg)


def add_marker_plate(
    spec: mujoco.MjSpec,
    body: mujoco.MjsBody,
    name: str,
    face_centre_m: tuple[float, float, float],
    marker_id: int,
) -> str:
    """The printed marker, a thin visual-only plate centred on a face at *face_centre_m*."""
    half = MARKER_PLATE_M / 2.0
    add_box(
        body,
        name,
        face_centre_m,
        (half, half, MARKER_PLATE_THICKNESS_M / 2.0),
        marker_material(spec, marker_id),
        collide=False,
    )
    return name


def main_body(spec: mujoco.MjSpec, obj: ObjectSpec) -> mujoco.MjsBody:
    name = body_name(obj)
    if spec.body(name) is not None:
        raise SimError(f"two objects would both be called {name}; names and marker ids must be unique")
    x, y, z = obj.position_m
    return spec.worldbody.add_body(name=name, pos=[x, y, z + obj.size_m[2] / 2.0], quat=yaw_quat(obj.yaw_rad))


def half_size(obj: ObjectSpec) -> tuple[float, float, float]:
    return (obj.size_m[0] / 2.0, obj.size_m[1] / 2.0, obj.size_m[2] / 2.0)
