"""Live streaming to Foxglove: the SDK's WebSocket server with an execution's channels.

``leracs serve --foxglove`` and ``leracs chat --foxglove`` start :class:`FoxgloveLive` on a
loopback port (default 8765; open ``ws://127.0.0.1:8765`` in Foxglove). It carries the same
channels as the MCAP files (:mod:`leracs.session.foxglove_channels`):

* while an execution runs, its :class:`~leracs.session.mcap_log.RunLog` logs the joint
  states at the control rate and the recorder's frames here too (the rig host's
  ``foxglove`` channel sets);
* every turn of every session goes to ``/chat``, every step event to ``/plan/steps``, and
  each environment the chat shows to ``/scene`` with its markers;
* while the rig is idle and a client subscribes, the arm's state and the recorded camera
  are published *idle_hz* times a second, taken on the rig's thread (the server's rig
  host must be threaded; the terminal chat's is not, so it streams executions only).

Times are the wall clock when the message is sent.
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

import numpy as np

from leracs.errors import UsageError
from leracs.session.events import Message
from leracs.session.foxglove_channels import Channels
from leracs.session.mcap_log import Feed, RunInfo, describe_run
from leracs.session.recording import RecordingConfig

log = logging.getLogger(__name__)

DEFAULT_PORT = 8765
LOOPBACK = "127.0.0.1"


class FoxgloveLive:
    """The WebSocket server of one session service (see the module docstring)."""

    def __init__(self, service: Any, port: int = DEFAULT_PORT, *, idle_hz: float = 2.0) -> None:
        import foxglove

        self.service = service
        host = service.host
        rig = host.rig
        config = RecordingConfig()
        source = rig.recording_source(config) if hasattr(rig, "recording_source") else None
        self.camera = source.camera if source is not None else str(rig.camera)
        self.info: RunInfo = host.call(
            lambda: describe_run(
                getattr(rig, "world", None), rig.robot, self.camera, config.width, config.height, config.fps
            )
        )
        self._context = foxglove.Context()
        self.channels = Channels(self._context, self.camera)
        try:
            self.server = foxglove.start_server(name="LERACS", host=LOOPBACK, port=port, context=self._context)
        except Exception as exc:
            self.channels.close()
            raise UsageError(
                f"cannot start the Foxglove server on {LOOPBACK}:{port}: {exc}; give another --foxglove-port"
            ) from None
        self.port = int(self.server.port)
        self._feed = Feed(self.info, [], [self.channels])
        host.foxglove.append(self.channels)
        service.listeners.append(self.on_message)
        self._stop = threading.Event()
        self._idle: threading.Thread | None = None
        if idle_hz > 0:
            self._idle = threading.Thread(target=self._publish_idle, args=(1.0 / idle_hz,), daemon=True)
            self._idle.name = "leracs-foxglove-idle"
            self._idle.start()

    @property
    def url(self) -> str:
        return f"ws://{LOOPBACK}:{self.port}"

    # ---- chat and plan ---------------------------------------------------------------
    def on_message(self, message: Message) -> None:
        """A session's turn or step event, as it happens."""
        ns = time.time_ns()
        try:
            if message.type == "turn" and message.turn is not None:
                turn = message.turn
                self.channels.turn(ns, turn.role.value, turn.kind.value, turn.text)
                if turn.kind.value == "environment" and isinstance(turn.data.get("environment"), dict):
                    self.channels.scene(ns, turn.data["environment"], self._markers(message.session_id))
            elif message.type == "step" and message.step is not None:
                s = message.step
                self.channels.step(ns, s.index, s.total, s.call, s.status, s.message)
        except Exception as exc:  # the live view must never stop a session
            log.warning("foxglove live: %s", exc)

    def _markers(self, session_id: str) -> dict[str, Any] | None:
        store = self.service.store
        row = store.session(session_id)
        if row.environment_id is None:
            return None
        return store.environment_with_markers(row.environment_id)[1]

    # ---- the idle arm ----------------------------------------------------------------
    def _publish_idle(self, period_s: float) -> None:
        host = self.service.host
        while not self._stop.wait(period_s):
            if host.busy or not self.wanted():
                continue
            try:
                values, image = host.submit(self._grab).result(timeout=5.0)
            except Exception as exc:
                log.debug("foxglove live: no idle frame: %s", exc)
                continue
            now = time.time()
            self._feed.sample(now, now, values)
            self._feed.frame(now, _jpeg(image), image.shape[1], image.shape[0])

    def wanted(self) -> bool:
        """Whether a client subscribes to anything."""
        return self.channels.subscribed()

    def _grab(self) -> tuple[list[float], np.ndarray]:
        """On the rig's thread: the arm's state and the recorded camera's image."""
        rig = self.service.host.rig
        robot = rig.robot
        pose = robot.tcp_pose()
        q = [float(v) for v in robot.joint_positions()]
        values = [*q, float(robot.gripper_state().width_m), *map(float, pose.position_m), *map(float, pose.quat_wxyz)]
        view = getattr(rig, "view", None)
        image = view(self.camera) if callable(view) and self.camera in rig.cameras else rig.live_frame()
        return values, np.asarray(image)

    def close(self) -> None:
        self._stop.set()
        if self._idle is not None:
            self._idle.join(timeout=10)
        host = self.service.host
        if self.channels in host.foxglove:
            host.foxglove.remove(self.channels)
        if self.on_message in self.service.listeners:
            self.service.listeners.remove(self.on_message)
        self.server.stop()
        self.channels.close()


def _jpeg(image: np.ndarray) -> bytes:
    from leracs.session.live import jpeg_bytes
    from leracs.session.mcap_log import JPEG_QUALITY

    return jpeg_bytes(image, JPEG_QUALITY)
