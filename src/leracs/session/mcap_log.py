"""An execution as an MCAP file for Foxglove: ``<session>/recordings/<run>.mcap`` beside the MP4.

:class:`RunLog` is the one hook of an execution's recording into MCAP. While the arm moves
it takes a :class:`MotionSample` after every control tick (the simulator's tick listener,
a copy of 15 numbers; a polling thread on a real arm) and every frame the video recorder
already drew (JPEG-encoded, never rendered again), and logs them, on its own thread,
through :class:`Feed` to the file's channels (:mod:`leracs.session.foxglove_channels`) and
to any live server's. When the execution is over, :meth:`RunLog.close` adds what the
:class:`~leracs.session.mcap_journal.Journal` holds (the chat turns, the plan's steps, the
scenes perception saw) and finishes the file. The samples and the run's description go to
the journal as well, so that ``leracs export`` rebuilds the same file from the store.

The recording's clock (:class:`Timeline`) starts at the wall time of the first sample and
runs on the source's own time after it: simulated time in the simulator (which runs
faster than the wall clock), so the arm moves in Foxglove as it moved in the simulation.
``LERACS_MCAP=0`` turns the MCAP files off.
"""

from __future__ import annotations

import bisect
import collections
import contextlib
import logging
import os
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from pydantic import BaseModel, Field

from leracs.session import foxglove_channels as fc
from leracs.session.foxglove_channels import Channels
from leracs.session.live import jpeg_bytes

log = logging.getLogger(__name__)

MCAP_ENV = "LERACS_MCAP"
JPEG_QUALITY = 80
#: Seconds (recording clock) between repeats of the static transforms and calibration, so a
#: viewer that joins or seeks has them soon.
STATIC_PERIOD_S = 1.0
#: Wall seconds between writes of the samples to the journal (one transaction each).
SAVE_PERIOD_S = 2.0


def mcap_enabled() -> bool:
    """False when ``LERACS_MCAP`` is 0/off/no/false."""
    return os.environ.get(MCAP_ENV, "").strip().lower() not in ("0", "off", "no", "false")


class CameraModel(BaseModel):
    """The recorded camera: intrinsics (px; None: a nominal pinhole at the frames' size),
    OpenCV distortion, and its pose in its parent frame (``world`` fixed, ``tcp`` on the hand)."""

    name: str
    width: int = 0
    height: int = 0
    K: list[list[float]] | None = None
    D: list[float] = Field(default_factory=list)
    parent: str = fc.WORLD
    T_parent_camera: list[list[float]] = Field(default_factory=lambda: np.eye(4).tolist())


class RunInfo(BaseModel):
    """What an execution's MCAP needs besides its samples and frames (stored with the run)."""

    joint_names: list[str]
    camera: CameraModel
    #: The wrist camera on the TCP (4x4, m, OpenCV axes); None where the arm has none.
    T_tcp_wrist: list[list[float]] | None = None
    fps: float = 10.0
    #: Source time (s) of the first camera frame: the MP4's frame k was taken k/fps later.
    first_frame_s: float | None = None
    frames: int = 0
    closed_at: float | None = Field(default=None, description="Unix time, s, when the file was finished")


#: One sample: (source time s, Unix time s, joints rad..., gripper width m, TCP x y z m, TCP w x y z).
Sample = tuple[float, float, list[float]]


class MotionSource(Protocol):
    """Offers a :data:`Sample`'s time and values every control tick (or poll)."""

    def start(self, offer: Callable[[float, list[float]], None]) -> None: ...

    def stop(self) -> None: ...


class Timeline:
    """Maps source times and wall times to the recording's clock (ns since the epoch)."""

    def __init__(self) -> None:
        self._t: list[float] = []
        self._at: list[float] = []

    def add(self, t_s: float, at: float) -> int:
        if self._t and t_s < self._t[-1]:
            t_s = self._t[-1]  # a clock that went back (a world reset) keeps the recording's order
        self._t.append(t_s)
        self._at.append(at)
        return self.ns(t_s)

    @property
    def started(self) -> bool:
        return bool(self._t)

    @property
    def first_at(self) -> float:
        return self._at[0]

    def ns(self, t_s: float) -> int:
        """A source time on the recording's clock (the first sample is at its wall time)."""
        return round((self._at[0] + (t_s - self._t[0])) * 1e9)

    def ns_at(self, at: float) -> int:
        """A wall time on the recording's clock: itself before the first sample, else the last
        sample before it plus the wall time since."""
        i = bisect.bisect_right(self._at, at) - 1
        if i < 0:
            return round(at * 1e9)
        return self.ns(self._t[i]) + round((at - self._at[i]) * 1e9)


class Feed:
    """Logs samples and JPEG frames of one run to channel sets: *files* on the recording's
    clock, *live* ones at the wall time they are logged."""

    def __init__(self, info: RunInfo, files: Sequence[Channels], live: Sequence[Channels] = ()) -> None:
        self.info = info
        self.files, self.live = list(files), list(live)
        self.timeline = Timeline()
        self._static_ns: int | None = None

    def _sets(self, ns: int) -> list[tuple[Channels, int]]:
        now = time.time_ns() if self.live else 0
        return [(c, ns) for c in self.files] + [(c, now) for c in self.live]

    def sample(self, t_s: float, at: float, values: Sequence[float]) -> None:
        ns = self.timeline.add(t_s, at)
        for channels, when in self._sets(ns):
            channels.motion(when, self.info.joint_names, values)
        if self._static_ns is None or ns - self._static_ns >= STATIC_PERIOD_S * 1e9:
            self.statics(ns)

    def frame(self, t_s: float, jpeg: bytes, width: int, height: int) -> None:
        if not self.timeline.started:
            return
        ns = self.timeline.ns(t_s)
        camera = self.info.camera
        K = camera.K if camera.K is not None else nominal_K(width, height)
        for channels, when in self._sets(ns):
            channels.calibration(when, width, height, K, camera.D)
            channels.image(when, jpeg)

    def statics(self, ns: int) -> None:
        """world -> base, tcp -> wrist camera and the recorded camera in its parent."""
        self._static_ns = ns
        info = self.info
        for channels, when in self._sets(ns):
            tfs = [fc.transform(fc.WORLD, fc.BASE, when, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))]
            if info.T_tcp_wrist is not None:
                tfs.append(fc.matrix_transform(fc.TCP, fc.WRIST, when, info.T_tcp_wrist))
            frame = fc.camera_frame(info.camera.name)
            if frame != fc.WRIST or info.T_tcp_wrist is None:
                tfs.append(fc.matrix_transform(info.camera.parent, frame, when, info.camera.T_parent_camera))
            channels.transforms(when, tfs)


def nominal_K(width: int, height: int) -> list[list[float]]:
    from leracs.perception.opencv_camera import nominal_intrinsics

    return np.asarray(nominal_intrinsics(width, height), float).tolist()


# ---- sources ---------------------------------------------------------------------------
class SimMotion:
    """The simulated FR3 after every control tick (MuJoCo's own kinematics of that step)."""

    def __init__(self, world: Any, robot: Any) -> None:
        import mujoco

        from leracs.robot.ik import ARM_JOINTS

        self.world, self.robot = world, robot
        model = world.model
        self._qadr = np.array([model.joint(name).qposadr[0] for name in ARM_JOINTS])
        self._site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp")
        self._mat2quat = mujoco.mju_mat2Quat
        self._quat = np.zeros(4)
        self._offer: Callable[[float, list[float]], None] | None = None

    def start(self, offer: Callable[[float, list[float]], None]) -> None:
        self._offer = offer
        self.robot.tick_listeners.append(self._tick)
        self._tick()

    def _tick(self) -> None:
        offer = self._offer
        if offer is None:
            return
        data = self.world.data
        self._mat2quat(self._quat, data.site_xmat[self._site])
        values = [*data.qpos[self._qadr].tolist(), self.robot.gripper.width_m]
        offer(float(data.time), values + data.site_xpos[self._site].tolist() + self._quat.tolist())

    def stop(self) -> None:
        self._offer = None
        with contextlib.suppress(ValueError):
            self.robot.tick_listeners.remove(self._tick)


class PollingMotion:
    """A real arm's joint state read by a thread *hz* times a second (gripper width 5x less often)."""

    def __init__(self, robot: Any, hz: float = 50.0) -> None:
        self.robot, self.period_s = robot, 1.0 / hz
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self, offer: Callable[[float, list[float]], None]) -> None:
        def poll() -> None:
            width, k = 0.0, 0
            while not self._stop.is_set():
                at = time.monotonic()
                try:
                    if k % 5 == 0:
                        width = float(self.robot.gripper_state().width_m)
                    pose = self.robot.tcp_pose()
                    q = [float(v) for v in self.robot.joint_positions()]
                    offer(at, [*q, width, *map(float, pose.position_m), *map(float, pose.quat_wxyz)])
                except Exception as exc:  # a missed sample must not stop the arm
                    log.debug("mcap: no joint sample: %s", exc)
                k += 1
                self._stop.wait(max(0.0, self.period_s - (time.monotonic() - at)))

        self._thread = threading.Thread(target=poll, name="leracs-mcap-poll", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)


def motion_source(world: Any, robot: Any) -> MotionSource:
    """The simulator's tick listener where there is a world, else a polling thread."""
    if world is not None and hasattr(robot, "tick_listeners"):
        return SimMotion(world, robot)
    return PollingMotion(robot)


def describe_run(world: Any, robot: Any, camera: str, width: int, height: int, fps: float) -> RunInfo:
    """The run's joints, wrist camera mount and recorded camera; call on the rig's thread."""
    from leracs.robot.ik import ARM_JOINTS

    names = [*ARM_JOINTS, fc.GRIPPER_JOINT]
    T_tcp_wrist: np.ndarray | None = None
    with contextlib.suppress(Exception):  # an arm without a wrist camera
        pose = robot.tcp_pose()
        T_base_tcp = np.eye(4)
        T_base_tcp[:3, :3] = _rotation(pose.quat_wxyz)
        T_base_tcp[:3, 3] = pose.position_m
        T_tcp_wrist = np.linalg.inv(T_base_tcp) @ np.asarray(robot.T_base_camera(), float)
    wrist = None if T_tcp_wrist is None else T_tcp_wrist.tolist()
    if world is not None and camera in getattr(world, "camera_names", ()):
        K = world.camera_intrinsics(camera, width, height).tolist()
        if camera == "wrist" and wrist is not None:
            model = CameraModel(name=camera, width=width, height=height, K=K, parent=fc.TCP, T_parent_camera=wrist)
        else:
            model = CameraModel(
                name=camera, width=width, height=height, K=K, T_parent_camera=world.T_world_camera(camera).tolist()
            )
    else:  # a real arm records its wrist camera
        model = CameraModel(name=camera, parent=fc.TCP, T_parent_camera=wrist or np.eye(4).tolist())
    return RunInfo(joint_names=names, camera=model, T_tcp_wrist=wrist, fps=fps)


def _rotation(quat_wxyz: Sequence[float]) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    w, x, y, z = (float(v) for v in quat_wxyz)
    return np.asarray(Rotation.from_quat([x, y, z, w]).as_matrix())


# ---- the run's log ---------------------------------------------------------------------
class RunLog:
    """One execution's MCAP file (and live channels); see the module docstring.

    *journal* is a :class:`~leracs.session.mcap_journal.Journal`; *live* are channel sets
    of live servers that see the same samples and frames."""

    def __init__(
        self, path: Path, motion: MotionSource, info: RunInfo, journal: Any, live: Sequence[Channels] = ()
    ) -> None:
        import foxglove

        if path.exists():
            raise FileExistsError(f"{path} exists already")
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path, self.motion, self.info, self.journal = path, motion, info, journal
        self._part = path.with_name(path.name + ".part")
        self._part.unlink(missing_ok=True)
        self._context = foxglove.Context()
        self._writer = foxglove.open_mcap(self._part, context=self._context)
        self.channels = Channels(self._context, info.camera.name)
        self.feed = Feed(info, [self.channels], live)
        self._samples: collections.deque[Sample] = collections.deque()
        self._frames: collections.deque[tuple[float, np.ndarray]] = collections.deque()
        self._unsaved: list[Sample] = []
        self._saved_at = time.monotonic()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._work, name="leracs-mcap", daemon=True)
        self._stopped = self._closed = self._failed = False

    def start(self) -> RunLog:
        self.journal.begin()
        self._thread.start()
        self.motion.start(self.offer_sample)
        return self

    def offer_sample(self, t_s: float, values: list[float]) -> None:
        """Take a sample (on the rig's thread; a deque append, nothing more)."""
        self._samples.append((t_s, time.time(), values))

    def offer_frame(self, image: np.ndarray, t_s: float) -> None:
        """Take a frame the recorder drew (on its thread)."""
        self._frames.append((t_s, image))

    def step(self, event: Any) -> None:
        self.journal.step(event)

    def _work(self) -> None:
        while not self._stop.wait(0.05):
            self._drain()
        self._drain()

    def _drain(self) -> None:
        if self._failed:
            self._samples.clear()
            self._frames.clear()
            return
        try:
            while self._samples:
                sample = self._samples.popleft()
                self.feed.sample(*sample)
                self._unsaved.append(sample)
            while self._frames:
                t_s, image = self._frames.popleft()
                if self.info.first_frame_s is None:
                    self.info.first_frame_s = t_s
                self.info.frames += 1
                height, width = image.shape[:2]
                self.feed.frame(t_s, jpeg_bytes(image, JPEG_QUALITY), width, height)
            if self._unsaved and time.monotonic() - self._saved_at >= SAVE_PERIOD_S:
                self._save()
        except Exception as exc:  # the MCAP must never stop an execution
            log.warning("mcap %s stopped taking samples and frames: %s", self.path, exc)
            self._failed = True

    def _save(self) -> None:
        rows, self._unsaved = self._unsaved, []
        self._saved_at = time.monotonic()
        self.journal.save_samples(rows)

    def stop(self) -> None:
        """Stop taking samples and log what is queued (on the rig's thread, after the motion)."""
        if self._stopped:
            return
        self._stopped = True
        self.motion.stop()
        self._stop.set()
        self._thread.join()
        if self._unsaved:
            self._save()

    def close(self) -> Path | None:
        """Add the journal (turns, steps, scenes), finish the file; its path, None if it failed."""
        if self._closed:
            return self.path if self.path.exists() else None
        self.stop()
        self._closed = True
        try:
            self.info.closed_at = time.time()
            from leracs.session.mcap_journal import write_history

            write_history(self.channels, self.feed.timeline, self.journal.history(self.feed.timeline, self.info))
            self.channels.close()
            self._writer.close()
            self._part.replace(self.path)
            self.journal.save_info(self.info)
            return self.path
        except Exception as exc:
            log.warning("mcap %s could not be finished: %s", self.path, exc)
            with contextlib.suppress(Exception):
                self._writer.close()
            return None


def open_run_log(
    video: Path, world: Any, robot: Any, camera: str, config: Any, journal: Any = None, live: Sequence[Channels] = ()
) -> RunLog | None:
    """The MCAP beside the recording *video* (``<run>.mcap``) of *robot* (in the simulated
    *world*, or None) and *camera*, recorded at *config*'s size and rate; started. None when
    MCAP is off or the file cannot be made. Call on the rig's thread before the recorder starts."""
    if not mcap_enabled():
        return None
    try:
        from leracs.session.mcap_journal import MemoryJournal

        info = describe_run(world, robot, camera, config.width, config.height, config.fps)
        motion = motion_source(world, robot)
        return RunLog(video.with_suffix(".mcap"), motion, info, journal or MemoryJournal(), live).start()
    except Exception as exc:  # no MCAP is better than no execution
        log.warning("no MCAP beside %s: %s", video, exc)
        return None
