"""Errors of the perception layer."""

from leracs.errors import LeracsError


class PerceptionError(LeracsError):
    """A frame, camera, model or marker request that perception cannot serve."""


class CameraError(PerceptionError):
    """A camera that cannot be opened or read, or a replay folder that is malformed."""


class SegmenterError(PerceptionError):
    """A segmenter backend that cannot be built (missing package or weights) or run."""
