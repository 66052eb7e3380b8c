"""Marker maps and images as files: JSON for the store, PNG for snapshots."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.scene.environment import Environment
from leracs.scene.layout import ObjectKind


def markers_to_json(markers: MarkerMap) -> dict[str, Any]:
    """A marker map as JSON (the form StaticMarkers.from_json reads): metres, radians."""
    return {
        key: {
            "position_m": [float(v) for v in info.position_m],
            "yaw_rad": float(info.yaw_rad),
            "kind": None if info.kind is None else info.kind.value,
            "size_m": None if info.size_m is None else [float(v) for v in info.size_m],
        }
        for key, info in markers.items()
    }


def markers_from_json(data: dict[str, Any]) -> MarkerMap:
    out: MarkerMap = {}
    for key, value in data.items():
        kind = ObjectKind(value["kind"]) if value.get("kind") else None
        size: tuple[float, float, float] | None = None
        if value.get("size_m"):
            sx, sy, sz = (float(v) for v in value["size_m"])
            size = (sx, sy, sz)
        position_m = np.asarray(value["position_m"], float)
        out[str(key)] = MarkerInfo(str(key), position_m, float(value.get("yaw_rad", 0.0)), kind, size)
    return out


def markers_follow(markers: MarkerMap, environment: Environment) -> MarkerMap:
    """Keep the stored markers of the objects the corrected environment still lists."""
    wanted = set(environment.marker_ids())
    return {k: v for k, v in markers.items() if k in wanted} if wanted else dict(markers)


def save_png(path: Path, image: np.ndarray) -> None:
    array = np.asarray(image)
    if array.dtype != np.uint8:
        array = np.clip(array, 0, 255).astype(np.uint8)
    tmp = path.with_name(f".{path.name}.tmp.png")
    Image.fromarray(array).save(tmp)
    tmp.replace(path)
