"""Test photographs made from the simulator: a frame resampled through an OpenCV lens
distortion model (what a real lens does to the pinhole image), optionally upscaled to
1920x1080 and JPEG-encoded, written as a replay folder with its camera.json."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

from leracs.perception.camera import Frame

#: A moderate barrel distortion like a stereo camera's left lens (k1 k2 p1 p2 k3).
LENS_DIST = (-0.12, 0.06, 0.0008, -0.0006, -0.012)


def upscaled(frame: Frame, width: int, height: int) -> Frame:
    """*frame* resized to width x height with K scaled to match (pixel centres kept)."""
    sx, sy = width / frame.width, height / frame.height
    K = np.asarray(frame.K, float).copy()
    K[0, 0], K[1, 1] = K[0, 0] * sx, K[1, 1] * sy
    K[0, 2], K[1, 2] = (K[0, 2] + 0.5) * sx - 0.5, (K[1, 2] + 0.5) * sy - 0.5
    rgb = cv2.resize(frame.rgb, (width, height), interpolation=cv2.INTER_CUBIC)
    depth = None if frame.depth is None else cv2.resize(frame.depth, (width, height), interpolation=cv2.INTER_NEAREST)
    return Frame(rgb=rgb, K=K, T_world_camera=frame.T_world_camera, depth=depth, camera=frame.camera)


def distorted(frame: Frame, dist: tuple[float, ...] = LENS_DIST) -> Frame:
    """The image a lens with OpenCV coefficients *dist* (and the frame's K) would take of
    the pinhole *frame*: each output pixel samples the pinhole image where its ray goes."""
    h, w = frame.height, frame.width
    K = np.asarray(frame.K, float)
    grid = np.stack(np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64)), axis=-1)
    ideal = cv2.undistortPoints(grid.reshape(-1, 1, 2), K, np.asarray(dist, float), P=K).reshape(h, w, 2)
    map_x, map_y = ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32)
    rgb = cv2.remap(frame.rgb, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    depth = None
    if frame.depth is not None:
        depth = cv2.remap(frame.depth, map_x, map_y, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    return Frame(rgb=rgb, K=K, T_world_camera=frame.T_world_camera, depth=depth, camera=frame.camera,
                 dist=np.asarray(dist, float))


def write_photo(frame: Frame, folder: Path, *, pose: bool = True, quality: int = 90) -> Path:
    """Write *frame* as ``rgb.jpg`` (JPEG, *quality*) and ``camera.json`` with K, dist and,
    if *pose*, T_world_camera; no depth (a photograph)."""
    folder.mkdir(parents=True, exist_ok=True)
    ok, buffer = cv2.imencode(".jpg", frame.rgb[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    assert ok
    (folder / "rgb.jpg").write_bytes(buffer.tobytes())
    camera: dict[str, object] = {
        "K": np.asarray(frame.K, float).tolist(),
        "dist": None if frame.dist is None else np.asarray(frame.dist, float).tolist(),
        "width": frame.width,
        "height": frame.height,
        "name": "zed_left",
    }
    if pose:
        camera["T_world_camera"] = np.asarray(frame.T_world_camera, float).tolist()
    (folder / "camera.json").write_text(json.dumps(camera, indent=2))
    return folder
