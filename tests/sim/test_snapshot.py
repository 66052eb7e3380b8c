"""write_snapshot writes images, depth, segmentation, environment and camera files."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from leracs.errors import UsageError
from leracs.scene import Environment
from leracs.sim import World, write_snapshot

MakeWorld = Callable[..., World]


def test_snapshot_files(make_world: MakeWorld, tmp_path: Path) -> None:
    world = make_world("complex", 3)
    paths = write_snapshot(world, "wrist", tmp_path / "snap", width=160, height=120)
    assert {p.name for p in paths.values()} == {
        "rgb.png",
        "depth.npy",
        "depth.png",
        "segmentation.npy",
        "segmentation.png",
        "environment.json",
        "camera.json",
    }
    assert all(p.parent == tmp_path / "snap" and p.is_file() for p in paths.values())
    rgb = np.asarray(Image.open(paths["rgb"]))
    assert rgb.shape == (120, 160, 3)
    np.testing.assert_array_equal(rgb, world.render("wrist", "rgb", 160, 120))
    depth = np.load(paths["depth"])
    assert depth.dtype == np.float32 and depth.shape == (120, 160)
    assert np.asarray(Image.open(paths["depth_preview"])).shape == (120, 160)
    seg = np.load(paths["segmentation"])
    assert seg.dtype == np.int32 and set(np.unique(seg)) <= {-1, 0, 1, 2, 3, 4, 5}
    assert np.asarray(Image.open(paths["segmentation_preview"])).shape == (120, 160, 3)
    env = Environment.loads(paths["environment"].read_text())
    assert env == world.ground_truth_environment()
    camera = json.loads(paths["camera"].read_text())
    assert camera["width"] == 160 and camera["height"] == 120 and camera["camera"] == "wrist"
    np.testing.assert_allclose(camera["K"], world.camera_intrinsics("wrist", 160, 120))
    np.testing.assert_allclose(camera["T_world_camera"], world.T_world_camera("wrist"))
    assert camera["segmentation_names"]["4"] == "yellow_rectangle_5"


def test_snapshot_of_an_unknown_camera_names_the_cameras(make_world: MakeWorld, tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="choose one of: wrist, top, front"):
        write_snapshot(make_world("simple"), "ceiling", tmp_path)
    assert not any(tmp_path.iterdir())
