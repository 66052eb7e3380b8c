"""Replay a folder of images as a camera (tests, recorded sessions, simulator snapshots).

Layout of the folder: colour images ``rgb.png`` or ``rgb_<anything>.png`` (or ``.jpg``),
optional depth ``depth<same suffix>.npy`` ((H, W) float metres), and ``camera.json``
(:class:`CameraInfo`) for all frames or ``camera<same suffix>.json`` per frame. A snapshot
folder written by ``leracs snapshot`` is a valid one-frame replay folder.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from leracs.perception.camera import CameraInfo, Frame
from leracs.perception.errors import CameraError

_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")


class FolderCamera:
    """Frames read in name order from *folder*; after the last it starts again if *loop*."""

    def __init__(self, folder: Path, *, loop: bool = True, name: str | None = None) -> None:
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise CameraError(f"replay folder {self.folder} does not exist")
        self.images = sorted(
            p for p in self.folder.iterdir()
            if p.suffix.lower() in _IMAGE_SUFFIXES and p.stem.startswith("rgb")
        )
        if not self.images:
            raise CameraError(
                f"no rgb*.png or rgb*.jpg images in {self.folder}; name the colour images rgb.png "
                "or rgb_0001.png"
            )
        self.loop = loop
        self.name = name or self.folder.name
        self._next = 0

    def __len__(self) -> int:
        return len(self.images)

    def frame(self) -> Frame:
        if self._next >= len(self.images):
            if not self.loop:
                raise CameraError(f"replay of {self.folder} is at its end ({len(self.images)} frames)")
            self._next = 0
        path = self.images[self._next]
        self._next += 1
        return self.read(path)

    def read(self, image: Path) -> Frame:
        """The frame of one colour image of the folder, with its depth and camera file."""
        bgr = cv2.imread(str(image), cv2.IMREAD_COLOR)
        if bgr is None:
            raise CameraError(f"cannot read image {image}")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        suffix = image.stem[len("rgb"):]
        info = self._camera_info(suffix)
        if (info.width, info.height) != (rgb.shape[1], rgb.shape[0]):
            raise CameraError(
                f"{image.name} is {rgb.shape[1]}x{rgb.shape[0]} but its camera file says "
                f"{info.width}x{info.height}"
            )
        depth = None
        depth_path = self.folder / f"depth{suffix}.npy"
        if depth_path.exists():
            try:
                depth = np.load(depth_path, allow_pickle=False).astype(np.float32)
            except (OSError, ValueError) as exc:
                raise CameraError(f"cannot read depth {depth_path}: {exc}") from None
        return Frame(
            rgb=rgb,
            K=info.K_array,
            T_world_camera=info.T_array,
            depth=depth,
            camera=info.name,
            dist=info.dist_array,
            has_pose=info.has_pose,
        )

    def _camera_info(self, suffix: str) -> CameraInfo:
        for candidate in (self.folder / f"camera{suffix}.json", self.folder / "camera.json"):
            if candidate.exists():
                return CameraInfo.read(candidate)
        raise CameraError(
            f"no camera.json in {self.folder}; it must give K (3x3), width, height, and may give dist "
            "(k1 k2 p1 p2 k3 ...) and T_world_camera (4x4)"
        )

    def close(self) -> None:
        self._next = 0


def write_frame(frame: Frame, folder: Path, suffix: str = "") -> dict[str, Path]:
    """Write *frame* as ``rgb<suffix>.png``, ``depth<suffix>.npy`` and ``camera<suffix>.json``."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = {"rgb": folder / f"rgb{suffix}.png", "camera": folder / f"camera{suffix}.json"}
    cv2.imwrite(str(paths["rgb"]), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
    frame.info.write(paths["camera"])
    if frame.depth is not None:
        paths["depth"] = folder / f"depth{suffix}.npy"
        np.save(paths["depth"], frame.depth.astype(np.float32))
    return paths
