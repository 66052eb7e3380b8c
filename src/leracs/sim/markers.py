"""ArUco marker textures printed on the objects.

Each marker is the OpenCV ``DICT_4X4_50`` square (4x4 data cells inside a one-cell black
border: 6 cells across) surrounded by a one-cell white quiet zone, so the printed plate
is 8 cells across. The black square's edge is :data:`leracs.scene.layout.MARKER_SIZE_M`.

Orientation on an object: the marker image's x axis (left to right) runs along the
object's +x and its rows (top to bottom) along the object's -y, so OpenCV's marker frame
(x right, y up, z out of the marker) coincides with the object's frame.
"""

from __future__ import annotations

from functools import cache

import cv2
import numpy as np

from leracs.scene.layout import MARKER_DICTIONARY, MARKER_SIZE_M

#: Cells across the black square (4 data cells + 2 border cells) and across the plate.
MARKER_CELLS = 6
PLATE_CELLS = MARKER_CELLS + 2
#: Edge of the printed plate (black square + white quiet zone), metres.
MARKER_PLATE_M = MARKER_SIZE_M * PLATE_CELLS / MARKER_CELLS
#: Thickness of the printed plate, metres (half of it sits below the face it is on).
MARKER_PLATE_THICKNESS_M = 0.001
#: Texture pixels per marker cell (nearest-neighbour crisp at any distance we render).
CELL_PX = 16


def aruco_dictionary() -> cv2.aruco.Dictionary:
    """The OpenCV dictionary named by :data:`MARKER_DICTIONARY`."""
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, MARKER_DICTIONARY))


@cache
def marker_image(marker_id: int, cell_px: int = CELL_PX) -> np.ndarray:
    """The printed plate of *marker_id*: (8*cell_px, 8*cell_px) uint8, 0 black, 255 white."""
    dictionary = aruco_dictionary()
    count = int(dictionary.bytesList.shape[0])
    if not 0 <= marker_id < count:
        raise ValueError(f"marker id {marker_id} is not in {MARKER_DICTIONARY} (0..{count - 1})")
    square = cv2.aruco.generateImageMarker(dictionary, marker_id, MARKER_CELLS * cell_px, borderBits=1)
    plate = cv2.copyMakeBorder(square, cell_px, cell_px, cell_px, cell_px, cv2.BORDER_CONSTANT, value=(255,))
    plate.setflags(write=False)
    return plate


def marker_texture_rgb(marker_id: int) -> np.ndarray:
    """The plate as an RGB texture, (H, W, 3) uint8, in MuJoCo's row order for a top face."""
    return np.repeat(marker_image(marker_id)[:, :, None], 3, axis=2)
