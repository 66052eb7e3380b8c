"""The upright limit both robots share: how far a target may tilt the gripper away from
pointing straight down while the primitives' constraints are on (``init_constraints``)."""

from __future__ import annotations

import math

import numpy as np

from leracs.robot.base import WorkspaceError


def tilt_from_down_rad(quat_wxyz: np.ndarray) -> float:
    """Angle (rad, 0..pi) between the tool's approach axis (its z) and straight down."""
    from mink.lie import SO3  # imported when first needed: mink takes seconds to import

    q = np.asarray(quat_wxyz, float)
    approach = np.asarray(SO3(wxyz=q / np.linalg.norm(q)).as_matrix())[:, 2]
    return math.acos(float(np.clip(-approach[2], -1.0, 1.0)))


def check_upright(quat_wxyz: np.ndarray, tolerance_rad: float) -> None:
    """Refuse (WorkspaceError) a target orientation tilted more than *tolerance_rad* from gripper-down."""
    tilt = tilt_from_down_rad(quat_wxyz)
    if tilt > tolerance_rad:
        raise WorkspaceError(
            f"target orientation is {math.degrees(tilt):.0f}° from upright (gripper down); "
            f"at most {math.degrees(tolerance_rad):g}° allowed"
        )
