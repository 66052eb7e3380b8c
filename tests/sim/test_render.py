"""RGB, depth and segmentation from every camera; the camera model is consistent."""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
import pytest

from leracs.errors import UsageError
from leracs.scene import SETTINGS
from leracs.scene.layout import VISIBLE_AREA_M
from leracs.sim import CAMERAS, SimError, World
from leracs.sim.markers import aruco_dictionary
from leracs.sim.render import gl_context_class

MakeWorld = Callable[..., World]


def project(world: World, camera: str, point_m: np.ndarray, width: int, height: int) -> tuple[np.ndarray, float]:
    """Pixel (u, v) and depth along the optical axis (m) of a world point."""
    T = world.T_world_camera(camera)
    in_camera = np.linalg.inv(T) @ np.append(point_m, 1.0)
    uvw = world.camera_intrinsics(camera, width, height) @ in_camera[:3]
    return uvw[:2] / uvw[2], float(in_camera[2])


@pytest.mark.parametrize("setting", list(SETTINGS))
def test_every_camera_renders_sane_images(make_world: MakeWorld, setting: str) -> None:
    world = make_world(setting)
    n_objects = len(world.layout.objects)
    for camera in CAMERAS:
        rgb = world.render(camera, "rgb", 160, 120)
        depth = world.render(camera, "depth", 160, 120)
        seg = world.render(camera, "segmentation", 160, 120)
        assert rgb.shape == (120, 160, 3) and rgb.dtype == np.uint8
        assert rgb.std() > 10, camera
        assert depth.shape == (120, 160) and depth.dtype == np.float32
        assert seg.shape == (120, 160) and seg.dtype == np.int32
        assert seg.min() == -1 and seg.max() < n_objects
        assert len(np.unique(seg)) >= 3, camera
        on_objects = depth[seg >= 0]
        assert on_objects.min() > 0.05 and on_objects.max() < 2.0, camera
        assert depth.min() > 0.02 and np.isfinite(depth).all()


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("seed", [0, 4])
def test_top_camera_sees_every_object(make_world: MakeWorld, setting: str, seed: int) -> None:
    world = make_world(setting, seed)
    seg = world.render("top", "segmentation", 320, 240)
    counts = {name: int((seg == i).sum()) for i, name in world.segmentation_names().items()}
    assert min(counts.values()) > 30, counts


def test_top_camera_covers_the_visible_area(make_world: MakeWorld) -> None:
    world = make_world("simple")
    x0, x1, y0, y1 = VISIBLE_AREA_M
    for x in (x0, x1):
        for y in (y0, y1):
            (u, v), z = project(world, "top", np.array([x, y, 0.0]), 640, 480)
            assert 0 <= u < 640 and 0 <= v < 480 and z > 0, (x, y, u, v)


def test_segmentation_names_the_objects(make_world: MakeWorld) -> None:
    world = make_world("complex")
    names = world.segmentation_names()
    assert sorted(names.values()) == sorted(
        ["red_cube_3", "blue_cube_4", "red_case_2", "blue_case_1", "yellow_rectangle_5", "green_rectangle_0"]
    )
    assert sorted(names) == list(range(6))


def test_projected_markers_land_on_their_object_and_their_detection(make_world: MakeWorld) -> None:
    world = make_world("complex")
    w, h = 640, 480
    rgb = world.render("top", "rgb", w, h)
    seg = world.render("top", "segmentation", w, h)
    depth = world.render("top", "depth", w, h)
    corners, ids, _ = cv2.aruco.ArucoDetector(aruco_dictionary()).detectMarkers(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))
    assert ids is not None
    detected = {str(int(i)): c.reshape(4, 2) for i, c in zip(ids.ravel(), corners, strict=True)}
    names = world.segmentation_names()
    poses = world.ground_truth_marker_poses()
    for marker, centre in world.ground_truth_markers().items():
        (u, v), z = project(world, "top", centre, w, h)
        spec = world.layout.by_marker(int(marker))
        assert names[int(seg[round(v), round(u)])].startswith(spec.name)
        assert depth[round(v), round(u)] == pytest.approx(z, abs=0.003)
        assert np.linalg.norm(detected[marker].mean(axis=0) - (u, v)) < 1.0
        # Corner 0 of an ArUco marker is its image's top-left: (-s/2, +s/2) in the marker frame.
        half = 0.015
        for k, (mx, my) in enumerate(((-half, half), (half, half), (half, -half), (-half, -half))):
            corner = poses[marker] @ np.array([mx, my, 0.0, 1.0])
            (cu, cv_), _ = project(world, "top", corner[:3], w, h)
            assert np.linalg.norm(detected[marker][k] - (cu, cv_)) < 1.5, (marker, k)


def test_wrist_camera_looks_along_the_approach_axis_beside_the_tcp(make_world: MakeWorld) -> None:
    world = make_world("simple")
    tcp, rot = world.tcp_pose()
    T = world.T_world_camera("wrist")
    np.testing.assert_allclose(T[:3, 2], rot[:, 2], atol=1e-9)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
    offset = T[:3, 3] - tcp
    beside = offset - rot[:, 2] * (offset @ rot[:, 2])
    assert 0.04 < np.linalg.norm(beside) < 0.09


def test_intrinsics_follow_the_fovy(make_world: MakeWorld) -> None:
    world = make_world("simple")
    K = world.camera_intrinsics("wrist", 640, 480)
    f = 240 / np.tan(np.radians(60) / 2)
    np.testing.assert_allclose(K, [[f, 0, 319.5], [0, f, 239.5], [0, 0, 1]])


def test_renderers_are_reused_per_size_and_closed(make_world: MakeWorld) -> None:
    world = make_world("simple")
    first = world.render("front", "rgb", 160, 120)
    world.render("top", "depth", 160, 120)
    world.render("top", "rgb", 80, 60)
    assert len(world._renderers._renderers) == 2
    world.close()
    assert len(world._renderers._renderers) == 0
    np.testing.assert_array_equal(world.render("front", "rgb", 160, 120), first)


def test_bad_camera_kind_or_size_is_a_usage_error(make_world: MakeWorld) -> None:
    world = make_world("simple")
    with pytest.raises(UsageError, match="unknown camera 'side'; choose one of: wrist, top, front"):
        world.render("side")
    with pytest.raises(UsageError, match="unknown camera"):
        world.T_world_camera("side")
    with pytest.raises(UsageError, match="unknown camera"):
        world.camera_intrinsics("side", 640, 480)
    with pytest.raises(UsageError, match="rgb, depth, segmentation"):
        world.render("top", "normals")  # type: ignore[arg-type]
    with pytest.raises(UsageError, match=r"width must be an integer 1\.\.1280"):
        world.render("top", "rgb", 0, 480)


def test_unknown_gl_back_end_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MUJOCO_GL", "vulkan")
    with pytest.raises(SimError, match="egl, osmesa, glfw"):
        gl_context_class()
