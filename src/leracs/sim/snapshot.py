"""Write what one camera sees, with the ground truth, to a folder.

Files: ``rgb.png``; ``depth.npy`` (float32 metres along the optical axis) and a
``depth.png`` preview (near bright, far dark, 8 bit); ``segmentation.npy`` (int32 ids,
-1 background) and a colour-coded ``segmentation.png``; ``environment.json`` (thesis
format); ``camera.json`` (K, T_world_camera, width, height and the segment names).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image

from leracs.logs import timed
from leracs.registry import UnknownNameError
from leracs.sim.cameras import CAMERAS

if TYPE_CHECKING:
    from leracs.sim.world import World

log = logging.getLogger(__name__)


def segmentation_palette(count: int) -> np.ndarray:
    """(count + 1, 3) uint8 colours: row 0 for the background (-1), then one per id."""
    rng = np.random.default_rng(7)
    colours = rng.integers(60, 256, size=(count + 1, 3), dtype=np.uint8)
    colours[0] = 0
    return colours


def depth_preview(depth_m: np.ndarray) -> np.ndarray:
    """(H, W) uint8: 255 at the nearest valid depth, 0 at the farthest and at the far plane."""
    finite = np.isfinite(depth_m) & (depth_m > 0)
    far = float(np.max(depth_m[finite])) if finite.any() else 1.0
    valid = finite & (depth_m < far * 0.999)
    if not valid.any():
        return np.zeros(depth_m.shape, dtype=np.uint8)
    lo, hi = float(depth_m[valid].min()), float(depth_m[valid].max())
    scaled = np.zeros(depth_m.shape, dtype=np.float64)
    scaled[valid] = 1.0 - (depth_m[valid] - lo) / max(hi - lo, 1e-6)
    return (scaled * 230 + np.where(valid, 25, 0)).astype(np.uint8)


def write_snapshot(
    world: World, camera: str, out_dir: Path | str, width: int = 640, height: int = 480
) -> dict[str, Path]:
    """Render *camera* and write the files above into *out_dir* (created if missing).

    Returns the written paths by role: rgb, depth, depth_preview, segmentation,
    segmentation_preview, environment, camera."""
    if camera not in CAMERAS:
        raise UnknownNameError("camera", camera, list(CAMERAS))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with timed(log, f"snapshot {camera} {width}x{height}: rendered rgb, depth, segmentation"):
        rgb = world.render(camera, "rgb", width, height)
        depth = world.render(camera, "depth", width, height)
        segmentation = world.render(camera, "segmentation", width, height)
    names = world.segmentation_names()
    paths = {
        "rgb": out / "rgb.png",
        "depth": out / "depth.npy",
        "depth_preview": out / "depth.png",
        "segmentation": out / "segmentation.npy",
        "segmentation_preview": out / "segmentation.png",
        "environment": out / "environment.json",
        "camera": out / "camera.json",
    }
    Image.fromarray(rgb).save(paths["rgb"])
    np.save(paths["depth"], depth)
    Image.fromarray(depth_preview(depth)).save(paths["depth_preview"])
    np.save(paths["segmentation"], segmentation)
    palette = segmentation_palette(len(names))
    Image.fromarray(palette[segmentation + 1]).save(paths["segmentation_preview"])
    paths["environment"].write_text(world.ground_truth_environment().dumps() + "\n", encoding="utf-8")
    camera_info = {
        "camera": camera,
        "width": width,
        "height": height,
        "K": world.camera_intrinsics(camera, width, height).tolist(),
        "T_world_camera": world.T_world_camera(camera).tolist(),
        "depth_unit": "m along the optical axis",
        "segmentation_names": {str(k): v for k, v in names.items()},
        "setting": world.layout.setting,
        "seed": world.layout.seed,
    }
    paths["camera"].write_text(json.dumps(camera_info, indent=2) + "\n", encoding="utf-8")
    return paths
