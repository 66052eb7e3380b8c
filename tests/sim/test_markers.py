"""The ArUco markers are crisp and detectable from the top and the wrist cameras."""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
import pytest

from leracs.scene.layout import MARKER_SIZE_M
from leracs.sim import World
from leracs.sim.markers import MARKER_PLATE_M, aruco_dictionary, marker_image

from .helpers import LOW_CAMERA_TCP_M, low_camera_state

MakeWorld = Callable[..., World]


def detect(rgb: np.ndarray) -> dict[int, np.ndarray]:
    corners, ids, _ = cv2.aruco.ArucoDetector(aruco_dictionary()).detectMarkers(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))
    if ids is None:
        return {}
    return {int(i): c.reshape(4, 2) for i, c in zip(ids.ravel(), corners, strict=True)}


def test_marker_image_has_a_one_cell_white_quiet_zone() -> None:
    image = marker_image(3)
    cell = image.shape[0] // 8
    assert image.shape == (8 * cell, 8 * cell)
    border = np.concatenate([image[:cell].ravel(), image[-cell:].ravel(), image[:, :cell].ravel()])
    assert (border == 255).all()
    assert (image[cell : 2 * cell, cell:-cell] == 0).all()  # the black border row
    assert pytest.approx(MARKER_SIZE_M * 8 / 6) == MARKER_PLATE_M
    assert set(detect(np.repeat(np.pad(image, 40, constant_values=255)[:, :, None], 3, 2))) == {3}


def test_unknown_marker_id_is_refused() -> None:
    with pytest.raises(ValueError, match=r"0\.\.49"):
        marker_image(50)


@pytest.mark.parametrize("setting", ["simple", "complex"])
def test_every_marker_is_detected_from_the_top_camera(make_world: MakeWorld, setting: str) -> None:
    world = make_world(setting)
    found = detect(world.render("top", "rgb", 640, 480))
    assert sorted(found) == world.layout.marker_ids()


@pytest.mark.parametrize("setting", ["simple", "complex", "fuse_rack"])
def test_every_marker_is_detected_from_the_wrist_in_the_low_camera_state(make_world: MakeWorld, setting: str) -> None:
    world = make_world(setting)
    low_camera_state(world)
    tcp, rotation = world.tcp_pose()
    np.testing.assert_allclose(tcp, LOW_CAMERA_TCP_M, atol=1e-4)
    assert rotation[2, 2] == pytest.approx(-1.0, abs=1e-4)
    world.step(100)  # the arm holds the pose
    np.testing.assert_allclose(world.tcp_pose()[0], LOW_CAMERA_TCP_M, atol=2e-3)
    found = detect(world.render("wrist", "rgb", 640, 480))
    assert sorted(found) == world.layout.marker_ids()


def test_colour_stays_visible_around_a_cube_marker(make_world: MakeWorld) -> None:
    world = make_world("simple")
    low_camera_state(world)
    rgb = world.render("wrist", "rgb", 640, 480)
    seg = world.render("wrist", "segmentation", 640, 480)
    red = next(i for i, n in world.segmentation_names().items() if n == "red_cube_3")
    pixels = rgb[seg == red].astype(int)
    reddish = (pixels[:, 0] > 120) & (pixels[:, 1] < 80) & (pixels[:, 2] < 80)
    assert reddish.sum() > 40
