from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from leracs.perception.coco import CocoDataset, mask_polygons, read_coco


def test_polygons_trace_the_outline() -> None:
    mask = np.zeros((20, 30), bool)
    mask[5:10, 10:20] = True
    (polygon,) = mask_polygons(mask)
    xs, ys = polygon[0::2], polygon[1::2]
    assert (min(xs), max(xs), min(ys), max(ys)) == (10, 19, 5, 9)


def test_dataset_writes_images_masks_and_annotations(tmp_path: Path) -> None:
    dataset = CocoDataset()
    rgb = np.zeros((20, 30, 3), np.uint8)
    a = np.zeros((20, 30), bool)
    a[2:6, 2:8] = True
    b = np.zeros((20, 30), bool)
    b[10:18, 12:25] = True
    image_id = dataset.add_image(rgb, meta={"seed": 4})
    dataset.add_annotation(image_id, '<red_cube(marker_id:"3")>', a, 0.9)
    dataset.add_annotation(image_id, "blue case", b)
    dataset.add_annotation(image_id, "empty", np.zeros((20, 30), bool))
    path = dataset.write(tmp_path)
    data = read_coco(path)
    assert [c["name"] for c in data["categories"]] == ["red_cube", "blue_case"]
    assert data["images"][0]["seed"] == 4 and data["images"][0]["width"] == 30
    first, second = data["annotations"]
    assert first["bbox"] == [2, 2, 6, 4] and first["area"] == 24 and first["marker_id"] == "3"
    assert second["label"] == "<blue_case>" and second["iscrowd"] == 0
    instances = cv2.imread(str(tmp_path / "masks" / "000001.png"), cv2.IMREAD_UNCHANGED)
    assert instances.dtype == np.uint16
    assert set(np.unique(instances)) == {0, 1, 2}
    assert (instances == 1).sum() == 24
    assert (tmp_path / data["images"][0]["file_name"]).exists()
