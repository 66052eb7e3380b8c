"""Camera placement maths."""

from __future__ import annotations

import numpy as np

from leracs.sim.cameras import CAMERA_SPECS, look_at, rotation_to_quat


def quat_to_rotation(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_rotation_to_quat_round_trips() -> None:
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        back = rotation_to_quat(quat_to_rotation(q))
        np.testing.assert_allclose(back * np.sign(back[0]), q * np.sign(q[0]), atol=1e-9)


def test_look_at_points_the_camera_at_the_target() -> None:
    camera = look_at("c", (1.0, 0.5, 1.0), (0.0, 0.0, 0.0), 45.0)
    rotation = quat_to_rotation(camera.quat_wxyz())
    view = -rotation[:, 2]
    np.testing.assert_allclose(view, -np.array([1.0, 0.5, 1.0]) / 1.5, atol=1e-9)
    assert rotation[2, 0] == 0.0 or abs(rotation[2, 0]) < 1e-12  # image x is horizontal
    assert rotation[2, 1] > 0  # image up points up


def test_top_camera_looks_down_at_the_workspace() -> None:
    rotation = quat_to_rotation(CAMERA_SPECS["top"].quat_wxyz())
    view = -rotation[:, 2]
    assert view[2] < -0.85  # within ~30 degrees of straight down
