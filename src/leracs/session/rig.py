"""The rig: the one robot and its cameras that every session of a process talks to.

A :class:`Rig` is the hardware side (simulated or real): an arm behind the Robot
protocol, cameras that give perception Frames, and where the markers are. Rigs are
chosen by name from :data:`RIGS` (the generic registry), each with its own config
(:class:`SimRigConfig`, :class:`FrankyRigConfig`). :class:`RigHost` owns one rig for a process: it runs
every rig operation on one worker thread (renderers and arm drivers are not
thread-safe) and holds the execution lock, so a second execution while one runs is
refused at once with :class:`RobotBusyError`.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

import numpy as np

from leracs.errors import LeracsError
from leracs.perception.camera import Frame
from leracs.registry import Registry
from leracs.robot.base import Robot
from leracs.robot.markers import MarkerMap, MarkerSource
from leracs.scene.environment import Environment
from leracs.session.live import FrameBus

if TYPE_CHECKING:
    from leracs.sim.world import World

T = TypeVar("T")


class RobotBusyError(LeracsError):
    """The robot is executing a plan; the request must wait until it ends."""


class Rig(Protocol):
    """An arm with cameras (simulated or real)."""

    name: str

    @property
    def robot(self) -> Robot:
        """The arm, behind the Robot protocol."""
        ...

    @property
    def cameras(self) -> tuple[str, ...]:
        """Names of the cameras this rig can switch to (``wrist``, ``top``, ... or ``0``, ``1``)."""
        ...

    @property
    def camera(self) -> str:
        """The camera snapshots are taken with."""
        ...

    def set_camera(self, name: str) -> None:
        """Switch the snapshot camera; an unknown name raises UsageError naming the allowed."""
        ...

    def frame(self) -> Frame:
        """Look at the table with the present camera (moving the arm to its camera pose
        first where the camera is on the wrist)."""
        ...

    def survey(self) -> list[Frame]:
        """Frames from the further camera poses that, with :meth:`frame`, cover the whole
        workspace (the wrist camera moved to either side of the low camera state); ``[]``
        where the snapshot camera is fixed and sees it all from where it is."""
        ...

    def marker_source(self) -> MarkerSource:
        """Where all_update() reads the markers from during an execution."""
        ...

    @property
    def world(self) -> World | None:
        """The simulated world where the rig is a simulator (to judge it directly), else None."""
        ...

    def ground_truth(self) -> Environment | None:
        """The true environment where the rig knows it (a simulator), else None."""
        ...

    def ground_truth_markers(self) -> MarkerMap | None:
        """The true marker map where the rig knows it (a simulator), else None."""
        ...

    def live_frame(self) -> np.ndarray:
        """The present camera image (H, W, 3) uint8, taken without moving the arm."""
        ...

    def reinitialise(self) -> None:
        """Restart the arm's controller and send it home (the thesis's "re-initialise robot")."""
        ...

    def describe(self) -> str:
        """One line: what this rig is."""
        ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class SimRigConfig:
    """The simulated rig (``--robot mujoco``): the thesis setting and layout seed, the
    snapshot camera (wrist, top, front) and image size (px), where all_update() reads the
    markers (``perception`` or ``ground_truth``)."""

    setting: str = "complex"
    seed: int = 0
    camera: str = "wrist"
    width: int = 640
    height: int = 480
    realtime: bool = False
    markers: str = "perception"

    def summary(self) -> dict[str, object]:
        """What a stored session records about the rig."""
        return {"setting": self.setting, "seed": self.seed}


@dataclass(frozen=True)
class FrankyRigConfig:
    """A real Franka arm (``--robot franky``): its FCI address, the wrist camera's OpenCV
    index and image size (px), the camera mount file from ``leracs calibrate``."""

    address: str | None = None
    camera: str = "0"
    width: int = 640
    height: int = 480
    realtime: bool = False
    camera_mount: str | None = None

    def summary(self) -> dict[str, object]:
        return {"address": self.address}


#: The name older callers use for the simulated rig's config.
RigConfig = SimRigConfig
AnyRigConfig = SimRigConfig | FrankyRigConfig

#: The registered rigs; ``mujoco`` (the simulated FR3 on a thesis setting) is the default,
#: ``franky`` a real Franka arm with an OpenCV wrist camera.
RIGS: Registry[Rig] = Registry("robot")
RIGS.register("mujoco", "leracs.session.sim_rig:SimRig.create", config=SimRigConfig)
RIGS.register("franky", "leracs.session.franky_rig:FrankyRig", config=FrankyRigConfig)


class RigHost:
    """Owns one rig: serialises its operations on a worker thread and locks execution.

    With ``threaded=False`` (the terminal chat) operations run on the caller's thread.
    """

    def __init__(self, rig: Rig, *, threaded: bool = True) -> None:
        self.rig = rig
        self._worker: int | None = None
        self._pool = (
            ThreadPoolExecutor(max_workers=1, thread_name_prefix="leracs-rig", initializer=self._mark_worker)
            if threaded
            else None
        )
        self._executing = threading.Lock()
        self.executing_session: str | None = None
        #: The latest image per camera, for the live view (the recorder publishes here too).
        self.frames = FrameBus()
        #: Live Foxglove channel sets (leracs.session.foxglove_live) an execution's MCAP log feeds too.
        self.foxglove: list[Any] = []

    def _mark_worker(self) -> None:
        self._worker = threading.get_ident()

    def call(self, fn: Callable[[], T]) -> T:
        """Run *fn* on the rig's thread and return its result (its exceptions propagate)."""
        if self._pool is None or threading.get_ident() == self._worker:
            return fn()
        return self._pool.submit(fn).result()

    def submit(self, fn: Callable[[], T]) -> Future[T]:
        """Queue *fn* on the rig's thread without waiting (runs it now when unthreaded)."""
        if self._pool is not None:
            return self._pool.submit(fn)
        future: Future[T] = Future()
        try:
            future.set_result(fn())
        except Exception as exc:
            future.set_exception(exc)
        return future

    def ensure_idle(self) -> None:
        """Raise RobotBusyError while a plan is executing."""
        if self._executing.locked():
            raise RobotBusyError(self._busy_message())

    def _busy_message(self) -> str:
        who = f" for session {self.executing_session}" if self.executing_session else ""
        return f"the robot is executing a plan{who}; wait until it has finished (one robot, one execution at a time)"

    def begin_execution(self, session_id: str) -> None:
        """Take the execution lock without waiting; RobotBusyError if it is taken."""
        if not self._executing.acquire(blocking=False):
            raise RobotBusyError(self._busy_message())
        self.executing_session = session_id

    def end_execution(self) -> None:
        self.executing_session = None
        if self._executing.locked():
            self._executing.release()

    @property
    def busy(self) -> bool:
        return self._executing.locked()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.submit(self.rig.close).result()
            self._pool.shutdown(wait=True)
        else:
            self.rig.close()
