"""COCO dataset export of grounded labels (the thesis's "automatic labeling").

A dataset folder holds ``images/NNNNNN.png``, ``masks/NNNNNN.png`` (16-bit: pixel value k
is the k-th annotation of that image, 0 none), and ``annotations.json`` in the COCO
detection format (polygons from each mask's outer contours, bbox [x, y, w, h], area,
score, and the label and marker id as extra fields). Categories are entity names without
marker ids (``red_cube``). A second COCO file can hold the simulator's ground truth.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from leracs.perception.segmenter import Segment, box_of, label_entity
from leracs.scene.entities import Entity


def mask_polygons(mask: np.ndarray) -> list[list[float]]:
    """Outer contours of a (H, W) bool mask as COCO polygons [x0, y0, x1, y1, ...] (px)."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    out = []
    for contour in contours:
        if len(contour) >= 3:
            out.append([float(v) for v in contour.reshape(-1, 2).ravel()])
    return out


@dataclass
class CocoDataset:
    """An in-memory COCO dataset that :meth:`write` saves to a folder."""

    description: str = "LERACS automatic labels"
    images: list[dict[str, Any]] = field(default_factory=list)
    annotations: list[dict[str, Any]] = field(default_factory=list)
    categories: dict[str, int] = field(default_factory=dict)
    _pixels: dict[int, np.ndarray] = field(default_factory=dict)
    _masks: dict[int, np.ndarray] = field(default_factory=dict)

    def add_image(self, rgb: np.ndarray, *, meta: Mapping[str, Any] | None = None) -> int:
        """Add an image (H, W, 3) uint8; returns its id."""
        image_id = len(self.images) + 1
        h, w = rgb.shape[:2]
        self.images.append(
            {"id": image_id, "file_name": f"images/{image_id:06d}.png", "width": w, "height": h, **(meta or {})}
        )
        self._pixels[image_id] = rgb
        self._masks[image_id] = np.zeros((h, w), np.uint16)
        return image_id

    def add_annotation(self, image_id: int, label: str, mask: np.ndarray, score: float = 1.0) -> None:
        """Add one mask of *label* (``<red_cube(marker_id:"3")>`` or words) to image *image_id*."""
        box = box_of(mask)
        if box is None:
            return
        entity = label_entity(label) or Entity(name=label.strip().replace(" ", "_") or "object")
        category = self.categories.setdefault(entity.name, len(self.categories) + 1)
        x0, y0, x1, y1 = box
        instance = self._masks[image_id]
        index = int(instance.max()) + 1
        instance[mask & (instance == 0)] = index
        self.annotations.append(
            {
                "id": len(self.annotations) + 1,
                "image_id": image_id,
                "category_id": category,
                "segmentation": mask_polygons(mask),
                "area": int(mask.sum()),
                "bbox": [x0, y0, x1 - x0 + 1, y1 - y0 + 1],
                "iscrowd": 0,
                "score": float(score),
                "label": str(entity),
                "marker_id": entity.marker_id,
                "mask_index": index,
            }
        )

    def add_segments(self, image_id: int, segments: Sequence[Segment]) -> None:
        for seg in segments:
            self.add_annotation(image_id, seg.label, seg.mask, seg.score)

    def to_dict(self) -> dict[str, Any]:
        return {
            "info": {"description": self.description, "version": "1.0"},
            "licenses": [],
            "images": self.images,
            "annotations": self.annotations,
            "categories": [
                {"id": i, "name": name, "supercategory": "object"}
                for name, i in sorted(self.categories.items(), key=lambda kv: kv[1])
            ],
        }

    def write(self, folder: Path, *, name: str = "annotations.json", images: bool = True) -> Path:
        """Write the JSON (and, with *images*, the image and mask PNGs) into *folder*."""
        folder.mkdir(parents=True, exist_ok=True)
        if images:
            (folder / "images").mkdir(exist_ok=True)
            (folder / "masks").mkdir(exist_ok=True)
            for image in self.images:
                rgb = self._pixels[image["id"]]
                cv2.imwrite(str(folder / image["file_name"]), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
                cv2.imwrite(str(folder / "masks" / f"{image['id']:06d}.png"), self._masks[image["id"]])
        path = folder / name
        path.write_text(json.dumps(self.to_dict(), indent=1))
        return path


def read_coco(path: Path) -> dict[str, Any]:
    """Read a COCO JSON file written by :meth:`CocoDataset.write`."""
    data: dict[str, Any] = json.loads(Path(path).read_text())
    return data
