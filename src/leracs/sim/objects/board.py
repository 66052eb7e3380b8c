"""Marker board: the flat, static ChArUco plate the wrist camera looks at for hand-eye
calibration.

The board (:data:`leracs.scene.layout.BOARD_SQUARES` squares of BOARD_SQUARE_M with
BOARD_MARKER_M markers from BOARD_DICTIONARY) is printed centred on the plate's top face
with a white margin. As for the object markers (:mod:`leracs.sim.markers`), the image's
x axis runs along the plate's +x and its rows along the plate's -y.
"""

from __future__ import annotations

from functools import cache

import cv2
import mujoco
import numpy as np

from leracs.scene.layout import BOARD_DICTIONARY, BOARD_MARKER_M, BOARD_SQUARE_M, BOARD_SQUARES, ObjectSpec
from leracs.sim.errors import SimError
from leracs.sim.objects.common import BuiltObject, add_image_material, half_size, main_body

#: Texture resolution of the printed board (pixels per metre: 0.2 mm per pixel).
BOARD_PX_PER_M = 5000.0


@cache
def board_texture_rgb(plate_x_m: float, plate_y_m: float, px_per_m: float = BOARD_PX_PER_M) -> np.ndarray:
    """The printed plate, (H, W, 3) uint8: the ChArUco board centred in a white margin."""
    cols, rows = BOARD_SQUARES
    board_w, board_h = round(cols * BOARD_SQUARE_M * px_per_m), round(rows * BOARD_SQUARE_M * px_per_m)
    plate_w, plate_h = round(plate_x_m * px_per_m), round(plate_y_m * px_per_m)
    if plate_w < board_w or plate_h < board_h:
        raise SimError(
            f"a marker board plate of {plate_x_m:.3f} x {plate_y_m:.3f} m is smaller than its "
            f"{cols * BOARD_SQUARE_M:.3f} x {rows * BOARD_SQUARE_M:.3f} m board"
        )
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, BOARD_DICTIONARY))
    board = cv2.aruco.CharucoBoard((cols, rows), BOARD_SQUARE_M, BOARD_MARKER_M, dictionary)
    image = board.generateImage((board_w, board_h), marginSize=0, borderBits=1)
    left, top = (plate_w - board_w) // 2, (plate_h - board_h) // 2
    plate = np.full((plate_h, plate_w), 255, dtype=np.uint8)
    plate[top : top + board_h, left : left + board_w] = image
    rgb = np.repeat(plate[:, :, None], 3, axis=2)
    rgb.setflags(write=False)
    return rgb


def _board_material(spec: mujoco.MjSpec, obj: ObjectSpec) -> str:
    name = f"mat_board_{obj.size_m[0]:.4f}x{obj.size_m[1]:.4f}"
    if spec.material(name) is None:
        add_image_material(spec, name, board_texture_rgb(obj.size_m[0], obj.size_m[1]))
    return name


def build_marker_board(spec: mujoco.MjSpec, obj: ObjectSpec) -> BuiltObject:
    """A thin plate welded to the world with the ChArUco board printed on it."""
    body = main_body(spec, obj)
    half = half_size(obj)
    body.add_geom(
        name=f"{body.name}/board",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(half),
        material=_board_material(spec, obj),
    )
    return BuiltObject(obj, body.name, (body.name,), None, None, half)
