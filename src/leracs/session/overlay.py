"""Drawing on images: the detection view (thesis Fig. 8c: a box, a label and a mask per
manipulable object) and the captions of recordings (sized to the image)."""

from __future__ import annotations

import cv2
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


def text_scale(image_height_px: int) -> float:
    """OpenCV font scale for captions: about 1/28 of the image height per line of text."""
    return max(0.35, image_height_px / 900.0)


def draw_caption(image: np.ndarray, top_left: str, bottom_right: str = "") -> np.ndarray:
    """A copy of *image* (H, W, 3) with *top_left* on a dark band at the top and
    *bottom_right* (e.g. the time) in the corner, both sized to the image."""
    out = np.ascontiguousarray(np.asarray(image, dtype=np.uint8).copy())
    height, width = out.shape[:2]
    scale = text_scale(height)
    thickness = max(1, round(2 * scale))
    font = cv2.FONT_HERSHEY_SIMPLEX
    if top_left:
        (_, text_h), base = cv2.getTextSize(top_left, font, scale, thickness)
        band = text_h + base + 2 * max(4, text_h // 3)
        out[:band] = (0.45 * out[:band]).astype(np.uint8)
        cv2.putText(
            out,
            top_left,
            (max(6, text_h // 2), band - base - max(3, text_h // 4)),
            font,
            scale,
            (255, 255, 255),
            thickness,
            cv2.LINE_AA,
        )
    if bottom_right:
        small = 0.8 * scale
        (text_w, text_h), base = cv2.getTextSize(bottom_right, font, small, thickness)
        org = (width - text_w - 8, height - base - 6)
        cv2.putText(out, bottom_right, org, font, small, (0, 0, 0), thickness + 2, cv2.LINE_AA)
        cv2.putText(out, bottom_right, org, font, small, (255, 255, 255), thickness, cv2.LINE_AA)
    return out
