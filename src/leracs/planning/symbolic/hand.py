"""The Franka hand at a grasp or a release: its footprint and what stands in its way.

``pick`` lowers the open hand straight down onto the object with the yaw that
:func:`leracs.robot.context.grasp_yaw` chooses, and ``place`` lowers the
held object into a case slot (yaw fixed by the case) or onto a support (the yaw of the
pick). The hand is about 20 cm long along its finger axis and its palm hangs a few
centimetres above the TCP, so an object standing tall enough within its footprint stops
the descent (the simulated arm reports "blocked"). The planner uses this to order its
picks, or to move a tall neighbour out of the way first.

Frames and units: robot base frame, metres, radians. The hand's shape is a few boxes in
the TCP frame (``along`` the finger axis, ``across`` it, ``z`` up from the TCP), measured
on the collision meshes of franky-sim's Franka hand with the fingers open.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from leracs.planning.forward import PredictedWorld, placement_m
from leracs.robot.calls import Call
from leracs.robot.context import MotionConfig, grasp_yaw, square_yaw
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.scene.footprint import Footprint
from leracs.scene.layout import ObjectKind


@dataclass(frozen=True)
class HandPart:
    """One box of the hand in the TCP frame: centre offset along the finger axis, half
    extents along and across it, and its bottom and top above the TCP (m)."""

    along_m: float
    half_along_m: float
    half_across_m: float
    bottom_m: float
    top_m: float


#: The palm (a long box with rounded ends, wider higher up) and the open fingers.
HAND_PARTS = (
    HandPart(0.0, 0.0975, 0.0195, 0.037, 0.065),
    HandPart(0.0, 0.1003, 0.0146, 0.037, 0.130),
    HandPart(0.0, 0.0950, 0.0235, 0.065, 0.090),
    HandPart(0.0, 0.1040, 0.0320, 0.090, 0.130),
    HandPart(0.0525, 0.0145, 0.011, -0.010, 0.047),
    HandPart(-0.0525, 0.0145, 0.011, -0.010, 0.047),
)
#: Gap kept between the hand and anything beside it (m).
HAND_MARGIN_M = 0.001
_MOTION = MotionConfig()


def grasp_yaw_rad(info: MarkerInfo, markers: MarkerMap) -> float:
    """The yaw ``pick`` will use for *info* with *markers* stored: the robot's own rule."""
    return grasp_yaw(info, markers)


def hand_boxes(xy_m: np.ndarray, yaw_rad: float, tcp_z_m: float) -> list[tuple[Footprint, float, float]]:
    """The hand's boxes with the TCP at (*xy_m*, *tcp_z_m*) turned by *yaw_rad*: each as a
    footprint on the table with its bottom and top height (m)."""
    # Down-pointing hand turned by yaw: the fingers open along (sin yaw, -cos yaw).
    along = np.array([math.sin(yaw_rad), -math.cos(yaw_rad)])
    out = []
    for part in HAND_PARTS:
        centre = np.asarray(xy_m[:2], float) + part.along_m * along
        box = Footprint.box(centre, (part.half_across_m, part.half_along_m), yaw_rad)
        out.append((box, tcp_z_m + part.bottom_m, tcp_z_m + part.top_m))
    return out


def _blockers(boxes: list[tuple[Footprint, float, float]], standing: dict[str, Footprint]) -> list[str]:
    out = []
    for key, footprint in standing.items():
        for box, bottom_z, _ in boxes:
            if footprint.height_m > bottom_z and box.overlaps(footprint, HAND_MARGIN_M):
                out.append(key)
                break
    return out


def pick_blockers(world: PredictedWorld, marker_id: str, yaw_rad: float | None = None) -> list[str]:
    """Footprints (by column base id, see :meth:`PredictedWorld.footprints`) that the open
    hand would hit while lowering onto *marker_id* to grasp it, at *yaw_rad* (default:
    the robot's own choice); empty when the way is free."""
    info = world.markers[marker_id]
    depth = min(_MOTION.grasp_depth_m, 0.5 * info.height_m)
    tcp_z = max(info.top_z_m - depth, 0.012)
    yaw = grasp_yaw_rad(info, world.markers) if yaw_rad is None else yaw_rad
    skip = [marker_id]
    under = world.support.get(marker_id)
    if under is not None and under in world.markers:
        skip.append(under)  # the case it stands in, or the object it stands on
    return _blockers(hand_boxes(info.position_m, yaw, tcp_z), world.footprints(exclude=skip))


def place_blockers(world: PredictedWorld, target: str, yaw_rad: float) -> list[str]:
    """Footprints the hand would hit while lowering the held object onto or into *target*
    (*yaw_rad*: the hand's yaw, see :func:`place_yaw_rad`)."""
    held = world.held
    if held is None or target not in world.markers or held not in world.markers:
        return []
    goal, item = world.markers[target], world.markers[held]
    contents = [world.markers[k] for k in world.contents(target) if k != held]
    xy, bottom_z = placement_m(goal, contents, item)
    offset = max(item.top_z_m - min(_MOTION.grasp_depth_m, 0.5 * item.height_m), 0.012) - (item.top_z_m - item.height_m)
    tcp_z = bottom_z + _MOTION.release_gap_m + offset
    skip = [held]
    base = world.column_base(target)
    if goal.is_container:
        skip.append(target)
    elif base is not None:
        skip.append(base)  # the tower the object goes onto
    return _blockers(hand_boxes(xy, yaw_rad, tcp_z), world.footprints(exclude=skip))


def place_yaw_rad(world: PredictedWorld, target: str, pick_yaw_rad: float) -> float:
    """The hand's yaw while placing onto or into *target*, after a pick at *pick_yaw_rad*."""
    goal = world.markers[target]
    if goal.kind is ObjectKind.FUSE_HOLDER:
        return goal.yaw_rad + math.pi / 2
    if goal.is_container:
        return square_yaw(goal.yaw_rad)
    return pick_yaw_rad


@dataclass(frozen=True)
class Blocked:
    """A step whose descent the hand cannot make: its index in the calls, the call, the
    object picked or the target placed onto, and what stands in the way (marker ids). For
    a pick, *across* is what would stand in the way of the other top-down grasp (the hand
    turned a quarter), had the robot chosen it."""

    index: int
    call: Call
    marker_id: str
    blockers: tuple[str, ...]
    across: tuple[str, ...] = ()


def first_blocked(calls: Sequence[Call], markers: MarkerMap, held: str | None = None) -> Blocked | None:
    """The first ``pick`` or ``place`` of *calls* that the hand cannot lower into, or None."""
    world = PredictedWorld.start(markers, held)
    yaw = 0.0
    for index, call in enumerate(calls):
        arg = call.args[0] if call.args else None
        if call.name == "pick" and isinstance(arg, str) and arg in world.markers:
            yaw = grasp_yaw_rad(world.markers[arg], world.markers)
            blockers = pick_blockers(world, arg, yaw)
            if blockers:
                across = pick_blockers(world, arg, yaw + math.pi / 2)
                return Blocked(index, call, arg, tuple(blockers), tuple(across))
        elif call.name == "place" and isinstance(arg, str) and arg in world.markers:
            blockers = place_blockers(world, arg, place_yaw_rad(world, arg, yaw))
            if blockers:
                return Blocked(index, call, arg, tuple(blockers))
        world.apply(call)
    return None
