"""Simulated frames that look like the thesis's photographs (the sim-to-real split of
``bench/perception.py``).

A randomised scene (:mod:`leracs.sim.appearance`: lights, paint, sizes, sensor) seen
without depth by a camera 0.5-0.78 m straight above the objects, a few degrees off, with
the photographs' field of view (their f = 1070 px at 1920x1080), so that side faces show
in perspective; the table is white paper; each object casts a soft shadow; the paint
gets a brush texture; the sensor adds its noise and JPEG. The arm is turned away from
the table so it does not stand between the camera and the objects.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from leracs.perception.camera import Frame
from leracs.scene.layout import Layout
from leracs.scene.settings import make_layout
from leracs.sim import World
from leracs.sim.appearance import apply_sensor, sample_appearance, scale_sizes
from leracs.sim.cameras import rotation_to_quat

#: The photographs' vertical field of view (f = 1070 px over 1080 rows) and render size.
PHOTO_FOVY_DEG = math.degrees(2.0 * math.atan(540.0 / 1070.0))
PHOTO_SIZE_PX = (1280, 720)
#: Heights (m) the photographs were taken from (0.535 and 0.745 in the shared two) and
#: how far (deg, std) the camera is off straight down.
PHOTO_HEIGHT_M = (0.5, 0.78)
TILT_STD_DEG = 3.0
#: White paper (sRGB 0..1).
PAPER_RGBA = (0.92, 0.92, 0.9, 1.0)
#: Soft shadows: darkening 15-40% at the object's edge, blurred over SHADOW_BLUR_PX, cast
#: up to SHADOW_SHIFT_PX away from a random light direction.
SHADOW_STRENGTH = (0.15, 0.4)
SHADOW_BLUR_PX = 9.0
SHADOW_SHIFT_PX = 14.0
#: Brush texture on the paint: relative amplitude, blurred along a random stroke direction.
TEXTURE_AMPLITUDE = (0.05, 0.18)


def sim_to_real_frame(setting: str, seed: int) -> tuple[Frame, Layout, World]:
    """The photograph-like frame of randomised scene *seed*, its layout and its world (the
    caller closes the world)."""
    rng = np.random.default_rng(seed)
    layout = scale_sizes(make_layout(setting, seed), rng)
    appearance = sample_appearance(rng)
    world = World.from_layout(layout, appearance)
    model = world.model
    model.mat_rgba[model.material("mat_table").id] = PAPER_RGBA
    q = world.arm_joint_positions()
    q[0] += math.pi  # the arm turned back, away from the table
    world.set_arm_joint_positions(q)
    _place_camera(world, layout, rng)
    width, height = PHOTO_SIZE_PX
    rgb = world.render("top", "rgb", width, height)
    segments = world.render("top", "segmentation", width, height)
    rgb = _painted(_shadowed(rgb, segments >= 0, rng), segments, rng)
    assert appearance.sensor is not None
    rgb, _ = apply_sensor(rgb, None, appearance.sensor, rng)
    frame = Frame(
        rgb=np.ascontiguousarray(rgb),
        K=world.camera_intrinsics("top", width, height),
        T_world_camera=world.T_world_camera("top"),
        camera="photo",
    )
    return frame, layout, world


def _place_camera(world: World, layout: Layout, rng: np.random.Generator) -> None:
    """The top camera moved straight above the objects' middle at a photograph's height."""
    xy = np.array([o.position_m[:2] for o in layout.objects if o.marker_id is not None], float)
    centre = xy.mean(axis=0) + rng.normal(0.0, 0.03, 2)
    height = float(rng.uniform(*PHOTO_HEIGHT_M))
    # MuJoCo cameras look along their -z: image right along world -y, image up along +x.
    x_axis, y_axis = np.array([0.0, -1.0, 0.0]), np.array([1.0, 0.0, 0.0])
    R = np.column_stack([x_axis, y_axis, np.cross(x_axis, y_axis)])
    tilt = np.radians(rng.normal(0.0, TILT_STD_DEG, 2))
    R = _rotation(0, tilt[0]) @ _rotation(1, tilt[1]) @ R
    camera = world.model.camera("top").id
    world.model.cam_pos[camera] = (float(centre[0]), float(centre[1]), height)
    world.model.cam_quat[camera] = rotation_to_quat(R)
    world.model.cam_fovy[camera] = PHOTO_FOVY_DEG
    world.forward()


def _rotation(axis: int, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (0, 2), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _shadowed(rgb: np.ndarray, objects: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """*rgb* with a soft shadow of the *objects* mask on the table beside them."""
    angle = float(rng.uniform(-math.pi, math.pi))
    shift = float(rng.uniform(0.3, 1.0)) * SHADOW_SHIFT_PX
    M = np.float32([[1, 0, shift * math.cos(angle)], [0, 1, shift * math.sin(angle)]])
    cast = cv2.warpAffine(objects.astype(np.float32), M, (rgb.shape[1], rgb.shape[0]))
    cast = cv2.dilate(cast, np.ones((5, 5), np.uint8))
    soft = cv2.GaussianBlur(cast, (0, 0), SHADOW_BLUR_PX)
    darkening = 1.0 - float(rng.uniform(*SHADOW_STRENGTH)) * np.clip(soft * 1.5, 0.0, 1.0)
    darkening[objects] = 1.0
    return np.clip(rgb.astype(np.float32) * darkening[..., None], 0, 255).astype(np.uint8)


def _painted(rgb: np.ndarray, segments: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """*rgb* with a brush texture on the objects' paint (saturated pixels; the markers'
    black and white are printed paper and stay as they are)."""
    h, w = segments.shape
    noise = rng.normal(0.0, 1.0, (h, w)).astype(np.float32)
    stroke = float(rng.uniform(0.0, 180.0))
    kernel = np.zeros((15, 15), np.float32)
    kernel[7, :] = 1.0
    kernel = cv2.warpAffine(kernel, cv2.getRotationMatrix2D((7, 7), stroke, 1.0), (15, 15))
    streaks = cv2.filter2D(noise, -1, kernel / max(float(kernel.sum()), 1e-6))
    streaks /= max(float(streaks.std()), 1e-6)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    paint = (segments >= 0) & (hsv[..., 1] > 60)
    gain = 1.0 + float(rng.uniform(*TEXTURE_AMPLITUDE)) * np.clip(streaks, -2.5, 2.5) * paint
    return np.clip(rgb.astype(np.float32) * gain[..., None], 0, 255).astype(np.uint8)
