"""Placements and grasps the arm was blocked on, kept with the arm so the next run does not
repeat them.

When lowering a held object into a case is stopped (CollisionError: the arm felt it, as the
real arm's reflex or a TCP pushed off its path), :func:`remember` keeps the slot it was
going for. A recovery's new plan runs in a new execution context on the same arm; its
place into that case asks :func:`avoid` for the slot and gets the case's other slot instead
(mirrored about the case's centre), so no step repeats the move that collided. A case whose
other slot is taken already has no other way in: the place stops with a CollisionError that
says so, and the session asks. A placement that succeeds forgets the case's blocked slots.
Likewise a pick whose descent was stopped keeps the grasp's yaw (:func:`remember_grasp`):
the next pick of that object takes the block's other top-down grasp, turned a quarter
turn, while that one was not blocked too. Lengths in metres, angles in radians, robot base
frame.
"""

from __future__ import annotations

import math
import weakref
from typing import Any

import numpy as np

from leracs.robot.base import CollisionError
from leracs.robot.markers import MarkerInfo

#: A slot this close (m) to a blocked one is the same slot.
SAME_SLOT_M = 0.01

#: A grasp yaw this close (rad, modulo a half turn) to a blocked one is the same grasp.
SAME_GRASP_RAD = 0.15

_BLOCKED: weakref.WeakKeyDictionary[Any, dict[str, list[np.ndarray]]] = weakref.WeakKeyDictionary()
_GRASPS: weakref.WeakKeyDictionary[Any, dict[str, list[float]]] = weakref.WeakKeyDictionary()


def remember(robot: Any, target_marker: str, slot_xy_m: np.ndarray) -> None:
    """The place into *target_marker* at *slot_xy_m* was blocked."""
    _BLOCKED.setdefault(robot, {}).setdefault(target_marker, []).append(np.asarray(slot_xy_m, float)[:2].copy())


def forget(robot: Any, target_marker: str) -> None:
    """A place into *target_marker* went through: its blocked slots are history."""
    _BLOCKED.get(robot, {}).pop(target_marker, None)


def _was_blocked(robot: Any, target_marker: str, xy: np.ndarray) -> bool:
    slots = _BLOCKED.get(robot, {}).get(target_marker, [])
    return any(float(np.linalg.norm(xy - s)) < SAME_SLOT_M for s in slots)


def avoid(robot: Any, case: MarkerInfo, slot_xy_m: np.ndarray, other_free: bool) -> np.ndarray:
    """*slot_xy_m*, or the case's other slot where the arm was blocked at this one before.

    *other_free*: whether the mirrored slot is empty (nothing stands in the case yet)."""
    xy = np.asarray(slot_xy_m, float)[:2]
    if not _was_blocked(robot, case.marker_id, xy):
        return xy
    mirrored = 2.0 * np.asarray(case.position_m[:2], float) - xy
    if other_free and not _was_blocked(robot, case.marker_id, mirrored):
        return mirrored
    raise CollisionError(
        f'the arm was blocked at this slot of the case with marker "{case.marker_id}" before and its other '
        "slot is not free: clear the case or say where to put it"
    )


def remember_grasp(robot: Any, marker_id: str, yaw_rad: float) -> None:
    """The descent of a pick of *marker_id* at grasp yaw *yaw_rad* was blocked."""
    _GRASPS.setdefault(robot, {}).setdefault(marker_id, []).append(float(yaw_rad))


def forget_grasps(robot: Any, marker_id: str) -> None:
    """A pick of *marker_id* went through: its blocked grasps are history."""
    _GRASPS.get(robot, {}).pop(marker_id, None)


def grasp_blocked(robot: Any, marker_id: str, yaw_rad: float) -> bool:
    """Whether a pick of *marker_id* at *yaw_rad* (the fingers' axis: modulo a half turn)
    was blocked before."""
    if robot is None:
        return False
    for blocked_rad in _GRASPS.get(robot, {}).get(marker_id, []):
        gap = (yaw_rad - blocked_rad + math.pi / 2) % math.pi - math.pi / 2
        if abs(gap) < SAME_GRASP_RAD:
            return True
    return False
