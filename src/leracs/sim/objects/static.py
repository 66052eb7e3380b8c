"""Fuse rail and bus bars: boxes welded to the world."""

from __future__ import annotations

import mujoco

from leracs.scene.layout import ObjectSpec
from leracs.sim.objects.common import (
    BuiltObject,
    add_box,
    add_marker_plate,
    colour_material,
    half_size,
    main_body,
)


def build_static_box(spec: mujoco.MjSpec, obj: ObjectSpec) -> BuiltObject:
    """Fuse rail or bus bars: a box welded to the world."""
    body = main_body(spec, obj)
    half = half_size(obj)
    add_box(body, f"{body.name}/box", (0.0, 0.0, 0.0), half, colour_material(spec, obj.colour))
    marker = None
    if obj.marker_id is not None:
        marker = add_marker_plate(spec, body, f"{body.name}/marker", (0.0, 0.0, half[2]), obj.marker_id)
    return BuiltObject(obj, body.name, (body.name,), None, marker, half)
