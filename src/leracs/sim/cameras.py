"""The three cameras of the tabletop and the pinhole model MuJoCo renders with.

* ``wrist``: on the hand, beside the flange like the thesis's ZED, looking along the
  gripper's approach axis (straight down when the gripper points down). Image up is the
  hand's +y, so with the arm at home the image's top is away from the robot.
* ``top``: fixed high above the user's edge of the workspace, looking down at it 25
  degrees off vertical (towards the robot, so the arm at home does not hide objects);
  it sees all of ``VISIBLE_AREA_M``; image up is towards the robot, image right world +y.
* ``front``: the third-person "user view" (live view and recordings), from the user's
  front-right corner of the table, high enough to see the whole arm at home, the table
  top and every object on it.

Camera model (DESIGN.md §4): fx = fy = (H/2)/tan(fovy/2), principal point
((W-1)/2, (H-1)/2); world-from-camera rotation = cam_xmat @ diag(1, -1, -1), which turns
MuJoCo's camera frame (x right, y up, looking along -z) into OpenCV's (x right, y down,
z forward).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: MuJoCo camera frame -> OpenCV camera frame.
MUJOCO_TO_OPENCV = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class CameraSpec:
    """Where a camera sits: *body* (None = world) frame position (m), axes, vertical fov."""

    name: str
    body: str | None
    pos_m: tuple[float, float, float]
    #: Camera x (image right) and y (image up) axes in the parent frame.
    x_axis: tuple[float, float, float]
    y_axis: tuple[float, float, float]
    fovy_deg: float

    def quat_wxyz(self) -> np.ndarray:
        """Orientation of the MuJoCo camera frame in its parent frame, (4,) w x y z."""
        x = np.asarray(self.x_axis, dtype=float)
        x /= np.linalg.norm(x)
        y = np.asarray(self.y_axis, dtype=float)
        y -= x * float(x @ y)
        y /= np.linalg.norm(y)
        return rotation_to_quat(np.column_stack([x, y, np.cross(x, y)]))


def look_at(
    name: str,
    pos_m: tuple[float, float, float],
    target_m: tuple[float, float, float],
    fovy_deg: float,
) -> CameraSpec:
    """A world camera at *pos_m* looking at *target_m* with world z up in the image."""
    forward = np.subtract(target_m, pos_m).astype(float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return CameraSpec(name, None, pos_m, _tuple3(right), _tuple3(up), fovy_deg)


def _tuple3(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def rotation_to_quat(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a (3, 3) rotation matrix."""
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    out = np.asarray(q)
    return out / np.linalg.norm(out)


def intrinsics(fovy_deg: float, width: int, height: int) -> np.ndarray:
    """Pinhole matrix K (3, 3) in pixels of a MuJoCo camera rendered at width x height."""
    f = 0.5 * height / math.tan(math.radians(fovy_deg) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def world_from_camera(cam_xpos: np.ndarray, cam_xmat: np.ndarray) -> np.ndarray:
    """T_world_camera (4, 4) in the OpenCV convention from MuJoCo's camera pose."""
    transform = np.eye(4)
    transform[:3, :3] = np.asarray(cam_xmat, dtype=float).reshape(3, 3) @ MUJOCO_TO_OPENCV
    transform[:3, 3] = np.asarray(cam_xpos, dtype=float)
    return transform


#: Wrist camera: 6.5 cm beside the TCP axis (along the hand's x), 2 cm below the flange.
WRIST = CameraSpec(
    name="wrist",
    body="hand",
    pos_m=(0.065, 0.0, 0.02),
    x_axis=(-1.0, 0.0, 0.0),
    y_axis=(0.0, 1.0, 0.0),
    fovy_deg=60.0,
)
#: Overhead camera on the user's side, tilted 25 degrees back towards the robot: a camera
#: straight above the workspace sees mostly the arm, whose home pose hangs the hand over
#: the middle of the table (forearm at z ~ 0.65 m along y = 0).
TOP = look_at("top", pos_m=(0.95, 0.0, 1.05), target_m=(0.47, 0.0, 0.0), fovy_deg=32.0)
#: Third-person view from the user's front-right corner: an oblique view shows the arm side-on
#: (a camera straight across the table sees the arm end-on, hiding the hand behind the base).
FRONT = look_at("front", pos_m=(1.40, -0.90, 1.00), target_m=(0.40, 0.0, 0.32), fovy_deg=52.0)

CAMERA_SPECS: dict[str, CameraSpec] = {c.name: c for c in (WRIST, TOP, FRONT)}
#: Camera names in the order :attr:`leracs.sim.World.camera_names` lists them.
CAMERAS: tuple[str, ...] = tuple(CAMERA_SPECS)
