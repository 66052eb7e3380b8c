"""Case: a free, heavy open-top box (6 mm walls and floor) with the marker on the inner
floor's centre; its interior takes two 4.5 cm blocks side by side."""

from __future__ import annotations

import mujoco

from leracs.scene.layout import CASE_WALL_M, ObjectKind, ObjectSpec
from leracs.sim.objects.common import (
    MASS_KG,
    BuiltObject,
    Interior,
    add_box,
    add_marker_plate,
    colour_material,
    half_size,
    main_body,
)


def build_case(spec: mujoco.MjSpec, obj: ObjectSpec) -> BuiltObject:
    """An open-top box, free and heavy, with the marker on the inner floor."""
    body = main_body(spec, obj)
    joint = f"{body.name}/free"
    body.add_freejoint(name=joint)
    hx, hy, hz = half_size(obj)
    w = CASE_WALL_M
    material = colour_material(spec, obj.colour)
    parts = {
        "floor": ((0.0, 0.0, -hz + w / 2), (hx, hy, w / 2)),
        "wall_px": ((hx - w / 2, 0.0, w / 2), (w / 2, hy, hz - w / 2)),
        "wall_nx": ((-hx + w / 2, 0.0, w / 2), (w / 2, hy, hz - w / 2)),
        "wall_py": ((0.0, hy - w / 2, w / 2), (hx - w, w / 2, hz - w / 2)),
        "wall_ny": ((0.0, -hy + w / 2, w / 2), (hx - w, w / 2, hz - w / 2)),
    }
    volumes = {k: 8 * h[0] * h[1] * h[2] for k, (_, h) in parts.items()}
    total = sum(volumes.values())
    for part, (centre, half) in parts.items():
        mass = MASS_KG[ObjectKind.CASE] * volumes[part] / total
        add_box(body, f"{body.name}/{part}", centre, half, material, mass_kg=mass)
    floor_z = -hz + w
    marker = None
    if obj.marker_id is not None:
        marker = add_marker_plate(spec, body, f"{body.name}/marker", (0.0, 0.0, floor_z), obj.marker_id)
    interior = Interior((0.0, 0.0), (hx - w, hy - w), floor_z, hz)
    return BuiltObject(obj, body.name, (body.name,), joint, marker, (hx, hy, hz), interior)
