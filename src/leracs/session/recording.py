"""Recordings of executions: a camera's frames with the running step overlaid, as MP4.

Every execution of a session is recorded to ``<session>/recordings/<run>.mp4`` (H.264,
yuv420p, through the ffmpeg binary that the imageio-ffmpeg wheel ships), optionally also
as a GIF. The frames come from a :class:`FrameSource` that the rig provides:

* the simulator (:class:`SimFrameSource`): after every control tick of the arm, once per
  ``1/fps`` *simulated* seconds, the world's joint state is copied (microseconds) and
  queued; the recorder's own thread renders it with its own OpenGL context from a
  render-only copy of the model (:class:`~leracs.session.sim_view.LightScene`, the arm
  drawn with its collision shapes, 4x faster than its visual meshes). The arm does not
  wait for rendering unless the queue of states is full (``max_backlog_s``), so recording
  costs little on a machine with a free core, and the video runs at simulated time
  however fast the simulation ran.
* a real camera (:class:`PollingFrameSource`): a thread grabs a frame every ``1/fps``
  wall-clock seconds.

The recorder also publishes its frames to the live view's :class:`~leracs.session.live.FrameBus`,
so the page's stream shows the arm moving while the rig's thread is busy executing.
``LERACS_RECORD=0`` turns recording off; ``LERACS_RECORD=gif`` also writes a GIF. Beside
the MP4 goes an MCAP file for Foxglove (:mod:`leracs.session.mcap_log`; ``LERACS_MCAP=0``
turns it off), made of the same frames and the arm's joint states.
"""

from __future__ import annotations

import contextlib
import logging
import os
import queue
import subprocess
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from leracs.session.live import FrameBus
from leracs.session.mcap_journal import Journal, MemoryJournal, Scene
from leracs.session.mcap_log import RunLog, open_run_log
from leracs.session.overlay import draw_caption
from leracs.session.sim_view import LightScene

log = logging.getLogger(__name__)

RECORD_ENV = "LERACS_RECORD"
#: Frames the stream of another camera gets at most while the recorder renders (per second).
LIVE_FPS = 15.0


@dataclass(frozen=True)
class RecordingConfig:
    """How executions are recorded. Sizes in pixels, rates in frames per recorded second."""

    # 480x360 at 10 fps of simulated time: rendering and encoding cost about as much CPU
    # as the simulation itself (so at most 2x its time on a busy machine, less with a free core).
    fps: float = 10.0
    width: int = 480
    height: int = 360
    gif: bool = False
    gif_fps: float = 5.0
    gif_width: int = 320
    #: Recorded seconds of states that may wait to be rendered before the arm waits for the renderer.
    max_backlog_s: float = 30.0
    crf: int = 28  # H.264 quality (lower is better, larger)
    #: Simulator: "light" draws the arm with its collision shapes (4x faster on a CPU), "full" its meshes.
    detail: str = "light"

    @classmethod
    def from_env(cls) -> RecordingConfig | None:
        """None when ``LERACS_RECORD`` is 0/off/no; a GIF too when it is ``gif``."""
        value = os.environ.get(RECORD_ENV, "").strip().lower()
        if value in ("0", "off", "no", "false"):
            return None
        return cls(gif=value == "gif")


@dataclass(frozen=True)
class RecordingResult:
    path: Path
    frames: int
    duration_s: float  # recorded time
    gif: Path | None = None


class FrameSource(Protocol):
    """Where a recorder's frames come from; see the module docstring."""

    camera: str
    #: Cameras :meth:`render` can show (the live view asks the recorder for these while it runs).
    cameras: tuple[str, ...]

    def start(self, offer: Callable[[Any, float], None], period_s: float) -> None:
        """Begin offering payloads with their time (s) every *period_s* (on the rig's thread)."""
        ...

    def render(self, payload: Any, camera: str) -> np.ndarray:
        """An (H, W, 3) uint8 image of *payload* (on the recorder's thread)."""
        ...

    def stop(self) -> None:
        """Stop offering (on the rig's thread)."""
        ...

    def close_worker(self) -> None:
        """Free what :meth:`render` made (on the recorder's thread, after the last frame)."""
        ...


@runtime_checkable
class RecordingRig(Protocol):
    """A rig with a camera to record executions with."""

    def recording_source(self, config: RecordingConfig) -> FrameSource | None: ...


# ---- sources ---------------------------------------------------------------------------
class SimFrameSource:
    """The simulator's joint state after control ticks, rendered by a :class:`LightScene`."""

    def __init__(self, world: Any, robot: Any, camera: str, width: int, height: int, detail: str = "light") -> None:
        self.world, self.robot, self.camera = world, robot, camera
        self.width, self.height, self.detail = width, height, detail
        self.cameras: tuple[str, ...] = tuple(world.camera_names)
        self._offer: Callable[[Any, float], None] | None = None
        self._period_s = 0.1
        self._next_s = 0.0
        self._scene: LightScene | None = None

    def start(self, offer: Callable[[Any, float], None], period_s: float) -> None:
        self._offer, self._period_s = offer, period_s
        # The model is copied here, on the rig's thread, while nothing steps the world.
        self._scene = LightScene(self.world, self.width, self.height, self.detail)
        self._next_s = float(self.world.data.time)
        self.robot.tick_listeners.append(self._tick)
        self._tick()

    def _tick(self) -> None:
        data = self.world.data
        now = float(data.time)
        if self._offer is None or now + 1e-9 < self._next_s:
            return
        self._next_s = max(self._next_s + self._period_s, now - self._period_s / 2)
        self._offer(data.qpos.copy(), now)

    def render(self, payload: Any, camera: str) -> np.ndarray:
        assert self._scene is not None
        return self._scene.render(payload, camera)

    def stop(self) -> None:
        self._offer = None
        with contextlib.suppress(ValueError):
            self.robot.tick_listeners.remove(self._tick)

    def close_worker(self) -> None:
        if self._scene is not None:
            self._scene.close()


class PollingFrameSource:
    """A camera polled by a thread every period (a real arm's wrist camera)."""

    def __init__(self, grab: Callable[[], np.ndarray], camera: str) -> None:
        self._grab = grab
        self.camera = camera
        self.cameras: tuple[str, ...] = (camera,)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self, offer: Callable[[Any, float], None], period_s: float) -> None:
        # Frames are timed on time.monotonic(), the clock of the MCAP's polled joint states.
        def poll() -> None:
            while not self._stop.is_set():
                at = time.monotonic()
                try:
                    offer(np.asarray(self._grab()), at)
                except Exception as exc:  # a camera hiccup must not stop the arm
                    log.warning("recording: could not grab a frame: %s", exc)
                self._stop.wait(max(0.0, period_s - (time.monotonic() - at)))

        self._thread = threading.Thread(target=poll, name="leracs-record-poll", daemon=True)
        self._thread.start()

    def render(self, payload: Any, camera: str) -> np.ndarray:
        return np.asarray(payload)

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def close_worker(self) -> None:
        return None


# ---- writing ---------------------------------------------------------------------------
def ffmpeg_exe() -> str:
    import imageio_ffmpeg

    return str(imageio_ffmpeg.get_ffmpeg_exe())


class VideoFile:
    """An H.264 MP4 written frame by frame (written to ``.part.mp4``, renamed when closed)."""

    def __init__(self, path: Path, width: int, height: int, fps: float, crf: int = 28) -> None:
        import imageio_ffmpeg

        self.path = path
        self.frames = 0
        path.parent.mkdir(parents=True, exist_ok=True)
        self._part = path.with_name(path.stem + ".part.mp4")
        self._writer = imageio_ffmpeg.write_frames(
            str(self._part),
            (width, height),
            fps=fps,
            codec="libx264",
            pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p",
            quality=None,
            macro_block_size=2,
            ffmpeg_log_level="error",
            output_params=["-preset", "ultrafast", "-crf", str(crf), "-movflags", "+faststart"],
        )
        self._writer.send(None)

    def write(self, image: np.ndarray) -> None:
        self._writer.send(np.ascontiguousarray(image, dtype=np.uint8))
        self.frames += 1

    def close(self) -> None:
        self._writer.close()
        if self.frames:
            self._part.replace(self.path)
        else:
            self._part.unlink(missing_ok=True)


def write_gif(video: Path, gif: Path, fps: float, width: int) -> None:
    """A palette GIF of *video* at *fps* and *width* (px) through ffmpeg."""
    graph = f"fps={fps},scale={width}:-1:flags=lanczos,split[a][b];[a]palettegen[p];[b][p]paletteuse"
    subprocess.run(
        [ffmpeg_exe(), "-y", "-loglevel", "error", "-i", str(video), "-vf", graph, str(gif)],
        check=True,
        timeout=120,
    )


# ---- the recorder ----------------------------------------------------------------------
class Recorder:
    """Renders offered payloads on its own thread, captions them and writes the video."""

    def __init__(self, path: Path, source: FrameSource, config: RecordingConfig, bus: FrameBus | None = None) -> None:
        self.path = path
        self.source = source
        self.config = config
        self.bus = bus
        #: The caption drawn on the frames (the running step).
        self.label = ""
        #: Called with each captioned frame and its time (s) on the recorder's thread (the MCAP log).
        self.frame_listeners: list[Callable[[np.ndarray, float], None]] = []
        self._queue: queue.Queue[tuple[Any, float, str] | None] = queue.Queue(
            maxsize=max(4, round(config.max_backlog_s * config.fps))
        )
        self._video: VideoFile | None = None
        self._failed = False
        self._t0_s: float | None = None
        self._live_at: dict[str, float] = {}
        self._thread = threading.Thread(target=self._work, name="leracs-recorder", daemon=True)
        self._stopped = False

    def start(self) -> Recorder:
        self._thread.start()
        self.source.start(self.offer, 1.0 / self.config.fps)
        return self

    def offer(self, payload: Any, t_s: float) -> None:
        """Queue a frame (called by the source); waits only while the queue is full."""
        while not self._failed and self._thread.is_alive():
            try:
                self._queue.put((payload, t_s, self.label), timeout=0.5)
                return
            except queue.Full:
                continue

    def _work(self) -> None:
        try:
            while True:
                item = self._queue.get()
                if item is None:
                    break
                if not self._failed:
                    self._frame(*item)
        finally:
            with contextlib.suppress(Exception):
                self.source.close_worker()

    def _frame(self, payload: Any, t_s: float, label: str) -> None:
        try:
            image = self.source.render(payload, self.source.camera)
            if self._t0_s is None:
                self._t0_s = t_s
            captioned = draw_caption(image, label, f"t = {t_s - self._t0_s:5.1f} s")
            for listener in self.frame_listeners:
                listener(captioned, t_s)
            if self._video is None:
                height, width = captioned.shape[:2]
                self._video = VideoFile(self.path, width, height, self.config.fps, self.config.crf)
            # Repeat a frame where the source fell behind, so the video keeps the source's time.
            due = round((t_s - self._t0_s) * self.config.fps) + 1
            for _ in range(max(1, min(due - self._video.frames, round(5 * self.config.fps)))):
                self._video.write(captioned)
            if self.bus is not None:
                self.bus.publish(self.source.camera, captioned)
                self._publish_wanted(payload)
        except Exception as exc:  # recording must never stop an execution
            self._failed = True
            log.warning("recording to %s stopped: %s", self.path, exc)

    def _publish_wanted(self, payload: Any) -> None:
        assert self.bus is not None
        now = time.monotonic()
        for camera in self.bus.wanted():
            if camera == self.source.camera or camera not in self.source.cameras:
                continue
            if now - self._live_at.get(camera, 0.0) >= 1.0 / LIVE_FPS:
                self._live_at[camera] = now
                self.bus.publish(camera, self.source.render(payload, camera))

    def stop(self) -> RecordingResult | None:
        """Stop taking frames, write what is queued and close the file; None if nothing was recorded."""
        if self._stopped:
            return None
        self._stopped = True
        self.source.stop()
        self._queue.put(None)
        self._thread.join()
        video = self._video
        if video is None:
            return None
        try:
            video.close()
        except Exception as exc:
            log.warning("recording to %s could not be finished: %s", self.path, exc)
            return None
        if video.frames == 0:
            return None
        gif = None
        if self.config.gif:
            gif = self.path.with_suffix(".gif")
            try:
                write_gif(self.path, gif, self.config.gif_fps, self.config.gif_width)
            except (OSError, subprocess.SubprocessError) as exc:
                log.warning("no GIF of %s: %s", self.path, exc)
                gif = None
        return RecordingResult(self.path, video.frames, video.frames / self.config.fps, gif)


class Recording:
    """One execution's recording as the session sees it (a no-op when there is no camera):
    the video, and the MCAP *log* beside it (finished by :meth:`close`)."""

    def __init__(self, recorder: Recorder | None, log: RunLog | None = None) -> None:
        self.recorder = recorder
        self.log = log
        self.result: RecordingResult | None = None
        self.mcap: Path | None = None
        if recorder is not None and log is not None:
            recorder.frame_listeners.append(log.offer_frame)

    def step(self, event: Any) -> None:
        """Caption the frames with the step *event* (a StepEventModel) while it runs."""
        if self.log is not None:
            self.log.step(event)
        if self.recorder is not None and getattr(event, "status", "") == "running":
            self.recorder.label = f"{event.index + 1}/{event.total} {event.call}"

    def caption(self, text: str) -> None:
        if self.recorder is not None:
            self.recorder.label = text

    def stop(self) -> RecordingResult | None:
        """Stop taking frames and samples (on the rig's thread); the video, if one was recorded."""
        if self.recorder is not None and self.result is None:
            self.result = self.recorder.stop()
        if self.log is not None:
            self.log.stop()
        return self.result

    def close(self) -> Path | None:
        """stop(), then finish the MCAP with what the journal holds; its path (None: none)."""
        self.stop()
        if self.log is not None and self.mcap is None:
            self.mcap = self.log.close()
        return self.mcap

    def relative_to(self, folder: Path) -> str | None:
        """The recording's path relative to *folder* once stopped (None if nothing was recorded)."""
        result = self.stop()
        if result is None:
            return None
        try:
            return str(result.path.relative_to(folder))
        except ValueError:
            return str(result.path)


def start_recording(
    host: Any, path: Path, config: RecordingConfig | str | None = "env", journal: Journal | None = None
) -> Recording:
    """Start recording the rig of *host* (a RigHost) to *path* and the MCAP beside it (with
    *journal*'s turns, steps and scenes; also to the host's live Foxglove channels); call
    on the rig's thread.

    Returns a no-op Recording where the rig has no camera to record with or recording is off."""
    chosen = RecordingConfig.from_env() if config == "env" else config
    rig = getattr(host, "rig", host)
    if not isinstance(chosen, RecordingConfig) or not isinstance(rig, RecordingRig):
        return Recording(None)
    try:
        source = rig.recording_source(chosen)
        if source is None:
            return Recording(None)
        bus = getattr(host, "frames", None)
        live = getattr(host, "foxglove", ())
        robot = getattr(rig, "robot", None)
        world = getattr(rig, "world", None)
        run_log = open_run_log(path, world, robot, source.camera, chosen, journal, live) if robot is not None else None
        recorder = Recorder(path, source, chosen, bus if isinstance(bus, FrameBus) else None)
        recording = Recording(recorder, run_log)
        recorder.start()
        return recording
    except Exception as exc:  # no recording is better than no execution
        log.warning("not recording %s: %s", path, exc)
        return Recording(None)


def record_world(world: Any, robot: Any, path: Path, config: RecordingConfig | str | None = "env") -> Recording:
    """Record a simulated *world*'s ``front`` camera while *robot* (a MujocoRobot) moves,
    without a rig (``leracs execute``); call on the thread that steps the world."""
    chosen = RecordingConfig.from_env() if config == "env" else config
    if not isinstance(chosen, RecordingConfig):
        return Recording(None)
    source = SimFrameSource(world, robot, "front", chosen.width, chosen.height, chosen.detail)
    scene = Scene(time.time(), world.ground_truth_environment().to_thesis_dict(), _markers_json(world))
    run_log = open_run_log(path, world, robot, source.camera, chosen, MemoryJournal(scene))
    recorder = Recorder(path, source, chosen)
    recording = Recording(recorder, run_log)
    recorder.start()
    return recording


def _markers_json(world: Any) -> dict[str, Any]:
    from leracs.robot.markers import GroundTruthMarkers
    from leracs.session.marker_json import markers_to_json

    return markers_to_json(GroundTruthMarkers(world).markers())
