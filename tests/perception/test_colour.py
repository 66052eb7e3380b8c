"""Palette colours of pixel sets: hue catchments, shade, clipping, and the kind evidence
that lets a measured face outvote a colour read in shadow."""

from __future__ import annotations

import numpy as np

from leracs.perception.catalogue import packaged_catalogue
from leracs.perception.colour import Palette
from leracs.perception.kind_fit import Support, fit_kind, share_for
from leracs.perception.observed import TABLE, Footprint
from leracs.perception.shape import FaceEvidence
from leracs.scene.layout import ObjectKind


def _pixels(rgb: tuple[int, int, int], n: int = 200, noise: float = 2.0, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.clip(np.asarray(rgb, float) + rng.normal(0.0, noise, (n, 3)), 0, 255).astype(np.uint8)


def _palette() -> Palette:
    return packaged_catalogue("thesis").object_palette


def test_orange_red_is_red_and_light_blue_is_blue() -> None:
    palette = _palette()
    assert palette.classify(_pixels((212, 102, 31)))[0] == "red"
    assert palette.classify(_pixels((150, 180, 230)))[0] == "blue"
    assert palette.classify(_pixels((240, 215, 40)))[0] == "yellow"


def test_a_blue_face_in_shade_is_blue_and_black_paint_stays_black() -> None:
    palette = _palette()
    # L* ~14, chroma ~12: a blue side face turned away from the light.
    assert palette.classify(_pixels((30, 34, 50), noise=1.0))[0] == "blue"
    # Black paint with sensor noise: its chroma is noise.
    assert palette.classify(_pixels((10, 10, 11), noise=1.5))[0] == "black"


def test_clipped_pixels_do_not_vote() -> None:
    palette = _palette()
    blown = np.full((300, 3), 255, np.uint8)
    mixed = np.concatenate([blown, _pixels((40, 70, 200), n=150)])
    assert palette.classify(mixed)[0] == "blue"


def test_white_and_grey_pool_their_votes() -> None:
    palette = _palette()
    shares = palette.shares(np.concatenate([_pixels((235, 235, 235), n=60), _pixels((140, 140, 145), n=50)]))
    assert shares["white"] == shares["grey"] > 0.99
    assert palette.best(shares)[0] == "white"


def test_achromatic_kinds_count_every_achromatic_vote() -> None:
    catalogue = packaged_catalogue("thesis")
    fuse = catalogue.entry(ObjectKind.DUMMY_FUSE)
    cube = catalogue.entry(ObjectKind.CUBE)
    assert fuse is not None and cube is not None
    # A pale fuse in shadow reads mostly black: for the fuse that is still an achromatic read.
    shares = catalogue.object_palette.shares(
        np.concatenate([_pixels((50, 50, 50), n=180), _pixels((200, 200, 200), n=20)])
    )
    assert share_for(fuse, shares, catalogue) > 0.99
    assert share_for(cube, shares, catalogue) < 0.05


def test_a_fuse_holder_needs_a_face_as_wide_as_it() -> None:
    catalogue = packaged_catalogue("thesis")
    holder = catalogue.entry(ObjectKind.FUSE_HOLDER)
    assert holder is not None
    table = Support(TABLE, 0.0, False, Footprint((0.0, 0.0), 0.0, (1e3, 1e3, 0.0), 0.0))
    z = 0.0505
    wide = fit_kind(holder, table, z, FaceEvidence(0.042, 0.080, 0.0))
    narrow = fit_kind(holder, table, z, FaceEvidence(0.045, 0.049, 0.0))
    assert narrow.score - wide.score > 0.02
    assert fit_kind(holder, table, z, None).score == wide.score
