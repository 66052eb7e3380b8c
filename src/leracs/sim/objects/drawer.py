"""Fuse holder: a drawer.

A static housing (two side walls and a cover over the back of the tray) and a tray on a
slide joint along the holder's -x (towards the robot), with a handle bar on its
robot-facing side and the marker on the solid front block. Joint 0 is closed; pulled out
by DRAWER_OPEN_M (4 cm) or more the compartment is uncovered enough to take the fuse.
"""

from __future__ import annotations

import mujoco

from leracs.scene.layout import ObjectKind, ObjectSpec
from leracs.sim.errors import SimError
from leracs.sim.objects.common import (
    MASS_KG,
    BuiltObject,
    Interior,
    Vec3,
    add_box_between,
    add_marker_plate,
    body_name,
    colour_material,
    half_size,
    yaw_quat,
)

#: Drawer geometry in the holder frame (m); see the module docstring.
DRAWER_TRAVEL_M = 0.08
DRAWER_OPEN_M = 0.04
DRAWER_FRONT_BLOCK_M = 0.04
DRAWER_WALL_M = 0.006
DRAWER_FLOOR_M = 0.004
DRAWER_LIFT_M = 0.001
DRAWER_BACK_GAP_M = 0.002
HOUSING_WALL_M = 0.0055
HOUSING_CLEARANCE_M = 0.0005
COVER_START_X_M = 0.0
COVER_GAP_M = 0.002
COVER_THICKNESS_M = 0.003
HANDLE_STANDOFF_M = 0.04
HANDLE_BAR_M = (0.02, 0.064, 0.02)


def build_fuse_holder(spec: mujoco.MjSpec, obj: ObjectSpec) -> BuiltObject:
    """A drawer in a static housing; the drawer body is the object's main body."""
    hx, hy, hz = half_size(obj)
    x, y, z = obj.position_m
    centre = [x, y, z + hz]
    quat = yaw_quat(obj.yaw_rad)
    name = body_name(obj)
    if spec.body(name) is not None:
        raise SimError(f"two objects would both be called {name}; names and marker ids must be unique")
    housing = spec.worldbody.add_body(name=f"{name}/housing", pos=centre, quat=quat)
    drawer = spec.worldbody.add_body(name=name, pos=centre, quat=quat)
    slide = f"{name}/slide"
    drawer.add_joint(
        name=slide,
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[-1.0, 0.0, 0.0],
        range=[0.0, DRAWER_TRAVEL_M],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        damping=4.0,
        frictionloss=0.5,
        armature=0.01,
    )
    black = colour_material(spec, obj.colour)
    grey = colour_material(spec, "grey")
    mass = MASS_KG[ObjectKind.FUSE_HOLDER]

    # Drawer (tray), x from -hx (front) to the back wall, just clear of the table.
    bottom, top = -hz + DRAWER_LIFT_M, hz
    tray_hy = hy - HOUSING_WALL_M - HOUSING_CLEARANCE_M
    front_x0, front_x1 = -hx, -hx + DRAWER_FRONT_BLOCK_M
    back_x1 = hx - DRAWER_BACK_GAP_M
    back_x0 = back_x1 - DRAWER_WALL_M
    floor_top = bottom + DRAWER_FLOOR_M
    inner_hy = tray_hy - DRAWER_WALL_M
    # Handle: a bar along y standing off the front face on two posts.
    bar_x1 = front_x0 - HANDLE_STANDOFF_M
    bar_x0 = bar_x1 - HANDLE_BAR_M[0]
    bar_hy = HANDLE_BAR_M[1] / 2
    bar_z0, bar_z1 = -0.005, -0.005 + HANDLE_BAR_M[2]
    post_y = bar_hy - 0.004
    # The drawer's parts: name, (low, high) corners, material, share of the holder's mass.
    parts: list[tuple[str, tuple[Vec3, Vec3], str, float]] = [
        ("front", ((front_x0, -tray_hy, bottom), (front_x1, tray_hy, top)), black, 0.4),
        ("floor", ((front_x1, -tray_hy, bottom), (back_x1, tray_hy, floor_top)), black, 0.2),
        ("wall_py", ((front_x1, inner_hy, floor_top), (back_x1, tray_hy, top)), black, 0.1),
        ("wall_ny", ((front_x1, -tray_hy, floor_top), (back_x1, -inner_hy, top)), black, 0.1),
        ("wall_back", ((back_x0, -inner_hy, floor_top), (back_x1, inner_hy, top)), black, 0.1),
        ("handle", ((bar_x0, -bar_hy, bar_z0), (bar_x1, bar_hy, bar_z1)), grey, 0.05),
    ]
    for sign, part in ((1.0, "post_py"), (-1.0, "post_ny")):
        y_c = sign * post_y
        corners = ((bar_x1, y_c - 0.004, bar_z0 + 0.004), (front_x0, y_c + 0.004, bar_z1 - 0.004))
        parts.append((part, corners, grey, 0.025))
    for part, corners, material, share in parts:
        add_box_between(drawer, f"{name}/{part}", corners, material, share * mass)
    marker = None
    if obj.marker_id is not None:
        marker_x = (front_x0 + front_x1) / 2
        marker = add_marker_plate(spec, drawer, f"{name}/marker", (marker_x, 0.0, top), obj.marker_id)

    # Housing: side walls flanking the compartment and a cover over its back.
    cover_z0 = top + COVER_GAP_M
    cover_z1 = cover_z0 + COVER_THICKNESS_M
    housing_parts: list[tuple[str, tuple[Vec3, Vec3]]] = [
        ("wall_py", ((front_x1, hy - HOUSING_WALL_M, -hz), (hx, hy, cover_z0))),
        ("wall_ny", ((front_x1, -hy, -hz), (hx, -(hy - HOUSING_WALL_M), cover_z0))),
        ("cover", ((COVER_START_X_M, -hy, cover_z0), (hx, hy, cover_z1))),
    ]
    for part, corners in housing_parts:
        add_box_between(housing, f"{housing.name}/{part}", corners, grey, None)

    interior = Interior(
        centre_xy_m=((front_x1 + back_x0) / 2, 0.0),
        half_xy_m=((back_x0 - front_x1) / 2, inner_hy),
        floor_z_m=floor_top,
        rim_z_m=top,
    )
    handle = ((bar_x0 + bar_x1) / 2, 0.0, (bar_z0 + bar_z1) / 2)
    slot = ((front_x1 + back_x0) / 2, 0.0, floor_top)  # a fuse goes in the middle of the compartment
    return BuiltObject(obj, name, (name, housing.name), slide, marker, (hx, hy, hz), interior, handle, slot)
