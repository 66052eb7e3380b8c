"""``sensor``: the frames a real RGB-D camera gives.

The image side (noise, blur, JPEG compression, exposure and white-balance shifts) is
:mod:`leracs.sim.appearance`'s, shared with the perception benchmarks; this module adds
the depth side: noise that grows with the square of the distance (about 1 mm at 0.5 m,
as a structured-light or stereo camera gives), and holes (unknown depth, 0) in small
patches and along depth edges.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from leracs.errors import UsageError
from leracs.experiments.conditions.base import Condition

if TYPE_CHECKING:
    from leracs.perception.camera import Frame

#: Depth noise: sigma = DEPTH_NOISE_M_PER_M2 * depth^2 (m).
DEPTH_NOISE_M_PER_M2 = (0.002, 0.005)
#: Share of pixels lost in hole patches, and where the depth jumps by more than EDGE_JUMP_M.
HOLE_FRACTION = (0.01, 0.04)
EDGE_JUMP_M = 0.02
EDGE_DROP = 0.5


def appearance_module() -> object:
    try:
        from leracs.sim import appearance  # type: ignore[attr-defined]
    except ImportError:
        raise UsageError(
            "the sensor and lighting conditions need leracs.sim.appearance (the image side of a real camera), "
            "which this checkout lacks; choose from: clean, calibration, physics, clutter, disturbance"
        ) from None
    return appearance


def noisy_depth(depth: np.ndarray, rng: np.random.Generator, sigma_m_per_m2: float, holes: float) -> np.ndarray:
    """*depth* (H, W) m with distance-dependent noise, hole patches and holes at depth edges."""
    out = np.asarray(depth, np.float32).copy()
    valid = np.isfinite(out) & (out > 0)
    out[valid] += (rng.normal(size=int(valid.sum())) * sigma_m_per_m2 * out[valid] ** 2).astype(np.float32)
    h, w = out.shape
    lost = np.zeros_like(valid)
    patches = max(1, int(holes * h * w / 36))
    ys, xs = rng.integers(0, h, patches), rng.integers(0, w, patches)
    for y, x in zip(ys, xs, strict=True):
        lost[max(0, y - 3) : y + 3, max(0, x - 3) : x + 3] = True
    jump = np.zeros_like(valid)
    jump[:, 1:] |= np.abs(np.diff(out, axis=1)) > EDGE_JUMP_M
    jump[1:, :] |= np.abs(np.diff(out, axis=0)) > EDGE_JUMP_M
    lost |= jump & (rng.random(out.shape) < EDGE_DROP)
    out[lost] = 0.0
    return out


class Sensor(Condition):
    name = "sensor"
    summary = "image noise, blur, JPEG, exposure and white balance; depth noise and holes"

    def __init__(self, seed: int) -> None:
        super().__init__(seed)
        self.sigma = self.rng.uniform(*DEPTH_NOISE_M_PER_M2)
        self.holes = self.rng.uniform(*HOLE_FRACTION)
        self.applied = {"depth_noise_m_per_m2": round(self.sigma, 5), "hole_fraction": round(self.holes, 4)}
        self._image = _image_effect(self.rng.getrandbits(32), self.applied)
        self._frames = 0

    def frame(self, frame: Frame) -> Frame:
        rng = np.random.default_rng([self.seed, self._frames])
        self._frames += 1
        rgb = self._image(frame.rgb, rng)
        depth = None if frame.depth is None else noisy_depth(frame.depth, rng, self.sigma, self.holes)
        return replace(frame, rgb=rgb, depth=depth)


def _image_effect(seed: int, applied: dict[str, object]):  # type: ignore[no-untyped-def]
    """The appearance module's camera effects, drawn once per trial from *seed*."""
    appearance = appearance_module()
    effects = appearance.sensor_effects(seed)  # type: ignore[attr-defined]
    applied["image"] = getattr(effects, "describe", lambda: str(effects))()
    return lambda rgb, rng: effects.apply(rgb, rng)
