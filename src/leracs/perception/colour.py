"""Colour names of pixels, robust to the shading of side faces.

Pixels are classed in HSV: saturated ones by hue (red, orange, yellow, green, blue,
purple), unsaturated ones by value (white, grey, black). Pixels in between (e.g. the tan
table top) get no name. Names are the colour words of entity names (``red`` of
``red_cube``); ``orange`` also covers copper.
"""

from __future__ import annotations

import math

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


# ---- colour that survives real light ----------------------------------------------------
#: A pixel with any channel at or above this is clipped (over-exposed) and says nothing
#: about its paint.
CLIPPED_VALUE = 250
#: CIELAB chroma (sqrt(a*^2 + b*^2)) from which a pixel counts as coloured.
MIN_CHROMA = 12.0
#: A dark pixel (shade) is coloured from DARK_MIN_CHROMA when its chroma is at least
#: DARK_SATURATION times its lightness L*: a blue side face in shadow at L* 14 has chroma
#: 12, black paint's noise stays under 7 at L* 3-5 (tuning seeds of bench/perception.py,
#: from 1_000_000).
DARK_MIN_CHROMA = 7.0
DARK_SATURATION = 0.6
#: When at least MIN_FAINT_SHARE of the usable pixels have a chroma of MIN_FAINT_CHROMA
#: or more, the object is chromatic and only those pixels vote (tuned on the tuning seeds
#: of bench/perception.py, from 1_000_000, and wrist views of seeds from 3_000_000).
MIN_FAINT_CHROMA = 8.0
MIN_FAINT_SHARE = 0.2
#: ... counting only pixels this light (L*): a rim blurred into white is light, and dark
#: (black, shaded) pixels have chroma from noise alone.
MIN_FAINT_LIGHTNESS = 60.0
#: Below this share of unclipped pixels, pixels with one clipped channel count too.
MIN_UNCLIPPED_SHARE = 0.3
#: The largest third channel of a pixel clipped in two that still counts as a saturated paint.
SATURATED_THIRD_MAX = 150
#: Fewest unclipped white-margin pixels for a white-balance estimate.
MIN_WHITE_PIXELS = 8
#: CIELAB distances (chromaticity, lightness) within which a pixel has the table's colour, the bin size (L*, a*,
#: b* units) of the histogram that finds that colour, and the share of the image the
#: most common bin and its neighbours must cover for a table colour at all. Set on the
#: simulator's tan table under the randomised appearance (tuning seeds of
#: bench/perception.py, from 1_000_000).
BACKGROUND_DELTA_E = 8.0
BACKGROUND_DELTA_L = 30.0
BACKGROUND_BIN = (10.0, 4.0, 4.0)
MIN_BACKGROUND_SHARE = 0.2


#: Hue catchments wider than the nearest-hue midpoint, for a palette without ``orange``:
#: red paint runs to orange-red, and warm light and a red channel near clipping push it
#: further towards yellow, so red takes orange's hues (the red-yellow boundary moves from
#: the midpoint of their CIELAB hues, 66 deg, to 72 deg). Tuned on the tuning seeds of
#: bench/perception.py (from 1_000_000).
WIDE_HUES = {"red": 1.5}


class Palette:
    """Named colours an object may have, each as an sRGB triple (0..1).

    A coloured pixel takes the name of the chromatic entry nearest in CIELAB hue
    angle (red's catchment widened, :data:`WIDE_HUES`), so with no ``orange`` entry an
    orange-red is red, and a light blue is blue
    (lightness and chroma do not matter, only which hue is nearest); a grey pixel the
    achromatic entry (black, grey, white) nearest in lightness, white and grey sharing
    their vote (shading turns white faces grey).
    """

    def __init__(self, colours: dict[str, tuple[float, float, float]]) -> None:
        if not colours:
            raise ValueError("a palette needs at least one colour")
        self.names = tuple(colours)
        lab = _lab(np.asarray([colours[n] for n in self.names], np.float32).reshape(-1, 1, 3) * 255.0)
        self._lab = lab.reshape(-1, 3)
        chroma = np.hypot(self._lab[:, 1], self._lab[:, 2])
        self.chromatic = tuple(n for n, c in zip(self.names, chroma, strict=True) if c >= MIN_CHROMA)
        self.achromatic = tuple(n for n in self.names if n not in self.chromatic)
        self._hue = {n: math.atan2(float(b), float(a)) for n, (_, a, b) in zip(self.names, self._lab, strict=True)}
        self._lightness = {n: float(lab_[0]) for n, lab_ in zip(self.names, self._lab, strict=True)}
        self._hue_width = {n: 1.0 if "orange" in self.names else WIDE_HUES.get(n, 1.0) for n in self.names}

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def classify(
        self, rgb_pixels: np.ndarray, *, min_share: float = 0.3, background_lab: np.ndarray | None = None
    ) -> tuple[str | None, float]:
        """The palette name of a set of pixels (N, 3) uint8 and its confidence (the share of
        the usable pixels that voted for it); (None, share) when nothing wins *min_share*.
        See :meth:`shares` for which pixels vote."""
        return self.best(self.shares(rgb_pixels, background_lab=background_lab), min_share=min_share)

    def best(self, shares: ColourShares, *, min_share: float = 0.3) -> tuple[str | None, float]:
        """The winning name of *shares* (from :meth:`shares`) and its share; (None, share)
        below *min_share*, (None, 0) for no votes. Between white and grey (which share a
        vote) the one with more pixels of its own wins."""
        if not shares or max(shares.values()) <= 0.0:
            return None, 0.0
        best = max(self.names, key=lambda n: (shares[n], shares.own.get(n, 0.0)))
        share = shares[best]
        if share < min_share:
            return None, share
        return best, share

    def shares(self, rgb_pixels: np.ndarray, *, background_lab: np.ndarray | None = None) -> ColourShares:
        """Each palette name's share (0..1) of the votes of a set of pixels (N, 3) uint8
        (white and grey both get their sum; all 0 when no pixel is usable).
        Clipped pixels are ignored: those with a channel at CLIPPED_VALUE, or where that
        leaves fewer than MIN_UNCLIPPED_SHARE of them (a saturated paint clips its own
        channels: blue one, yellow two), those with more clipped channels; pixels with all
        three clipped never count. With *background_lab* (the table's colour, see
        :func:`background_colour`), pixels within BACKGROUND_DELTA_E of it are left out
        too, unless that leaves fewer than MIN_UNCLIPPED_SHARE of them (an object the
        table's own colour)."""
        pixels = np.asarray(rgb_pixels, np.uint8).reshape(-1, 3)
        if background_lab is not None and len(pixels):
            lab = _lab(pixels.reshape(-1, 1, 3).astype(np.float32)).reshape(-1, 3)
            other = ~is_background(lab, np.asarray(background_lab, np.float32))
            if other.sum() >= MIN_UNCLIPPED_SHARE * len(pixels):
                pixels = pixels[other]
        clipped = (pixels >= CLIPPED_VALUE).sum(axis=1)
        # A pixel clipped in two channels whose third is dark is a saturated paint (a lit
        # yellow), not a blown-out white: its hue is clear, so it always counts.
        saturated = (clipped == 2) & (pixels.min(axis=1) <= SATURATED_THIRD_MAX)
        for level in (0, 1, 2):
            usable = pixels[(clipped <= level) | saturated]
            if len(usable) >= MIN_UNCLIPPED_SHARE * len(pixels):
                break
        pixels = usable
        if len(pixels) == 0:
            return ColourShares({n: 0.0 for n in self.names}, {})
        lab = _lab(pixels.reshape(-1, 1, 3).astype(np.float32)).reshape(-1, 3)
        chroma = np.hypot(lab[:, 1], lab[:, 2])
        votes: dict[str, float] = {n: 0.0 for n in self.names}
        # Shade darkens a paint's chroma with its lightness: a dark pixel whose chroma is
        # large for its lightness is coloured too (black paint's noise chroma stays under
        # DARK_MIN_CHROMA).
        coloured = (chroma >= MIN_CHROMA) | ((chroma >= DARK_MIN_CHROMA) & (chroma >= DARK_SATURATION * lab[:, 0]))
        faint = (chroma >= MIN_FAINT_CHROMA) & (lab[:, 0] >= MIN_FAINT_LIGHTNESS)
        if self.chromatic and faint.mean() >= MIN_FAINT_SHARE:
            # A thin coloured rim blurred into the marker's white: the paint shows only
            # in the pixels with some chroma, and an achromatic object has few of them.
            pixels, lab = pixels[faint], lab[faint]
            coloured = np.ones(len(pixels), bool)
        if self.chromatic and coloured.any():
            hue = np.arctan2(lab[coloured, 2], lab[coloured, 1])
            gaps = np.stack([
                np.abs(np.angle(np.exp(1j * (hue - self._hue[n])))) / self._hue_width[n] for n in self.chromatic
            ])
            nearest = np.argmin(gaps, axis=0)
            # Each pixel's hue vote weighs with its chroma: blends of the paint with the
            # white plate or the table (blur, a thin rim) have less of it than the paint.
            weight = np.hypot(lab[coloured, 1], lab[coloured, 2])
            weight *= coloured.sum() / max(float(weight.sum()), 1e-6)
            for i, n in enumerate(self.chromatic):
                votes[n] += float(weight[nearest == i].sum())
        if self.achromatic and (~coloured).any():
            lightness = lab[~coloured, 0]
            gaps = np.stack([np.abs(lightness - self._lightness[n]) for n in self.achromatic])
            nearest = np.argmin(gaps, axis=0)
            for i, n in enumerate(self.achromatic):
                votes[n] += float((nearest == i).sum())
        score = dict(votes)
        if "white" in votes and "grey" in votes:
            score["white"] = score["grey"] = votes["white"] + votes["grey"]
        total = float(len(pixels))
        return ColourShares({n: score[n] / total for n in self.names}, {n: votes[n] / total for n in self.names})


class ColourShares(dict[str, float]):
    """Shares by palette name (white and grey pooled), with each name's own share in ``own``."""

    def __init__(self, pooled: dict[str, float], own: dict[str, float]) -> None:
        super().__init__(pooled)
        self.own = own


def background_colour(rgb: np.ndarray, *, stride_px: int = 4) -> np.ndarray | None:
    """CIELAB (3,) of the image's most common colour (the table, which fills most of a
    view of it), or None when no colour covers MIN_BACKGROUND_SHARE of the image. The bins
    are coarser in lightness, which uneven light spreads; pixels clipped in all three
    channels do not count (a bright tan table clips its red); the image is sampled every *stride_px* pixels."""
    pixels = np.asarray(rgb, np.uint8)[::stride_px, ::stride_px].reshape(-1, 3)
    pixels = pixels[pixels.min(axis=1) < CLIPPED_VALUE]
    if len(pixels) == 0:
        return None
    lab = _lab(pixels.reshape(-1, 1, 3).astype(np.float32)).reshape(-1, 3)
    bins = np.round(lab / np.asarray(BACKGROUND_BIN, np.float32)).astype(np.int32)
    # One int64 key per bin, ordered as the rows are (np.unique over rows sorts far slower).
    low = bins.min(axis=0)
    span = int((bins - low).max()) + 1
    keys = ((bins[:, 0] - low[0]).astype(np.int64) * span + (bins[:, 1] - low[1])) * span + (bins[:, 2] - low[2])
    _, first, counts = np.unique(keys, return_index=True, return_counts=True)
    mode = bins[first[int(np.argmax(counts))]]
    near = np.all(np.abs(bins - mode) <= 1, axis=1)
    if near.mean() < MIN_BACKGROUND_SHARE:
        return None
    return np.asarray(np.median(lab[near], axis=0), np.float32)


def is_background(lab: np.ndarray, background_lab: np.ndarray) -> np.ndarray:
    """Which of the CIELAB colours *lab* (N, 3) are the table's: within BACKGROUND_DELTA_E
    in chromaticity and BACKGROUND_DELTA_L in lightness (its light is uneven)."""
    chroma_gap = np.hypot(lab[:, 1] - background_lab[1], lab[:, 2] - background_lab[2])
    lightness_gap = np.abs(lab[:, 0] - background_lab[0])
    return np.asarray((chroma_gap <= BACKGROUND_DELTA_E) & (lightness_gap <= BACKGROUND_DELTA_L))


def _lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB (L* 0..100, a*, b*) of sRGB values (..., 1, 3) in 0..255, float32."""
    lab = cv2.cvtColor(np.ascontiguousarray(rgb, np.float32) / 255.0, cv2.COLOR_RGB2LAB)
    return np.asarray(lab, np.float32)


#: 8-bit -> linear light (a plain 2.2 gamma) and back, for white balancing.
_TO_LINEAR = (np.arange(256, dtype=np.float32) / 255.0) ** 2.2
#: Linear value a marker's white margin is balanced to (8-bit 235).
_PAPER_WHITE_LINEAR = float((235.0 / 255.0) ** 2.2)


def white_balance_gains(white_pixels: np.ndarray) -> np.ndarray | None:
    """Linear r, g, b gains (3,) that make *white_pixels* (N, 3) uint8 paper white: the brightest
    fifth of the unclipped ones (the rest may blend with the black square or the paint
    around). When most are clipped (the white is blown out), only the tint is taken out,
    from the unclipped blends (:func:`_tint_gains`). None when too few are usable."""
    pixels = np.asarray(white_pixels, np.uint8).reshape(-1, 3)
    if len(pixels) == 0:
        return None
    unclipped = pixels.max(axis=1) < CLIPPED_VALUE
    if unclipped.mean() < 0.5:
        return _tint_gains(pixels[unclipped])
    pixels = pixels[unclipped]
    brightness = pixels.astype(np.int32).sum(axis=1)
    pixels = pixels[brightness >= np.percentile(brightness, 80.0)]
    if len(pixels) < MIN_WHITE_PIXELS:
        return None
    mean = _TO_LINEAR[pixels].mean(axis=0)
    # Each channel to the white of printed paper: white balance and exposure together, so
    # that lightness (white, grey, black) is judged against the marker's own white.
    gains = np.clip(_PAPER_WHITE_LINEAR / np.maximum(mean, 1e-6), 0.25, 4.0)
    return np.asarray(gains, np.float32)


def _tint_gains(pixels: np.ndarray) -> np.ndarray | None:
    """Gains (3,) that take out the tint of a blown-out white from its unclipped pixels
    (N, 3) uint8 (blends of the white with the black square, which is neutral, keep the
    white's channel ratios): green is left as it is, red and blue are matched to it (the
    exposure is unknown). None when too few pixels are left."""
    if len(pixels) < MIN_WHITE_PIXELS:
        return None
    mean = _TO_LINEAR[pixels].mean(axis=0)
    gains = np.clip(float(mean[1]) / np.maximum(mean, 1e-6), 0.5, 2.0)
    return np.asarray(gains, np.float32)


def balance(rgb: np.ndarray, gains: np.ndarray | None) -> np.ndarray:
    """*rgb* (..., 3) uint8 with linear gains applied; channels clipped before stay at 255
    so that their pixels are still treated as clipped."""
    if gains is None:
        return rgb
    clipped = np.asarray(rgb) >= CLIPPED_VALUE
    linear = _TO_LINEAR[rgb] * np.asarray(gains, np.float32)
    out = (np.clip(linear, 0.0, 0.999) ** (1.0 / 2.2) * 255.0).astype(np.uint8)
    out[clipped] = 255  # each clipped channel stays clipped, the others keep their values
    return out
