"""The closed hand during a push: what it sweeps, and the yaw a push is made at.

A push goes down behind the object with the closed fingers and moves them through it. The
hand points down; at yaw 0 its 20 cm length runs along y. For a push forward or backward
that length lies across the push. For a push left or right it lies along the push and
reaches 10 cm ahead of and behind the fingers, over a tall neighbour in a row; there the
hand turns a quarter, so its length lies across the push. Unturned sideways pushes are
kept where the hand has room: on the simulated arm (``bench/robot.py``, 20 pushes of the
red cube, seeds 2000-2019) they landed 2.0-3.0 mm from the goal at the median and turned the
cube 1.9-2.5°, against 2.1-5.2 mm and 4.4-10.6° with the hand turned.

Frames and units: robot base frame, metres, radians. The sizes are those of franky-sim's
Franka hand collision mesh with the fingers closed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from leracs.robot.context import MotionConfig
from leracs.scene.footprint import Footprint

#: Half extents (x, y) of the closed fingers around the TCP, hand at yaw 0 (m).
FINGERS_HALF_M = (0.011, 0.027)
#: Half extents (x, y) of the hand body above the fingers, yaw 0 (m).
HAND_HALF_M = (0.0235, 0.1003)
#: Height of the hand body's underside above the table while pushing (m): anything taller
#: (a rectangle standing up, a tower, a rectangle in a case) must clear the hand.
HAND_BOTTOM_Z_M = 0.055
#: Clearance kept between the hand and any other footprint (m).
HAND_MARGIN_M = 0.005


def sweep_clear(start_m: np.ndarray, end_m: np.ndarray, turned: bool, obstacles: Sequence[Footprint]) -> bool:
    """True when the fingers, and the hand above them, keep the margin to every obstacle
    (the hand: to those taller than its underside) while the TCP moves from *start_m* to
    *end_m* along x or y; each sweeps a box, turned with the hand."""
    centre = 0.5 * (start_m + end_m)
    dx, dy = (abs(float(v)) / 2 for v in end_m - start_m)
    finger_half = FINGERS_HALF_M[::-1] if turned else FINGERS_HALF_M
    hand_half = HAND_HALF_M[::-1] if turned else HAND_HALF_M
    fingers = Footprint.box(centre, (finger_half[0] + dx, finger_half[1] + dy), 0.0)
    hand = Footprint.box(centre, (hand_half[0] + dx, hand_half[1] + dy), 0.0)
    return not any(fingers.overlaps(o, HAND_MARGIN_M) for o in obstacles) and not any(
        hand.overlaps(o, HAND_MARGIN_M) for o in obstacles if o.height_m > HAND_BOTTOM_Z_M
    )


class PushPose(NamedTuple):
    """The hand's yaw, where the closed fingers go down and where they stop (x, y; m), and
    whether the hand's sweep keeps clear of the obstacles it was given."""

    yaw_rad: float
    start_m: np.ndarray
    end_m: np.ndarray
    clear: bool


def push_pose(
    centre_m: np.ndarray,
    half_along_m: float,
    direction: np.ndarray,
    distance_m: float,
    config: MotionConfig,
    obstacles: Sequence[Footprint],
) -> PushPose:
    """The pose of a push of the object at *centre_m* (reaching *half_along_m* along
    *direction*) by *distance_m*: the hand unturned unless a sideways push only has room
    with it turned (then a quarter); unturned and not clear when neither has room."""
    d = np.asarray(direction, float)
    sideways = abs(float(d[1])) > abs(float(d[0]))
    poses = []
    for turned in (False, True) if sideways else (False,):
        # unturned, a sideways push leads with the fingers' edge; turned, with their broad face
        tool = config.tool_half_finger_axis_m if sideways and not turned else config.tool_half_m
        start = centre_m - d * (half_along_m + tool + config.push_standoff_m)
        end = centre_m + d * (distance_m - half_along_m - tool)
        if sweep_clear(start, end, turned, obstacles):
            return PushPose(math.pi / 2 if turned else 0.0, start, end, True)
        poses.append(PushPose(math.pi / 2 if turned else 0.0, start, end, False))
    return poses[0]
