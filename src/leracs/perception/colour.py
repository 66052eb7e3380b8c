"""Colour names of pixels, robust to the shading of side faces.

Pixels are classed in HSV: saturated ones by hue (red, orange, yellow, green, blue,
purple), unsaturated ones by value (white, grey, black). Pixels in between (e.g. the tan
table top) get no name. Names are the colour words of entity names (``red`` of
``red_cube``); ``orange`` also covers copper.
"""

from __future__ import annotations

import cv2
import numpy as np

#: Class index -> colour name; -1 means "no name".
COLOUR_NAMES: tuple[str, ...] = ("red", "orange", "yellow", "green", "blue", "purple", "white", "grey", "black")
CHROMATIC = frozenset(COLOUR_NAMES[:6])
ACHROMATIC = frozenset(COLOUR_NAMES[6:])
#: Upper hue bounds (OpenCV's full-range hue, 0..255) of the saturated classes.
_HUE_BOUNDS = ((12, 0), (30, 1), (60, 2), (130, 3), (190, 4), (235, 5), (256, 0))
MIN_SATURATION = 90
MAX_GREY_SATURATION = 45
MAX_BLACK_VALUE = 50
MIN_WHITE_VALUE = 215


def colour_classes(rgb: np.ndarray) -> np.ndarray:
    """Class index (H, W) int8 of each pixel of an (H, W, 3) uint8 image (-1: none)."""
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV_FULL)
    h, s, v = (hsv[..., i].astype(np.int16) for i in range(3))
    out = np.full(h.shape, -1, np.int8)
    lower = 0
    chromatic = (s >= MIN_SATURATION) & (v > MAX_BLACK_VALUE)
    for upper, index in _HUE_BOUNDS:
        out[chromatic & (h >= lower) & (h < upper)] = index
        lower = upper
    grey = s < MAX_GREY_SATURATION
    out[grey & (v >= MIN_WHITE_VALUE)] = COLOUR_NAMES.index("white")
    out[grey & (v < MIN_WHITE_VALUE)] = COLOUR_NAMES.index("grey")
    out[v <= MAX_BLACK_VALUE] = COLOUR_NAMES.index("black")
    return out


def dominant_colour(classes: np.ndarray, *, min_share: float = 0.3) -> str | None:
    """The most frequent named class among *classes* (any shape), if it has *min_share*.

    White and grey count as one achromatic vote (shading turns white faces grey); the
    name returned is then the more frequent of the two.
    """
    named = classes[classes >= 0].ravel()
    if named.size == 0:
        return None
    hist = np.bincount(named, minlength=len(COLOUR_NAMES)).astype(float)
    white, grey = COLOUR_NAMES.index("white"), COLOUR_NAMES.index("grey")
    votes = hist.copy()
    votes[white] = votes[grey] = hist[white] + hist[grey]
    best = int(np.argmax(votes))
    if votes[best] < min_share * named.size:
        return None
    if best in (white, grey):
        best = white if hist[white] >= hist[grey] else grey
    return COLOUR_NAMES[best]


def colour_share(classes: np.ndarray, colour: str) -> float:
    """Fraction of the pixels of *classes* named *colour* (white and grey count together)."""
    if classes.size == 0:
        return 0.0
    wanted = {colour} | (set(ACHROMATIC - {"black"}) if colour in ("white", "grey") else set())
    indices = [COLOUR_NAMES.index(c) for c in wanted if c in COLOUR_NAMES]
    return float(np.isin(classes, indices).sum()) / float(classes.size)
