"""Offscreen rendering of RGB, depth and segmentation images.

One OpenGL context per image size, made once and reused, and kept after a world closes
for the next world with the same meshes and textures (``render_contexts``). The GL back
end follows ``MUJOCO_GL`` (``egl`` when unset, or ``osmesa``, ``glfw``) and is chosen here
rather than by mujoco.Renderer, so rendering works whatever imported mujoco first.

Images: RGB (H, W, 3) uint8; depth (H, W) float32, metres along the optical axis (the
far clipping plane where nothing is hit); segmentation (H, W) int32, the id of the
object each pixel shows (see ``geom_segment``), -1 for anything else.
"""

from __future__ import annotations

import threading
from typing import Any, Literal

import mujoco
import numpy as np

from leracs.sim import render_contexts
from leracs.sim.errors import SimError

ImageKind = Literal["rgb", "depth", "segmentation"]
IMAGE_KINDS: tuple[ImageKind, ...] = ("rgb", "depth", "segmentation")
GL_BACKENDS = ("egl", "osmesa", "glfw")


def gl_context_class() -> Any:
    """The GLContext class of the back end ``MUJOCO_GL`` names (default egl)."""
    backend = render_contexts.gl_backend()
    try:
        if backend == "egl":
            from mujoco.egl import GLContext as egl_context

            return egl_context
        if backend == "osmesa":
            from mujoco.osmesa import GLContext as osmesa_context

            return osmesa_context
        if backend == "glfw":
            from mujoco.glfw import GLContext as glfw_context

            return glfw_context
    except (ImportError, OSError, AttributeError) as exc:
        raise SimError(
            f"the {backend} OpenGL back end is not available ({exc}); install libegl1 and "
            "libgl1-mesa-dri, or set MUJOCO_GL=osmesa with libosmesa6"
        ) from None
    raise SimError(f"MUJOCO_GL={backend!r} cannot render offscreen; use one of: {', '.join(GL_BACKENDS)}")


class OffscreenRenderer:
    """Renders one model's fixed cameras at one image size."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, max_geom: int = 2000) -> None:
        self._model = model
        self.width, self.height = width, height
        #: The thread that made the GL context: the only one that may free or keep it.
        self._thread = threading.get_ident()
        self._gl: Any = None
        self._key = render_contexts.assets_key(model, width, height) if render_contexts.pooling_enabled() else None
        try:
            kept = render_contexts.take(self._key) if self._key is not None else None
            if kept is not None:
                self._gl, self._context = kept
            else:
                self._gl = gl_context_class()(width, height)
                self._gl.make_current()
                self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        except SimError:
            raise
        except Exception as exc:  # GL back ends raise many types
            raise SimError(
                f"cannot open an offscreen OpenGL context ({type(exc).__name__}: {exc}); "
                "with MUJOCO_GL=egl install libegl1, libegl-mesa0 and libgl1-mesa-dri"
            ) from None
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=max_geom)
        # Shadows only where the model asks for them (a randomised appearance may).
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(model.vis.quality.shadowsize) > 0
        self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._rect = mujoco.MjrRect(0, 0, width, height)
        extent = float(model.stat.extent)
        self._near_m = float(model.vis.map.znear) * extent
        self._far_m = float(model.vis.map.zfar) * extent

    def render(self, data: mujoco.MjData, camera_id: int, kind: ImageKind) -> np.ndarray:
        """One image of *kind* from camera *camera_id*; poses in *data* must be current."""
        if self._gl is None:
            raise SimError("this renderer was closed")
        self._gl.make_current()
        self._camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(
            self._model,
            data,
            self._option,
            None,
            self._camera,
            mujoco.mjtCatBit.mjCAT_ALL,
            self._scene,
        )
        if kind == "rgb":
            mujoco.mjr_render(self._rect, self._scene, self._context)
            rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
            mujoco.mjr_readPixels(rgb, None, self._rect, self._context)
            return np.flipud(rgb).copy()
        flags = self._scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            mujoco.mjr_render(self._rect, self._scene, self._context)
            if kind == "depth":
                raw = np.empty((self.height, self.width), dtype=np.float32)
                mujoco.mjr_readPixels(None, raw, self._rect, self._context)
                return np.flipud(self._metric_depth(raw)).copy()
            ids = np.empty((self.height, self.width, 3), dtype=np.uint8)
            mujoco.mjr_readPixels(ids, None, self._rect, self._context)
        finally:
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = False
            flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = False
        return np.flipud(self._geom_ids(ids)).copy()

    def _metric_depth(self, raw: np.ndarray) -> np.ndarray:
        """Reversed-Z depth buffer (1 near, 0 far) -> distance along the optical axis (m)."""
        near, far = np.float32(self._near_m), np.float32(self._far_m)
        c = -(far + near) / (far - near)
        d = -(np.float32(2) * far * near) / (far - near)
        c_rev, d_rev = np.float32(-0.5) * c - np.float32(0.5), np.float32(-0.5) * d
        return (d_rev / (raw.astype(np.float64) + c_rev)).astype(np.float32)

    def _geom_ids(self, ids: np.ndarray) -> np.ndarray:
        """Id-colour image -> geom id per pixel (-1 where no geom)."""
        code = ids[:, :, 0].astype(np.int64) | ids[:, :, 1].astype(np.int64) << 8 | ids[:, :, 2].astype(np.int64) << 16
        table = np.full(self._scene.ngeom + 2, -1, dtype=np.int32)
        for i in range(self._scene.ngeom):
            geom = self._scene.geoms[i]
            if geom.segid >= 0 and geom.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                table[geom.segid + 1] = geom.objid
        return table[np.clip(code, 0, len(table) - 1)]

    def close(self) -> None:
        """Keep the contexts for a later renderer on this thread, or free them; closed on
        another thread than the one that made them, they are kept aside, never freed there."""
        gl, self._gl = self._gl, None
        if gl is None:
            return
        if threading.get_ident() != self._thread:
            render_contexts.strand(gl, self._context)
        elif self._key is not None:
            render_contexts.give(self._key, gl, self._context)
        else:
            render_contexts.free(gl, self._context)

    def __del__(self) -> None:
        # A renderer dropped without close(): its MjrContext must not be freed by the
        # garbage collector while some other GL context is current.
        if getattr(self, "_gl", None) is not None:
            render_contexts.strand(self._gl, getattr(self, "_context", None))
            self._gl = None


class RendererPool:
    """Renderers of one model keyed by (width, height); segmentation as object ids."""

    def __init__(self, model: mujoco.MjModel, geom_segment: np.ndarray) -> None:
        """*geom_segment*: (ngeom,) int32, the segment id of each geom (-1 for none)."""
        self._model = model
        self._geom_segment = np.append(geom_segment, -1).astype(np.int32)
        self._renderers: dict[tuple[int, int], OffscreenRenderer] = {}

    def render(self, data: mujoco.MjData, camera_id: int, kind: ImageKind, width: int, height: int) -> np.ndarray:
        renderer = self._renderers.get((width, height))
        if renderer is None:
            renderer = OffscreenRenderer(self._model, width, height)
            self._renderers[(width, height)] = renderer
        image = renderer.render(data, camera_id, kind)
        if kind == "segmentation":
            # Index -1 (no geom) picks the appended -1.
            return self._geom_segment[image]
        return image

    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()
