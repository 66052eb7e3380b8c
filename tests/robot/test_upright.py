"""The upright limit the robots share."""

from __future__ import annotations

import math

import numpy as np
import pytest

from leracs.robot.base import Q_DOWN, WorkspaceError
from leracs.robot.upright import check_upright, tilt_from_down_rad


def _tilted(angle_rad: float) -> np.ndarray:
    """Gripper-down turned by *angle_rad* about the world x axis (w, x, y, z)."""
    about_x = np.array([math.cos(angle_rad / 2), math.sin(angle_rad / 2), 0.0, 0.0])
    w1, x1, y1, z1 = about_x
    w2, x2, y2, z2 = Q_DOWN
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def test_gripper_down_has_no_tilt_and_yaw_adds_none() -> None:
    assert tilt_from_down_rad(Q_DOWN) == pytest.approx(0.0, abs=1e-6)
    yawed = np.array([0.0, math.cos(0.4), math.sin(0.4), 0.0])  # gripper down, turned about z
    assert tilt_from_down_rad(yawed) == pytest.approx(0.0, abs=1e-6)


def test_tilt_is_measured_on_unnormalised_quaternions_too() -> None:
    assert tilt_from_down_rad(3.0 * _tilted(math.radians(20.0))) == pytest.approx(math.radians(20.0))


def test_check_upright_refuses_only_beyond_the_tolerance() -> None:
    check_upright(_tilted(math.radians(8.0)), math.radians(10.0))
    with pytest.raises(WorkspaceError, match=r"20° from upright .* at most 10° allowed"):
        check_upright(_tilted(math.radians(20.0)), math.radians(10.0))
