"""Grounding: labels in, per object a mask, a box, a score and the label out.

A label is what the interpreter called an object, in the thesis notation
(``<red_cube(marker_id:"3")>``) or as plain words (``red cube``). Each
:class:`Segmenter` returns at most one :class:`Segment` per label it can ground.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import cv2
import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.errors import SegmenterError
from leracs.registry import BackendConfig, Registry, UnknownNameError
from leracs.scene.entities import Entity, EntityNameError


@dataclass(frozen=True)
class Segment:
    """One grounded label: mask (H, W) bool, box (x0, y0, x1, y1) px inclusive, score 0..1."""

    label: str
    mask: np.ndarray
    box_xyxy: tuple[int, int, int, int]
    score: float

    @property
    def entity(self) -> Entity | None:
        return label_entity(self.label)

    @property
    def area_px(self) -> int:
        return int(self.mask.sum())


class Segmenter(Protocol):
    """Grounds labels in a frame."""

    name: str

    def segment(self, frame: Frame, labels: Sequence[str]) -> list[Segment]: ...


def label_entity(label: str) -> Entity | None:
    """The entity a label names (``red cube`` -> ``<red_cube>``), or None if it names none."""
    try:
        return Entity.parse(label)
    except EntityNameError:
        return None


def label_text(label: str) -> str:
    """Plain words for a text-prompted detector: ``<red_cube(marker_id:"3")>`` -> ``red cube``."""
    entity = label_entity(label)
    return entity.name.replace("_", " ") if entity is not None else label.strip()


def box_of(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    """Tight box (x0, y0, x1, y1) of a mask, inclusive pixel indices; None if empty."""
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(mask.any(axis=0))
    return int(cols[0]), int(rows[0]), int(cols[-1]), int(rows[-1])


_PALETTE = np.array(
    [(230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48), (145, 30, 180),
     (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212), (0, 128, 128), (170, 110, 40)],
    dtype=np.uint8,
)


def overlay(rgb: np.ndarray, segments: Sequence[Segment], alpha: float = 0.5) -> np.ndarray:
    """A copy of *rgb* (H, W, 3) with each mask tinted, its box drawn and "label score" written."""
    image = rgb.astype(np.float32).copy()
    for i, seg in enumerate(segments):
        colour = _PALETTE[i % len(_PALETTE)].astype(np.float32)
        image[seg.mask] = (1 - alpha) * image[seg.mask] + alpha * colour
    out = np.ascontiguousarray(np.clip(image, 0, 255).astype(np.uint8))
    scale = max(0.4, out.shape[0] / 800.0)  # 0.6 at 480 px high: readable where the page shrinks the image
    thick = max(1, round(1.6 * scale))
    for i, seg in enumerate(segments):
        colour = tuple(int(c) for c in _PALETTE[i % len(_PALETTE)])
        x0, y0, x1, y1 = seg.box_xyxy
        cv2.rectangle(out, (x0, y0), (x1, y1), colour, 2)
        text = f"{label_text(seg.label)} {seg.score:.2f}"
        org = (x0, max(round(30 * scale), y0 - 4))
        cv2.putText(out, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thick + 2, cv2.LINE_AA)
        cv2.putText(out, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, thick, cv2.LINE_AA)
    return out


class MarkerSegmenterConfig(BackendConfig):
    """The marker segmenter takes no options (it reads the scene description)."""


class TransformersSegmenterConfig(BackendConfig):
    """Models: a local directory or a cached Hugging Face name; a field left out takes the
    segmenter's default, ``segmenter_model=None`` (or ``"none"``) keeps boxes as masks."""

    detector_model: str | Path | None = None
    segmenter_model: str | Path | None = None
    box_threshold: float | None = None
    device: str | None = None
    cache_dir: Path | None = None


def _marker_factory(config: MarkerSegmenterConfig) -> Segmenter:
    from leracs.perception.marker_segmenter import MarkerSegmenter

    return MarkerSegmenter()


def _transformers_factory(config: TransformersSegmenterConfig) -> Segmenter:
    from leracs.perception.transformers_segmenter import TransformersSegmenter

    options: dict[str, Any] = dict(config.model_dump(include=config.model_fields_set))
    if options.get("segmenter_model") == "none":
        options["segmenter_model"] = None
    return TransformersSegmenter(**options)


#: Segmenter backends by name: ``marker`` (default, no weights) and ``transformers``.
SEGMENTERS: Registry[Segmenter] = Registry("segmenter")
SEGMENTERS.register("marker", _marker_factory, config=MarkerSegmenterConfig)
SEGMENTERS.register("transformers", _transformers_factory, config=TransformersSegmenterConfig)


def make_segmenter(name: str = "marker", **options: Any) -> Segmenter:
    """The segmenter *name* built with *options* (validated by its config); an unknown name
    is a SegmenterError that lists the names."""
    try:
        return SEGMENTERS.create(SEGMENTERS.config(name, **options))
    except UnknownNameError as exc:
        raise SegmenterError(str(exc)) from None
