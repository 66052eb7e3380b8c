"""Boxes with the marker plate on their top face: free ones (cube, rectangle, dummy fuse)
and ones welded to the world (fuse rail, bus bars)."""

from __future__ import annotations

import mujoco

from leracs.scene.layout import ObjectSpec
from leracs.sim.objects.common import (
    MASS_KG,
    BuiltObject,
    add_box,
    add_marker_plate,
    colour_material,
    half_size,
    main_body,
)


def build_block(spec: mujoco.MjSpec, obj: ObjectSpec) -> BuiltObject:
    """Cube, rectangle or dummy fuse: a free box with the marker on top."""
    return _build_box(spec, obj, free=True)


def build_static_box(spec: mujoco.MjSpec, obj: ObjectSpec) -> BuiltObject:
    """Fuse rail or bus bars: a box welded to the world."""
    return _build_box(spec, obj, free=False)


def _build_box(spec: mujoco.MjSpec, obj: ObjectSpec, *, free: bool) -> BuiltObject:
    """A box of *obj*'s size and colour with its marker on top; *free*: on a free joint,
    with the kind's mass (else welded to the world, massless)."""
    body = main_body(spec, obj)
    joint = None
    if free:
        joint = f"{body.name}/free"
        body.add_freejoint(name=joint)
    half = half_size(obj)
    material = colour_material(spec, obj.colour)
    add_box(body, f"{body.name}/box", (0.0, 0.0, 0.0), half, material, mass_kg=MASS_KG[obj.kind] if free else None)
    marker = None
    if obj.marker_id is not None:
        marker = add_marker_plate(spec, body, f"{body.name}/marker", (0.0, 0.0, half[2]), obj.marker_id)
    return BuiltObject(obj, body.name, (body.name,), joint, marker, half)
