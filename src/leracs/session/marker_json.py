"""Marker maps and images as files: JSON for the store, PNG for snapshots."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from leracs.robot.markers import MarkerInfo, MarkerMap, is_unmarked, without_explained
from leracs.scene.entities import StateKind
from leracs.scene.environment import Environment
from leracs.scene.layout import DEFAULT_SIZE_M, ObjectKind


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
    """Keep the stored markers of the objects the corrected environment still lists, and
    place an unseen object that the environment says lies under a seen one (its marker
    covered, see :func:`markers_beneath`). Unknown obstacles stay: the environment does
    not list them."""
    wanted = set(environment.marker_ids())
    kept = {k: v for k, v in markers.items() if k in wanted or is_unmarked(k)} if wanted else dict(markers)
    return without_explained({**kept, **markers_beneath(kept, environment)})


_RESTING = (StateKind.ON_SOMETHING, StateKind.INSIDE_SOMETHING)


def markers_beneath(markers: MarkerMap, environment: Environment) -> MarkerMap:
    """Estimated markers of unseen objects with a seen object on or in them: a block
    under a block, or a case with a block standing on its marker, has its marker covered.
    Its marker is taken to lie just under the seen one's bottom, centred below it and
    turned as it is (for a case the block may stand off its centre, by at most half the
    case's inner width less the block's). The first look at it once the block has gone
    (``all_update()``) replaces the estimate."""
    out: MarkerMap = {}
    for below in environment.objects:
        key = below.marker_id
        if key is None or key in markers:
            continue
        try:
            kind = ObjectKind(below.kind)
        except ValueError:
            continue
        for above in environment.objects:
            state = environment.state_of(above)
            seen = markers.get(above.marker_id or "")
            if seen is None or state is None or state.kind not in _RESTING or state.target != below:
                continue
            position_m = seen.position_m - np.array([0.0, 0.0, seen.height_m])
            out[key] = MarkerInfo(key, position_m, seen.yaw_rad, kind, DEFAULT_SIZE_M.get(kind))
            break
    return out


def save_png(path: Path, image: np.ndarray) -> None:
    array = np.asarray(image)
    if array.dtype != np.uint8:
        array = np.clip(array, 0, 255).astype(np.uint8)
    tmp = path.with_name(f".{path.name}.tmp.png")
    Image.fromarray(array).save(tmp, compress_level=1)
    tmp.replace(path)
