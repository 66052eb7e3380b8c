from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from leracs.perception.camera import CameraInfo, Frame, backproject, project
from leracs.perception.errors import CameraError
from leracs.perception.folder_camera import FolderCamera, write_frame
from leracs.perception.opencv_camera import OpenCVCamera, nominal_intrinsics
from tests.perception.synthetic import intrinsics, look_down_camera, marker_frame


def test_backproject_and_project_are_inverse() -> None:
    K = intrinsics(160, 120)
    T = look_down_camera((0.4, 0.1, 0.7), tilt_rad=0.3)
    depth = np.full((120, 160), 0.65, np.float32)
    depth[0, 0] = 0.0  # unknown
    points = backproject(depth, K, T)
    assert np.isnan(points[0, 0]).all()
    uv = project(points[60:62, 80:82].reshape(-1, 3), K, T)
    np.testing.assert_allclose(uv, [[80, 60], [81, 60], [80, 61], [81, 61]], atol=1e-6)


def test_project_marks_points_behind_the_camera() -> None:
    T = look_down_camera((0.5, 0.0, 0.8))
    uv = project(np.array([[0.5, 0.0, 1.5]]), intrinsics(), T)
    assert np.isnan(uv).all()


def test_frame_rejects_wrong_shapes() -> None:
    K = intrinsics(32, 24)
    with pytest.raises(CameraError, match="uint8"):
        Frame(rgb=np.zeros((24, 32, 3), np.float32), K=K)
    with pytest.raises(CameraError, match="depth"):
        Frame(rgb=np.zeros((24, 32, 3), np.uint8), K=K, depth=np.zeros((10, 10), np.float32))
    with pytest.raises(CameraError, match="no depth"):
        Frame(rgb=np.zeros((24, 32, 3), np.uint8), K=K).points_world()


def test_folder_camera_replays_written_frames(tmp_path: Path) -> None:
    first = marker_frame([(3, (0.5, 0.0, 0.045), 0.2)], width=160, height=120)
    second = marker_frame([(4, (0.45, 0.05, 0.045), 0.0)], width=160, height=120, with_depth=False)
    write_frame(first, tmp_path, "_0001")
    write_frame(second, tmp_path, "_0002")
    camera = FolderCamera(tmp_path, loop=False)
    assert len(camera) == 2
    a, b = camera.frame(), camera.frame()
    np.testing.assert_array_equal(a.rgb, first.rgb)
    assert a.depth is not None and np.allclose(a.depth, first.depth)
    np.testing.assert_allclose(a.K, first.K)
    np.testing.assert_allclose(a.T_world_camera, first.T_world_camera)
    assert b.depth is None
    with pytest.raises(CameraError, match="end"):
        camera.frame()


def test_folder_camera_reads_a_simulator_snapshot(tmp_path: Path, make_world) -> None:
    from leracs.sim import write_snapshot

    world = make_world("simple", 0)
    write_snapshot(world, "top", tmp_path, width=160, height=120)
    frame = FolderCamera(tmp_path).frame()
    assert frame.rgb.shape == (120, 160, 3)
    assert frame.depth is not None and frame.camera == "top"
    np.testing.assert_allclose(frame.T_world_camera, world.T_world_camera("top"), atol=1e-9)


def test_folder_camera_errors_name_what_is_expected(tmp_path: Path) -> None:
    with pytest.raises(CameraError, match="does not exist"):
        FolderCamera(tmp_path / "nope")
    with pytest.raises(CameraError, match="rgb"):
        FolderCamera(tmp_path)
    frame = marker_frame([], width=64, height=48)
    write_frame(frame, tmp_path)
    (tmp_path / "camera.json").unlink()
    with pytest.raises(CameraError, match=r"camera\.json"):
        FolderCamera(tmp_path).frame()
    (tmp_path / "camera.json").write_text(json.dumps({"K": [[1, 0], [0, 1]], "width": 64, "height": 48}))
    with pytest.raises(CameraError, match="3x3"):
        FolderCamera(tmp_path).frame()
    info = CameraInfo(K=intrinsics(32, 24).tolist(), width=32, height=24)
    info.write(tmp_path / "camera.json")
    with pytest.raises(CameraError, match="64x48"):
        FolderCamera(tmp_path).frame()


def test_opencv_camera_without_a_device_fails_cleanly() -> None:
    with pytest.raises(CameraError, match="camera index"):
        OpenCVCamera(-1)
    with pytest.raises(CameraError, match="cannot open camera index 57"):
        OpenCVCamera(57, timeout_s=0.5)


def test_nominal_intrinsics_centre_and_focal_length() -> None:
    K = nominal_intrinsics(640, 480, hfov_deg=90.0)
    assert K[0, 0] == pytest.approx(320.0)
    assert (K[0, 2], K[1, 2]) == (319.5, 239.5)
