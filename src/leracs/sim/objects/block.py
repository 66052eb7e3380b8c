"""Cube, rectangle and dummy fuse: a free box with the marker plate on its top face."""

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
    body = main_body(spec, obj)
    joint = f"{body.name}/free"
    body.add_freejoint(name=joint)
    half = half_size(obj)
    add_box(
        body,
        f"{body.name}/box",
        (0.0, 0.0, 0.0),
        half,
        colour_material(spec, obj.colour),
        mass_kg=MASS_KG[obj.kind],
    )
    marker = None
    if obj.marker_id is not None:
        marker = add_marker_plate(spec, body, f"{body.name}/marker", (0.0, 0.0, half[2]), obj.marker_id)
    return BuiltObject(obj, body.name, (body.name,), joint, marker, half)
