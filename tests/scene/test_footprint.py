"""Footprints: how far apart two upright boxes are."""

from __future__ import annotations

import math

import pytest

from leracs.scene.footprint import Footprint


def test_separation_is_the_gap_along_the_axes_and_negative_when_they_overlap() -> None:
    a = Footprint.box((0.0, 0.0), (0.02, 0.02), 0.0)
    assert a.separation_m(Footprint.box((0.10, 0.0), (0.03, 0.03), 0.0)) == pytest.approx(0.05)
    assert a.separation_m(Footprint.box((0.03, 0.0), (0.02, 0.02), 0.0)) == pytest.approx(-0.01)
    turned = Footprint.box((0.10, 0.0), (0.03, 0.03), math.pi / 4)  # a corner towards a
    assert turned.separation_m(a) == pytest.approx(0.10 - 0.02 - 0.03 * math.sqrt(2))
    assert a.separation_m(turned) == pytest.approx(turned.separation_m(a))
    assert (a.separation_m(turned) > 0) == (not a.overlaps(turned))
