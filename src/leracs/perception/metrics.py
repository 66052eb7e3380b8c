"""Labeling metrics: precision, recall and F1 of grounded labels against ground truth.

A segment is a true positive when its mask overlaps the mask of one ground-truth object
with IoU >= ``iou_threshold`` and its label names that object (same name; the same
marker id where the label gives one). Each ground-truth object is matched at most once
(segments taken best score first); the other segments are false positives, and the
ground-truth objects visible in the image but left unmatched are false negatives.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from leracs.perception.segmenter import Segment, label_entity
from leracs.scene.entities import Entity

IOU_THRESHOLD = 0.5
#: Ground-truth objects with fewer visible pixels than this are not expected to be found.
MIN_VISIBLE_PX = 30


def mask_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two (H, W) bool masks (0 when both are empty)."""
    union = int(np.logical_or(a, b).sum())
    return float(np.logical_and(a, b).sum()) / union if union else 0.0


def label_matches(label: str, truth: Entity) -> bool:
    """Whether *label* names *truth*: the same name and, if the label gives one, marker id."""
    entity = label_entity(label)
    if entity is None or entity.name != truth.name:
        return False
    return entity.marker_id is None or entity.marker_id == truth.marker_id


@dataclass(frozen=True)
class Match:
    """What one segment was judged: its best ground-truth object and the IoU with it."""

    label: str
    truth: Entity | None
    iou: float
    correct: bool


@dataclass(frozen=True)
class LabelScores:
    """Counts and rates; rates are 1.0 where nothing was asked and nothing found."""

    true_positives: int
    false_positives: int
    false_negatives: int
    matches: tuple[Match, ...] = field(default=())

    @property
    def precision(self) -> float:
        found = self.true_positives + self.false_positives
        return self.true_positives / found if found else float(self.false_negatives == 0)

    @property
    def recall(self) -> float:
        expected = self.true_positives + self.false_negatives
        return self.true_positives / expected if expected else float(self.false_positives == 0)

    @property
    def f1(self) -> float:
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r else 0.0

    def __add__(self, other: LabelScores) -> LabelScores:
        return LabelScores(
            self.true_positives + other.true_positives,
            self.false_positives + other.false_positives,
            self.false_negatives + other.false_negatives,
            self.matches + other.matches,
        )

    def summary(self) -> dict[str, float]:
        return {
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
            "true_positives": self.true_positives,
            "false_positives": self.false_positives,
            "false_negatives": self.false_negatives,
        }


def ground_truth_masks(
    segmentation: np.ndarray, names: Mapping[int, Entity], *, min_visible_px: int = MIN_VISIBLE_PX
) -> dict[Entity, np.ndarray]:
    """Masks of the objects visible in a segmentation image (H, W) int (ids -> entities)."""
    out: dict[Entity, np.ndarray] = {}
    for seg_id, entity in names.items():
        mask = segmentation == seg_id
        if int(mask.sum()) >= min_visible_px:
            out[entity] = mask
    return out


def score_image(
    segments: Sequence[Segment], truth: Mapping[Entity, np.ndarray], *, iou_threshold: float = IOU_THRESHOLD
) -> LabelScores:
    """Precision / recall counts of one image's segments against its ground-truth masks."""
    unmatched = dict(truth)
    tp = fp = 0
    matches: list[Match] = []
    for seg in sorted(segments, key=lambda s: -s.score):
        best: tuple[float, Entity] | None = None
        for entity, mask in truth.items():
            iou = mask_iou(seg.mask, mask)
            if best is None or iou > best[0]:
                best = (iou, entity)
        correct = (
            best is not None
            and best[0] >= iou_threshold
            and best[1] in unmatched
            and label_matches(seg.label, best[1])
        )
        if correct:
            assert best is not None
            tp += 1
            del unmatched[best[1]]
        else:
            fp += 1
        matches.append(Match(seg.label, None if best is None else best[1], 0.0 if best is None else best[0], correct))
    return LabelScores(tp, fp, len(unmatched), tuple(matches))


def aggregate(scores: Iterable[LabelScores]) -> LabelScores:
    """Pooled counts over images (micro-averaged rates)."""
    total = LabelScores(0, 0, 0)
    for s in scores:
        total = total + s
    return total


def mean_rates(scores: Sequence[LabelScores]) -> dict[str, float]:
    """Per-image rates averaged over images (macro), as the thesis reports per trial."""
    if not scores:
        return {"precision": 0.0, "recall": 0.0, "f1": 0.0}
    return {
        "precision": float(np.mean([s.precision for s in scores])),
        "recall": float(np.mean([s.recall for s in scores])),
        "f1": float(np.mean([s.f1 for s in scores])),
    }
