"""MuJoCo bodies for the things a Layout puts on the table, one builder per ObjectKind.

See :mod:`leracs.sim.objects.common` for body frames and names.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco

from leracs.scene.layout import ObjectKind, ObjectSpec
from leracs.sim.errors import SimError
from leracs.sim.objects.block import build_block, build_static_box
from leracs.sim.objects.board import build_marker_board
from leracs.sim.objects.case import build_case
from leracs.sim.objects.common import BuiltObject, Interior, body_name, segment_name
from leracs.sim.objects.drawer import DRAWER_OPEN_M, DRAWER_TRAVEL_M, build_fuse_holder

Builder = Callable[[mujoco.MjSpec, ObjectSpec], BuiltObject]

#: Which builder makes each kind of object.
BUILDERS: dict[ObjectKind, Builder] = {
    ObjectKind.CUBE: build_block,
    ObjectKind.RECTANGLE: build_block,
    ObjectKind.DUMMY_FUSE: build_block,
    ObjectKind.CASE: build_case,
    ObjectKind.FUSE_HOLDER: build_fuse_holder,
    ObjectKind.FUSE_RAIL: build_static_box,
    ObjectKind.BUS_BARS: build_static_box,
    ObjectKind.MARKER_BOARD: build_marker_board,
}


def build_object(spec: mujoco.MjSpec, obj: ObjectSpec) -> BuiltObject:
    """Add *obj*'s bodies to *spec*."""
    builder = BUILDERS.get(obj.kind)
    if builder is None:  # pragma: no cover - every ObjectKind has a builder
        raise SimError(f"no builder for {obj.kind}; known: {', '.join(k.value for k in BUILDERS)}")
    return builder(spec, obj)


__all__ = [
    "BUILDERS",
    "DRAWER_OPEN_M",
    "DRAWER_TRAVEL_M",
    "BuiltObject",
    "Interior",
    "body_name",
    "build_object",
    "segment_name",
]
