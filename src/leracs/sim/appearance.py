"""Randomised appearance: a simulated camera that looks more like a real one.

Everything here is pure and seeded (pass a ``numpy.random.Generator``), and shared by
``bench/perception.py`` and the validation experiment's ``sensor`` and ``lighting``
conditions, so the two measure against the same machinery:

* :class:`LightingSpec` (``sample_lighting``, ``apply_lighting`` on an MjSpec before it
  is compiled): one to three lights of random direction, intensity and colour
  temperature, ambient level, specular glare on the paint, shadows.
* :class:`PaintSpec` (``sample_paint``, ``apply_paint``): each named paint shifted in
  hue, saturation and brightness (an orange-red "red", a light-blue "blue").
* :class:`SensorSpec` (``sample_sensor``, ``apply_sensor`` on rendered images):
  exposure, white balance, uneven light with clipped highlights, blur, shot and read
  noise, JPEG compression; depth noise and holes.
* :func:`scale_sizes`: a Layout whose blocks and cases are up to ±40% off their
  nominal size (blocks never smaller than their marker plate).

Use :func:`sample_appearance` for all three at once and pass it to
``World.from_layout(layout, appearance=...)``; apply the sensor to each rendered frame.
"""

from __future__ import annotations

import colorsys
import math

import cv2
import mujoco
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from leracs.scene.layout import COLOUR_RGBA, Layout, ObjectKind, ObjectSpec
from leracs.sim.markers import MARKER_PLATE_M

#: Names of the lights the builder adds by default (replaced by apply_lighting).
DEFAULT_LIGHTS = ("light_key", "light_fill")
#: Objects whose size scale_sizes changes, and the footprint they keep at least (m):
#: the marker plate with a 2 mm coloured rim on each side for blocks.
SCALED_KINDS = (ObjectKind.CUBE, ObjectKind.RECTANGLE, ObjectKind.CASE)
MIN_BLOCK_FOOTPRINT_M = MARKER_PLATE_M + 0.004


class LightSpec(BaseModel):
    """One light: direction (unit, pointing from the light), diffuse and specular rgb."""

    model_config = ConfigDict(frozen=True)

    direction: tuple[float, float, float]
    diffuse_rgb: tuple[float, float, float]
    specular_rgb: tuple[float, float, float] = (0.0, 0.0, 0.0)
    castshadow: bool = False


class LightingSpec(BaseModel):
    """The scene's lights, ambient (headlight) level and the paint's glare."""

    model_config = ConfigDict(frozen=True)

    lights: tuple[LightSpec, ...]
    ambient: float = Field(0.35, description="headlight ambient, 0..1")
    headlight_diffuse: float = Field(0.25, description="headlight diffuse, 0..1")
    paint_specular: float = Field(0.1, description="specular of the painted materials, 0..1")
    paint_shininess: float = Field(0.1, description="shininess of the painted materials, 0..1")

    @property
    def shadows(self) -> bool:
        return any(light.castshadow for light in self.lights)


class PaintSpec(BaseModel):
    """RGBA of each named paint (a colour of COLOUR_RGBA) in this scene."""

    model_config = ConfigDict(frozen=True)

    rgba: dict[str, tuple[float, float, float, float]]


class SensorSpec(BaseModel):
    """How the camera turns light into an 8-bit JPEG (and depth into metres)."""

    model_config = ConfigDict(frozen=True)

    exposure: float = Field(1.0, description="linear gain on the scene radiance")
    white_balance: tuple[float, float, float] = Field((1.0, 1.0, 1.0), description="linear r, g, b gains")
    uneven_light: float = Field(0.0, description="amplitude of a smooth light field, 0..1 (bright patches clip)")
    blur_sigma_px: float = 0.0
    shot_noise: float = Field(0.0, description="std of the shot noise at full scale, 0..1")
    read_noise_dn: float = Field(0.0, description="std of the read noise, 8-bit digital numbers")
    jpeg_quality: int | None = Field(None, description="JPEG quality 1..100, None for none")
    depth_noise_m: float = Field(0.0, description="depth noise std at 1 m (grows with distance squared)")
    depth_hole_share: float = Field(0.0, description="share of depth pixels lost, in blobs")


class AppearanceConfig(BaseModel):
    """Lighting and paint for the model, sensor for the images (None: the clean default)."""

    model_config = ConfigDict(frozen=True)

    lighting: LightingSpec | None = None
    paint: PaintSpec | None = None
    sensor: SensorSpec | None = None


# ---- lighting --------------------------------------------------------------------------
def _kelvin_rgb(kelvin: float) -> np.ndarray:
    """Approximate rgb (max 1) of a black body at *kelvin* (2500..9000 K)."""
    t = kelvin / 100.0
    r = 1.0 if t <= 66 else min(1.0, 1.293 * (t - 60) ** -0.1332)
    g = 0.3901 * math.log(t) - 0.6318 if t <= 66 else 1.1299 * (t - 60) ** -0.0755
    b = 1.0 if t >= 66 else (0.0 if t <= 19 else 0.5432 * math.log(t - 10) - 1.1962)
    rgb = np.clip([r, g, b], 0.0, 1.0)
    return rgb / rgb.max()


def sample_lighting(rng: np.random.Generator) -> LightingSpec:
    """One to three lights from random directions (elevation 30-90 deg), 2700-7500 K,
    total diffuse 0.45-1.1, some glare and, for one draw in four, shadows."""
    count = int(rng.integers(1, 4))
    total = float(rng.uniform(0.45, 1.1))
    shares = rng.dirichlet(np.ones(count) * 2.0)
    lights = []
    for i in range(count):
        elevation = math.radians(float(rng.uniform(30.0, 90.0)))
        azimuth = float(rng.uniform(-math.pi, math.pi))
        direction = (
            -math.cos(elevation) * math.cos(azimuth),
            -math.cos(elevation) * math.sin(azimuth),
            -math.sin(elevation),
        )
        tint = _kelvin_rgb(float(rng.uniform(2700.0, 7500.0)))
        diffuse = total * float(shares[i]) * tint
        specular = float(rng.uniform(0.0, 0.5)) * tint
        lights.append(
            LightSpec(
                direction=direction,
                diffuse_rgb=tuple(float(v) for v in diffuse),
                specular_rgb=tuple(float(v) for v in specular),
                castshadow=bool(i == 0 and rng.random() < 0.25),
            )
        )
    return LightingSpec(
        lights=tuple(lights),
        ambient=float(rng.uniform(0.15, 0.45)),
        headlight_diffuse=float(rng.uniform(0.0, 0.3)),
        paint_specular=float(rng.uniform(0.0, 0.6)),
        paint_shininess=float(rng.uniform(0.05, 0.8)),
    )


def apply_lighting(spec: mujoco.MjSpec, lighting: LightingSpec) -> None:
    """Replace the default lights of a tabletop *spec* (before compiling) by *lighting*'s
    and set the headlight, shadows and the glare of the painted materials."""
    for name in DEFAULT_LIGHTS:
        light = spec.light(name)
        if light is not None:
            spec.delete(light)
    for i, light in enumerate(lighting.lights):
        direction = np.asarray(light.direction, float)
        direction /= np.linalg.norm(direction)
        spec.worldbody.add_light(
            name=f"light_random_{i}",
            type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
            pos=list(np.array([0.5, 0.0, 0.0]) - 2.0 * direction),
            dir=list(direction),
            diffuse=list(light.diffuse_rgb),
            specular=list(light.specular_rgb),
            ambient=[0.0, 0.0, 0.0],
            castshadow=light.castshadow,
        )
    visual = spec.visual
    visual.headlight.ambient = [lighting.ambient] * 3
    visual.headlight.diffuse = [lighting.headlight_diffuse] * 3
    visual.quality.shadowsize = 2048 if lighting.shadows else 0
    for colour in COLOUR_RGBA:
        material = spec.material(f"mat_{colour}")
        if material is not None:
            material.specular = lighting.paint_specular
            material.shininess = lighting.paint_shininess


# ---- paint -----------------------------------------------------------------------------
def sample_paint(rng: np.random.Generator) -> PaintSpec:
    """Each paint moved in hue (red up to 25 deg towards orange), saturation (down to
    40%: light blue, pale green) and brightness (70-110%)."""
    out: dict[str, tuple[float, float, float, float]] = {}
    for colour, (r, g, b, a) in COLOUR_RGBA.items():
        h, s, v = colorsys.rgb_to_hsv(r, g, b)
        if s < 0.3:  # achromatic paints: brightness only
            v = float(np.clip(v * rng.uniform(0.8, 1.1), 0.0, 1.0))
        else:
            shift = rng.uniform(-6.0, 25.0) if colour == "red" else rng.uniform(-12.0, 12.0)
            h = (h + shift / 360.0) % 1.0
            s = float(np.clip(s * rng.uniform(0.4, 1.0), 0.0, 1.0))
            v = float(np.clip(v * rng.uniform(0.7, 1.1), 0.0, 1.0))
        nr, ng, nb = colorsys.hsv_to_rgb(h, s, v)
        out[colour] = (float(nr), float(ng), float(nb), a)
    return PaintSpec(rgba=out)


def apply_paint(spec: mujoco.MjSpec, paint: PaintSpec) -> None:
    """Set the rgba of each painted material (``mat_<colour>``) the spec has."""
    for colour, rgba in paint.rgba.items():
        material = spec.material(f"mat_{colour}")
        if material is not None:
            material.rgba = list(rgba)


# ---- sensor ----------------------------------------------------------------------------
def sample_sensor(rng: np.random.Generator) -> SensorSpec:
    """Exposure -0.8..+0.9 EV, white balance ±20%, uneven light up to 45%, blur up to
    1 px (optical, in linear light; more than that smears a 20 px marker's cells), shot
    and read noise, JPEG quality 35-95, depth noise 0.5-3 mm at 1 m, up to
    3% depth holes."""
    return SensorSpec(
        exposure=float(2.0 ** rng.uniform(-0.8, 0.9)),
        white_balance=(float(rng.uniform(0.8, 1.2)), 1.0, float(rng.uniform(0.8, 1.2))),
        uneven_light=float(rng.uniform(0.0, 0.45)),
        blur_sigma_px=float(rng.uniform(0.0, 1.0)),
        shot_noise=float(rng.uniform(0.0, 0.04)),
        read_noise_dn=float(rng.uniform(0.0, 4.0)),
        jpeg_quality=int(rng.integers(35, 96)),
        depth_noise_m=float(rng.uniform(0.0005, 0.003)),
        depth_hole_share=float(rng.uniform(0.0, 0.03)),
    )


#: sRGB-ish decoding of 8-bit values to linear light (a plain 2.2 gamma).
_DECODE = ((np.arange(256, dtype=np.float32) / 255.0) ** 2.2).astype(np.float32)


def _smooth_field(shape: tuple[int, int], rng: np.random.Generator, cells: int = 4) -> np.ndarray:
    """A smooth random field (H, W) in -1..1: a few light pools across the image."""
    coarse = rng.uniform(-1.0, 1.0, (cells, cells)).astype(np.float32)
    return np.asarray(cv2.resize(coarse, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)).clip(-1.0, 1.0)


def apply_sensor(
    rgb: np.ndarray, depth: np.ndarray | None, sensor: SensorSpec, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray | None]:
    """The image (H, W, 3) uint8 and depth (H, W) float32 m (or None) as *sensor* gives
    them; lost depth pixels are 0."""
    linear = _DECODE[rgb]
    gain = sensor.exposure * np.asarray(sensor.white_balance, np.float32)
    if sensor.uneven_light > 0:
        field = 1.0 + sensor.uneven_light * _smooth_field(rgb.shape[:2], rng)
        linear = linear * field[..., None]
    linear = linear * gain
    if sensor.blur_sigma_px > 0.05:
        linear = cv2.GaussianBlur(linear, (0, 0), sensor.blur_sigma_px)
    if sensor.shot_noise > 0:
        linear = linear + rng.normal(0.0, 1.0, linear.shape).astype(np.float32) * sensor.shot_noise * np.sqrt(
            np.clip(linear, 0.0, None)
        )
    encoded = np.clip(linear, 0.0, 1.0) ** (1.0 / 2.2) * 255.0
    if sensor.read_noise_dn > 0:
        encoded = encoded + rng.normal(0.0, sensor.read_noise_dn, encoded.shape).astype(np.float32)
    out = np.clip(np.round(encoded), 0, 255).astype(np.uint8)
    if sensor.jpeg_quality is not None:
        ok, buffer = cv2.imencode(".jpg", out[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(sensor.jpeg_quality)])
        decoded = cv2.imdecode(buffer, cv2.IMREAD_COLOR) if ok else None
        if decoded is not None:
            out = np.ascontiguousarray(np.asarray(decoded)[..., ::-1])
    if depth is None:
        return out, None
    noisy = depth.astype(np.float32).copy()
    finite = np.isfinite(noisy) & (noisy > 0)
    noisy[finite] += rng.normal(0.0, 1.0, int(finite.sum())).astype(np.float32) * sensor.depth_noise_m * noisy[
        finite
    ] ** 2
    if sensor.depth_hole_share > 0:
        field = _smooth_field(depth.shape, rng, cells=24) + rng.normal(0.0, 0.05, depth.shape).astype(np.float32)
        noisy[field > np.quantile(field, 1.0 - sensor.depth_hole_share)] = 0.0
    return out, noisy


# ---- sizes -----------------------------------------------------------------------------
def scale_sizes(layout: Layout, rng: np.random.Generator, spread: float = 0.4, tries: int = 6) -> Layout:
    """*layout* with each block and case scaled uniformly by 1 ± up to *spread*, keeping
    the layout valid (a scale that makes it overlap or leave the view is drawn again,
    nearer 1) and blocks' footprints at least MIN_BLOCK_FOOTPRINT_M. Objects that stand
    on others (none in the settings) keep their size."""
    objects = list(layout.objects)
    for i, obj in enumerate(objects):
        if obj.kind not in SCALED_KINDS or obj.is_asset or obj.position_m[2] > 1e-6:
            continue
        for attempt in range(tries):
            reach = spread * (1.0 - attempt / tries)
            scale = float(rng.uniform(1.0 - reach, 1.0 + reach))
            candidate = _scaled(obj, scale)
            trial = layout.model_copy(update={"objects": [*objects[:i], candidate, *objects[i + 1 :]]})
            if not trial.problems():
                objects[i] = candidate
                break
    return layout.model_copy(update={"objects": objects})


def _scaled(obj: ObjectSpec, scale: float) -> ObjectSpec:
    if obj.kind is not ObjectKind.CASE:
        scale = max(scale, MIN_BLOCK_FOOTPRINT_M / min(obj.size_m[0], obj.size_m[1]))
    size = tuple(round(v * scale, 4) for v in obj.size_m)
    return obj.model_copy(update={"size_m": size})


def sample_appearance(
    rng: np.random.Generator, *, lighting: bool = True, paint: bool = True, sensor: bool = True
) -> AppearanceConfig:
    """Lighting, paint and sensor drawn from *rng* (each optional)."""
    return AppearanceConfig(
        lighting=sample_lighting(rng) if lighting else None,
        paint=sample_paint(rng) if paint else None,
        sensor=sample_sensor(rng) if sensor else None,
    )


def apply_appearance(spec: mujoco.MjSpec, appearance: AppearanceConfig) -> None:
    """Lighting and paint of *appearance* on a tabletop spec (the sensor acts on images)."""
    if appearance.paint is not None:
        apply_paint(spec, appearance.paint)
    if appearance.lighting is not None:
        apply_lighting(spec, appearance.lighting)
