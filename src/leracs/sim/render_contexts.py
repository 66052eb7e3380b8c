"""Rendering contexts kept from closed renderers, for the next model with the same visual assets.

Making an ``MjrContext`` uploads every mesh and texture of a model: about 0.4 s for the
Franka's visual meshes, paid by every new world. Worlds of one setting share those assets
(only poses, sizes and physics differ), so a closed renderer's OpenGL context and
``MjrContext`` are kept and handed to the next renderer whose model has byte-identical
assets (``assets_key``), instead of being freed. Only the EGL back end is pooled.

A kept context is handed only to a renderer on the thread that made it: the pool is per
thread, and a renderer closed (or collected) on another thread is never pooled. An
``MjrContext`` freed while another thread's or another renderer's GL context is current
deletes that context's textures and buffers, and Mesa's software rasteriser crashed in a
worker (a general protection fault in ``swrast_dri.so``) where such hand-offs could
happen; contexts that cannot be freed on their own thread are kept (leaked) instead.
Validation workers and the rig run all rendering on one thread each, so the per-thread
pool loses none of the reuse there.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import threading
from typing import Any

import mujoco
import numpy as np

#: The model fields ``mjr_makeContext`` reads: meshes, textures, materials, height fields,
#: skins and flexes (all of them hashed, read or not).
_ASSET_PREFIXES = ("mesh_", "tex_", "mat_", "hfield_", "skin_", "flex")
_VISUAL_GROUPS = ("global_", "quality", "headlight", "map", "scale", "rgba")
#: Idle contexts kept at most (one per setting in a validation worker).
MAX_IDLE = 2

_lock = threading.Lock()
#: (assets key, owner thread, GL context, MjrContext) of each idle context.
_idle: list[tuple[bytes, int, Any, mujoco.MjrContext]] = []
#: Contexts that could not be freed on the thread that made them: never freed.
_stranded: list[tuple[Any, mujoco.MjrContext | None]] = []
_exit_hook = False


def gl_backend() -> str:
    """The OpenGL back end ``MUJOCO_GL`` names (``egl`` when unset)."""
    return os.environ.get("MUJOCO_GL", "").strip().lower() or "egl"


def pooling_enabled() -> bool:
    return gl_backend() == "egl"


def assets_key(model: mujoco.MjModel, width: int, height: int) -> bytes:
    """A digest of everything a rendering context is made from, at one image size."""
    h = hashlib.blake2b(digest_size=20)
    h.update(np.asarray([width, height], np.int64).tobytes())
    for name in sorted(dir(model)):
        if name.startswith(_ASSET_PREFIXES):
            value = getattr(model, name)
            if isinstance(value, np.ndarray):
                h.update(name.encode())
                h.update(np.ascontiguousarray(value).tobytes())
    planes = model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
    for array in (model.geom_type, model.geom_matid, model.geom_dataid, model.geom_size[planes]):
        h.update(np.ascontiguousarray(array).tobytes())
    for group_name in _VISUAL_GROUPS:
        group = getattr(model.vis, group_name)
        for attr in sorted(a for a in dir(group) if not a.startswith("_")):
            value = getattr(group, attr)
            if not callable(value):
                h.update(attr.encode())
                h.update(np.asarray(value, dtype=np.float64).tobytes())
    h.update(np.asarray([model.stat.extent, *model.stat.center], np.float64).tobytes())
    return h.digest()


def take(key: bytes) -> tuple[Any, mujoco.MjrContext] | None:
    """An idle (GL context, MjrContext) made for *key* on this thread, now current; None if none."""
    thread = threading.get_ident()
    with _lock:
        found = next((i for i, entry in enumerate(_idle) if entry[0] == key and entry[1] == thread), None)
        if found is None:
            return None
        _, _, gl, context = _idle.pop(found)
    gl.make_current()
    return gl, context


def give(key: bytes, gl: Any, context: mujoco.MjrContext) -> None:
    """Keep a closed renderer's contexts (made on this thread) for a later ``take`` here;
    frees the oldest beyond MAX_IDLE."""
    global _exit_hook
    from mujoco.egl import EGL_DISPLAY, egl_ext

    gl.make_current()
    egl_ext.eglMakeCurrent(EGL_DISPLAY, egl_ext.EGL_NO_SURFACE, egl_ext.EGL_NO_SURFACE, egl_ext.EGL_NO_CONTEXT)
    with _lock:
        _idle.append((key, threading.get_ident(), gl, context))
        evicted = _idle[:-MAX_IDLE] if len(_idle) > MAX_IDLE else []
        del _idle[: len(evicted)]
        if not _exit_hook:
            # Registered after mujoco.egl's own hook, so it runs before the display ends.
            atexit.register(free_all)
            _exit_hook = True
    for _, _, old_gl, old_context in evicted:
        free(old_gl, old_context)


def free(gl: Any, context: mujoco.MjrContext) -> None:
    """Free *context* with its own GL context current, then the GL context."""
    gl.make_current()
    context.free()
    gl.free()


def strand(gl: Any, context: mujoco.MjrContext | None) -> None:
    """Keep contexts that cannot be freed safely here (another thread made them) until exit."""
    with _lock:
        _stranded.append((gl, context))


def free_all() -> None:
    """Free every idle context (at exit, or for a test); one that cannot be made current
    here (still current on a thread that is gone) is left to the process's end."""
    with _lock:
        idle = list(_idle)
        _idle.clear()
    for _, _, gl, context in idle:
        try:
            free(gl, context)
        except RuntimeError:
            strand(gl, context)


def idle_count() -> int:
    with _lock:
        return len(_idle)
