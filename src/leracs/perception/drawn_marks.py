"""Detector passes that read markers under lines, digits and labels drawn over an image.

A marker is black and white; what is drawn over a photograph (an outline, an id digit,
a label) is drawn in colour. So the strongly chromatic pixels of the image are filled
in from their achromatic surroundings (``cv2.inpaint``, Telea) before the detector runs:
a digit across the white quiet zone becomes white quiet zone again, a coloured outline
along the black border becomes border, and a label over the bits takes the colour of
the cells around it. The painted faces of the objects are chromatic too and get filled,
along their edges, which leaves each plate a black square in a light surround, as the
detector wants it.

Chroma is max(R, G, B) - min(R, G, B) of the 8-bit image; a pixel above a threshold is
filled. No one threshold fits every drawing (anti-aliased strokes fade into the image,
and a dim, tinted photograph's black cells carry some chroma), so there is one pass per
threshold of :data:`CHROMA_THRESHOLDS`, each with :func:`filled_parameters`.

Set on the two shared photographs (``../shared/data/real_photos``: green outlines, blue
"id=N" labels, red corner squares and large green digits drawn by the thesis); checked
against randomised simulated scenes for false markers (``bench/perception.py``).
"""

from __future__ import annotations

import cv2
import numpy as np

#: Chroma (8-bit max - min) above which a pixel is taken as drawn or painted, one pass each.
CHROMA_THRESHOLDS = (45, 60, 80)
#: Neighbourhood radius (px) of the Telea inpainting.
INPAINT_RADIUS_PX = 3
#: Only chromatic pixels at most this far (px) from an achromatic one are filled: a drawn
#: stroke (up to twice this wide) is filled whole, a painted face only along its edge,
#: so the filling's cost follows the edges, not the painted area.
FILL_DEPTH_PX = 32.0


def achromatic_fills(rgb: np.ndarray) -> list[np.ndarray]:
    """Grey images (H, W) uint8 of *rgb* (H, W, 3) with its chromatic pixels filled in, one
    per threshold of :data:`CHROMA_THRESHOLDS`."""
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    chroma = rgb.max(axis=2).astype(np.int16) - rgb.min(axis=2).astype(np.int16)
    out = []
    for threshold in CHROMA_THRESHOLDS:
        chromatic = (chroma > threshold).astype(np.uint8)
        depth = cv2.distanceTransform(chromatic, cv2.DIST_L2, 3)
        mask = (chromatic.astype(bool) & (depth <= FILL_DEPTH_PX)).astype(np.uint8)
        out.append(cv2.inpaint(gray, mask, INPAINT_RADIUS_PX, cv2.INPAINT_TELEA) if mask.any() else gray)
    return out


def filled_parameters(params: cv2.aruco.DetectorParameters) -> cv2.aruco.DetectorParameters:
    """*params* (changed in place) for a filled image: adaptive threshold windows up to 53 px
    (OpenCV: 23; a filled digit leaves a smooth band wider than a cell beside the plate)
    and a polygon approximation twice as loose (0.06 of the perimeter; a filled stroke
    across the border leaves it a little uneven)."""
    params.adaptiveThreshWinSizeMax = 53
    params.adaptiveThreshWinSizeStep = 6
    params.polygonalApproxAccuracyRate = 0.06
    return params
