"""Trajectory maths: slerp (mink's SO3) keeps the path the hand-written formula gave."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from leracs.robot.trajectory import CartesianSegment, quat_angle_rad, quat_normalized, slerp


def _reference_slerp(q_a: np.ndarray, q_b: np.ndarray, s: float) -> np.ndarray:
    """The textbook formula (shorter arc, linear blend when nearly equal) the module used to hold."""
    dot = float(np.dot(q_a, q_b))
    if dot < 0.0:
        q_b, dot = -q_b, -dot
    if dot > 0.9995:
        q = q_a + s * (q_b - q_a)
        return q / np.linalg.norm(q)
    theta = math.acos(dot)
    return (math.sin((1.0 - s) * theta) * q_a + math.sin(s * theta) * q_b) / math.sin(theta)


def _unit(rng: np.random.Generator) -> np.ndarray:
    return quat_normalized(rng.normal(size=4))


def test_slerp_matches_the_reference_formula_on_random_and_nearby_rotations() -> None:
    rng = np.random.default_rng(7)
    for index in range(2000):
        q_a = _unit(rng)
        q_b = _unit(rng) if index % 2 else quat_normalized(q_a + rng.normal(size=4) * 1e-3)
        if index % 3 == 0:
            q_b = -q_b  # the same rotation: still the shorter arc
        s = float(rng.uniform())
        assert np.allclose(slerp(q_a, q_b, s), _reference_slerp(q_a, q_b, s), atol=1e-6)


@pytest.mark.parametrize("s", [0.0, 1.0])
def test_slerp_ends_at_its_end_points(s: float) -> None:
    rng = np.random.default_rng(1)
    q_a, q_b = _unit(rng), _unit(rng)
    assert quat_angle_rad(slerp(q_a, q_b, s), q_b if s else q_a) < 1e-6


def test_a_cartesian_segment_turns_at_a_constant_axis_and_ends_at_rest() -> None:
    q_a = np.array([0.0, 1.0, 0.0, 0.0])  # gripper down
    q_b = quat_normalized(np.array([0.0, math.cos(0.4), math.sin(0.4), 0.0]))  # turned 0.8 rad about z
    segment = CartesianSegment.between(
        np.zeros(3), q_a, np.array([0.1, 0.0, 0.0]), q_b, max_speed_mps=0.4, max_angular_speed_rps=1.5
    )
    times = np.linspace(0.0, segment.duration_s, 21)
    angles = [quat_angle_rad(q_a, segment.sample(float(t))[1]) for t in times]
    assert angles[0] < 1e-6 and abs(angles[-1] - 0.8) < 1e-6
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(angles))
    for t in times:
        position, quat = segment.sample(float(t))
        s = position[0] / 0.1
        assert np.allclose(quat, _reference_slerp(q_a, q_b, s), atol=1e-6)


def test_slerp_takes_a_rounding_error_past_the_end_as_the_end() -> None:
    """A validation trial under `sensor` failed with mink's "alpha within [0.0, 1.0]" at
    s = 1.0000000000000007; the ends stay the ends."""
    q_a = quat_normalized(np.array([1.0, 0.0, 0.0, 0.0]))
    q_b = quat_normalized(np.array([1.0, 1.0, 0.0, 0.0]))  # a quarter turn about x
    assert np.allclose(slerp(q_a, q_b, 1.0 + 7e-16), q_b)
    assert np.allclose(slerp(q_a, q_b, -1e-16), q_a)
