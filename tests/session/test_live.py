"""The live view's frame bus and its choice between rendering now and the recorder's frames."""

from __future__ import annotations

import threading
import time
from concurrent.futures import Future
from typing import Any

import numpy as np
import pytest

from leracs.errors import UsageError
from leracs.session.live import FrameBus, LiveView, default_live_camera, jpeg_bytes
from tests.session.fakes import FakeRig


def test_the_bus_hands_out_only_newer_frames_and_waits_for_them() -> None:
    bus = FrameBus()
    assert bus.wait_newer("front", 0, 0.01) is None
    image = np.zeros((4, 4, 3), np.uint8)
    bus.publish("front", image)
    first = bus.latest("front")
    assert first is not None and bus.wait_newer("front", 0, 0.01) == first
    assert bus.wait_newer("front", first.seq, 0.01) is None
    threading.Timer(0.05, bus.publish, ("front", image + 1)).start()
    later = bus.wait_newer("front", first.seq, 2.0)
    assert later is not None and later.seq > first.seq and int(later.image[0, 0, 0]) == 1
    bus.want("wrist")
    assert bus.wanted() == ["wrist"]


def _now(fn: Any) -> Future[Any]:
    future: Future[Any] = Future()
    future.set_result(fn())
    return future


def test_an_idle_rig_renders_each_frame_and_a_busy_one_gives_the_recorders() -> None:
    rig = FakeRig()
    bus = FrameBus()
    busy = False
    renders = []

    def submit(fn: Any) -> Future[Any]:
        renders.append(1)
        return _now(fn)

    view = LiveView(rig, bus, submit, lambda: busy)
    assert view.check_camera(None) == default_live_camera(rig) == "top"  # no front camera on this rig
    with pytest.raises(UsageError, match="choose one of: top, wrist"):
        view.check_camera("front")
    first = view.next_frame("top", 0, period_s=0.0)
    assert first is not None and first.image.shape == rig.live_frame().shape and renders == [1]
    busy = True
    threading.Timer(0.05, bus.publish, ("top", np.ones((8, 8, 3), np.uint8))).start()
    second = view.next_frame("top", first.seq, period_s=0.0, timeout_s=2.0)
    assert second is not None and second.image.shape == (8, 8, 3) and renders == [1]
    assert view.next_frame("top", second.seq, period_s=0.0, timeout_s=0.05) is None


def test_frames_come_paced_as_jpeg() -> None:
    view = LiveView(FakeRig(), FrameBus(), _now, lambda: False)
    started = time.monotonic()
    frames = []
    for jpeg in view.jpeg_frames("top", fps=20):
        frames.append(jpeg)
        if len(frames) == 5:
            break
    assert all(f[:2] == b"\xff\xd8" for f in frames)
    assert time.monotonic() - started >= 4 / 20 - 0.02
    assert jpeg_bytes(np.zeros((8, 8, 3), np.uint8))[:2] == b"\xff\xd8"
