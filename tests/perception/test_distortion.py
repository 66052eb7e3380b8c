"""Lens distortion and photographs: frames rendered through a distortion model, 1920x1080
JPEG photos with a camera.json holding K, dist and an optional pose."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from leracs.cli import perception as perception_cli
from leracs.perception.camera import CameraInfo, undistorted
from leracs.perception.errors import CameraError
from leracs.perception.folder_camera import FolderCamera
from leracs.perception.markers import MarkerDetector
from leracs.perception.pipeline import perceive
from leracs.perception.sim_camera import SimCamera
from tests.perception.distorted import distorted, upscaled, write_photo


def _markers_mm(detections, truth: dict[str, np.ndarray]) -> dict[str, float]:
    return {d.key: 1e3 * float(np.linalg.norm(d.position_m - truth[d.key])) for d in detections if d.key in truth}


def test_distorted_render_gives_marker_positions_within_5_mm(make_world) -> None:
    world = make_world("complex", 11)
    frame = SimCamera(world, "top", width=1280, height=960).frame()
    lens = distorted(frame)
    truth = world.ground_truth_markers()
    errors = _markers_mm(MarkerDetector().detect(lens), truth)
    assert set(errors) == set(truth)
    assert max(errors.values()) < 5.0, errors
    # Ignoring the lens model puts the outer markers off by more.
    pinhole = _markers_mm(MarkerDetector().detect(type(lens)(**{**lens.__dict__, "dist": None})), truth)
    assert max(pinhole.values()) > max(errors.values())


def test_undistorting_a_pinhole_frame_changes_nothing(make_world) -> None:
    frame = SimCamera(make_world("simple", 2), "top", width=160, height=120).frame()
    assert undistorted(frame) is frame


def test_camera_json_takes_dist_and_no_pose(tmp_path: Path) -> None:
    path = tmp_path / "camera.json"
    path.write_text(json.dumps({"K": np.eye(3).tolist(), "dist": [0.1, 0.0, 0.0, 0.0, 0.0], "width": 4, "height": 3}))
    info = CameraInfo.read(path)
    assert info.dist == [0.1, 0.0, 0.0, 0.0, 0.0] and not info.has_pose
    path.write_text(json.dumps({"K": np.eye(3).tolist(), "dist": [0.1, 0.2, 0.3], "width": 4, "height": 3}))
    with pytest.raises(CameraError, match="4, 5, 8, 12 or 14 coefficients"):
        CameraInfo.read(path)


@pytest.fixture
def photo(make_world, tmp_path: Path):
    """A 1920x1080 JPEG photo of complex seed 5 through a lens, with K, dist and a pose."""
    world = make_world("complex", 5)
    frame = SimCamera(world, "top", width=1280, height=720, depth=False).frame()
    return world, distorted(upscaled(frame, 1920, 1080))


def test_photo_with_pose_gives_the_environment(photo, tmp_path: Path) -> None:
    world, lens = photo
    folder = write_photo(lens, tmp_path / "photo")
    frame = FolderCamera(folder).frame()
    assert (frame.width, frame.height) == (1920, 1080) and frame.dist is not None and frame.depth is None
    result = perceive(frame)
    truth = world.ground_truth_environment()
    assert truth.differences(result.environment, case_on_equals_inside=False) == []
    errors = _markers_mm(result.detections, world.ground_truth_markers())
    assert max(errors.values()) < 20.0, errors  # PnP alone, no depth


def test_detect_prints_the_environment_of_a_photo_with_objects_file(photo, tmp_path: Path) -> None:
    world, lens = photo
    folder = write_photo(lens, tmp_path / "photo", pose=False)
    app = typer.Typer()
    perception_cli.register(app)
    objects = Path(__file__).resolve().parents[2] / "src/leracs/perception/catalogues/tabletop.json"
    result = CliRunner().invoke(
        app, ["detect", "--folder", str(folder), "--objects", str(objects), "--out", str(tmp_path / "out")]
    )
    assert result.exit_code == 0, result.output
    assert "no camera pose: positions in the camera frame" in result.output
    environment = json.loads((tmp_path / "out" / "environment.json").read_text())
    # Without pose and depth the heights are coarse: colours, ids and relations must be
    # right (every object stands on the table); kinds are checked with a pose above.
    truth = world.ground_truth_environment()
    want = sorted((e.marker_id, e.name.split("_")[0]) for e in truth.objects)
    got = sorted((n.split('"')[1], n.strip("<").split("_")[0]) for n in environment["objects"])
    assert got == want
    assert set(environment["object_states"].values()) == {"on_something(<table>)"}
    markers = json.loads((tmp_path / "out" / "markers.json").read_text())
    assert set(markers) == {str(m) for m in world.layout.marker_ids()}
    assert "fuse" not in result.output
