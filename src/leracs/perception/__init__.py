"""The vision component: cameras, ArUco markers with world positions, grounded masks,
scene description into an Environment, labeling metrics and COCO export.

Perception takes each frame's camera pose (``Frame.T_world_camera``) as given; for the
wrist camera the caller supplies it from the arm's forward kinematics.
"""

from leracs.perception.camera import Camera, CameraInfo, Frame
from leracs.perception.describe import ObservedObject, SceneDescriber, SceneDescription, describe
from leracs.perception.errors import CameraError, PerceptionError, SegmenterError
from leracs.perception.markers import MarkerDetection, MarkerDetector, annotate
from leracs.perception.pipeline import Perception, marker_readings, perceive
from leracs.perception.segmenter import SEGMENTERS, Segment, Segmenter, make_segmenter, overlay

__all__ = [
    "SEGMENTERS",
    "Camera",
    "CameraError",
    "CameraInfo",
    "Frame",
    "MarkerDetection",
    "MarkerDetector",
    "ObservedObject",
    "Perception",
    "PerceptionError",
    "SceneDescriber",
    "SceneDescription",
    "Segment",
    "Segmenter",
    "SegmenterError",
    "annotate",
    "describe",
    "make_segmenter",
    "marker_readings",
    "overlay",
    "perceive",
]
