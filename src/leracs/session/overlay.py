"""The detection view (thesis Fig. 8c): a box, a label and a mask per manipulable object."""

from __future__ import annotations

import numpy as np

from leracs.perception.camera import Frame
from leracs.perception.segmenter import Segmenter, make_segmenter, overlay
from leracs.scene.environment import Environment


def detection_overlay(frame: Frame, environment: Environment, segmenter: Segmenter | None = None) -> np.ndarray:
    """An (H, W, 3) uint8 copy of the frame with the objects of *environment* grounded:
    each mask tinted, its box drawn, its label and score written."""
    grounder = segmenter if segmenter is not None else make_segmenter("marker")
    segments = grounder.segment(frame, [str(o) for o in environment.objects])
    return overlay(frame.rgb, segments)
