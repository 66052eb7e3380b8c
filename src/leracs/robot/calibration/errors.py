"""The error of hand-eye calibration."""

from __future__ import annotations

from leracs.errors import LeracsError


class CalibrationError(LeracsError):
    """Calibration could not be done (too few views, board not seen, degenerate motion)."""
