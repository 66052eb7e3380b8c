"""The live view: the latest image per camera and an MJPEG-ready stream of JPEG frames.

:class:`FrameBus` (one per :class:`~leracs.session.rig.RigHost`) holds the newest image
of each camera. While the rig is idle, :class:`LiveView` renders the wanted camera on the
rig's thread (renderers and MuJoCo data are not thread-safe); during an execution the rig
thread is busy moving the arm, so the recorder publishes its frames here instead (see
:mod:`leracs.session.recording`), and renders the other wanted cameras from its own copy
of the world.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import cv2
import numpy as np

from leracs.registry import UnknownNameError

log = logging.getLogger(__name__)

#: How long (s) a stream's interest in a camera lasts after its last frame request.
WANT_S = 2.0
MAX_STREAM_FPS = 30.0


@runtime_checkable
class ViewingRig(Protocol):
    """A rig that can render any of its cameras without moving the arm (the simulator)."""

    def view(self, camera: str) -> np.ndarray: ...


@dataclass(frozen=True)
class LiveFrame:
    seq: int
    at_s: float  # time.monotonic() when published
    image: np.ndarray  # (H, W, 3) uint8 RGB


class FrameBus:
    """The latest image per camera; thread-safe. Consumers wait for a newer one."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._frames: dict[str, LiveFrame] = {}
        self._wanted: dict[str, float] = {}
        self._seq = 0

    def publish(self, camera: str, image: np.ndarray) -> None:
        with self._cond:
            self._seq += 1
            self._frames[camera] = LiveFrame(self._seq, time.monotonic(), image)
            self._cond.notify_all()

    def latest(self, camera: str) -> LiveFrame | None:
        with self._cond:
            return self._frames.get(camera)

    def wait_newer(self, camera: str, after_seq: int, timeout_s: float) -> LiveFrame | None:
        """The camera's frame newer than *after_seq*, waiting up to *timeout_s*; None if none came."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while True:
                frame = self._frames.get(camera)
                if frame is not None and frame.seq > after_seq:
                    return frame
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._cond.wait(left)

    def want(self, camera: str) -> None:
        """Note that a stream is showing *camera* (the recorder renders it too while executing)."""
        with self._cond:
            self._wanted[camera] = time.monotonic()

    def wanted(self) -> list[str]:
        now = time.monotonic()
        with self._cond:
            return [c for c, at in self._wanted.items() if now - at < WANT_S]


def jpeg_bytes(image: np.ndarray, quality: int = 80) -> bytes:
    """RGB (H, W, 3) uint8 -> JPEG."""
    bgr = cv2.cvtColor(np.ascontiguousarray(image, dtype=np.uint8), cv2.COLOR_RGB2BGR)
    ok, data = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return bytes(data.tobytes())


def default_live_camera(rig: Any) -> str:
    """``front`` (the third-person view that shows the arm) where the rig has it, else its camera."""
    cameras = tuple(rig.cameras)
    return "front" if "front" in cameras else str(rig.camera)


class LiveView:
    """JPEG frames of one camera at up to *fps*, from the rig when idle or the recorder when busy.

    *submit* queues a function on the rig's thread and returns a Future; *busy* tells
    whether an execution holds the rig's thread."""

    def __init__(
        self,
        rig: Any,
        bus: FrameBus,
        submit: Callable[[Callable[[], np.ndarray]], Any],
        busy: Callable[[], bool],
    ) -> None:
        self.rig = rig
        self.bus = bus
        self._submit = submit
        self._busy = busy

    def check_camera(self, camera: str | None) -> str:
        name = camera or default_live_camera(self.rig)
        cameras = tuple(self.rig.cameras)
        if name not in cameras:
            raise UnknownNameError("camera", name, list(cameras))
        return name

    def _render(self, camera: str) -> np.ndarray:
        """On the rig's thread: *camera* rendered where the rig can, else its present camera."""
        if isinstance(self.rig, ViewingRig):
            return self.rig.view(camera)
        return np.asarray(self.rig.live_frame())

    def next_frame(self, camera: str, after_seq: int, period_s: float, timeout_s: float = 3.0) -> LiveFrame | None:
        """A frame of *camera* newer than *after_seq*: rendered now when the rig is idle
        (or reused when another stream rendered one within *period_s*), else the recorder's."""
        self.bus.want(camera)
        latest = self.bus.latest(camera)
        if latest is not None and latest.seq > after_seq and time.monotonic() - latest.at_s < period_s:
            return latest
        if not self._busy():
            future = self._submit(lambda: self._render(camera))
            try:
                image = future.result(timeout=timeout_s)
            except TimeoutError:
                return self.bus.wait_newer(camera, after_seq, 0.0)
            except Exception as exc:  # a camera that fails must not kill the server's stream
                log.warning("live view of %s failed: %s", camera, exc)
                return None
            self.bus.publish(camera, image)
            return self.bus.latest(camera)
        return self.bus.wait_newer(camera, after_seq, timeout_s)

    def jpeg_frames(self, camera: str, fps: float, stop: Callable[[], bool] | None = None) -> Iterator[bytes]:
        """JPEG frames of *camera* at up to *fps* until *stop()* (blocking generator)."""
        period_s = 1.0 / max(0.5, min(fps, MAX_STREAM_FPS))
        seq = 0
        while stop is None or not stop():
            started = time.monotonic()
            frame = self.next_frame(camera, seq, period_s)
            if frame is not None:
                seq = frame.seq
                yield jpeg_bytes(frame.image)
            wait = period_s - (time.monotonic() - started)
            if wait > 0:
                time.sleep(wait)
