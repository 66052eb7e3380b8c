"""Composition: a session service built from registered names.

:class:`SessionService` owns the store, the one rig (``--robot``, default ``mujoco`` on
the simulated ``complex`` setting with its ``wrist`` camera), the interpreter (default
``perception``, offline) and the planners (default ``symbolic``, offline). It creates,
lists and resumes :class:`~leracs.session.chat.ChatSession` objects; a session that was
written by an earlier process is restored from the store the first time it is asked for.
"""

from __future__ import annotations

import contextlib
import io
import logging
import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from leracs.errors import LeracsError, UsageError
from leracs.planning.check import check_plan
from leracs.planning.plan import TaskPlan
from leracs.planning.registry import PLANNERS, PlannerOptions, make_planner, planner_names
from leracs.registry import UnknownNameError
from leracs.robot.markers import MarkerMap
from leracs.robot.primitives import REGISTRY
from leracs.scene.environment import Environment
from leracs.scene.settings import setting_names
from leracs.session.chat import ChatSession, Listener
from leracs.session.components import CheckReport, Components, Interpreter, Planner
from leracs.session.events import CheckSummary, Message, SessionSummary, StepEventModel
from leracs.session.interpret import INTERPRETERS
from leracs.session.machine import State
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import RIGS, AnyRigConfig, Rig, RigHost, SimRigConfig
from leracs.session.store import Store, check_session_id

log = logging.getLogger(__name__)

DEFAULT_PLANNER = "symbolic"
DEFAULT_ROBOT = "mujoco"
DEFAULT_INTERPRETER = "perception"


@dataclass(frozen=True)
class ServiceConfig:
    """What a service is built from: where it stores sessions, the rig's own config (its
    type names the robot: :class:`SimRigConfig` is ``mujoco``, :class:`FrankyRigConfig`
    ``franky``) and the registered planner and interpreter names."""

    root: Path = Path("out")
    rig: AnyRigConfig = field(default_factory=SimRigConfig)
    planner: str = DEFAULT_PLANNER
    interpreter: str = DEFAULT_INTERPRETER
    threaded: bool = True
    planner_options: PlannerOptions = field(default_factory=PlannerOptions)
    recovery: RecoveryPolicy = field(default_factory=RecoveryPolicy)
    #: The object catalogue of the ``perception`` interpreter (file or packaged name; None: the thesis's).
    objects: str | None = None

    @property
    def robot(self) -> str:
        """The registered rig name that takes :attr:`rig`."""
        return RIGS.name_of(self.rig)

    def rig_config(self) -> AnyRigConfig:
        """:attr:`rig`, with the simulator's markers when the interpreter reads the ground truth."""
        if isinstance(self.rig, SimRigConfig) and self.interpreter == "ground_truth":
            return replace(self.rig, markers="ground_truth")
        return self.rig

    def validate(self) -> ServiceConfig:
        """Every name registered (UnknownNameError lists the allowed ones)."""
        if isinstance(self.rig, SimRigConfig) and self.rig.setting not in setting_names():
            raise UnknownNameError("setting", self.rig.setting, setting_names())
        INTERPRETERS.check(self.interpreter)
        if self.objects is not None and self.interpreter != "perception":
            raise UsageError(f"--objects is read by the perception interpreter only, not by {self.interpreter!r}")
        PLANNERS.check(self.planner)
        return self


class RegistryChecker:
    """The planning checker (:func:`leracs.planning.check.check_plan`) on the primitive registry."""

    def check(self, plan: TaskPlan, environment: Environment, markers: MarkerMap | None) -> CheckReport:
        result = check_plan(plan, environment, REGISTRY, markers=None if markers is None else list(markers))
        summary = CheckSummary(
            ok=result.ok,
            issues=[str(issue) for issue in result.issues],
            differences=list(result.differences),
            predicted=result.predicted_after.to_thesis_dict(),
        )
        return CheckReport(summary, result.predicted_after)


@dataclass
class _Live:
    """The latest camera image shown in the live view (PNG bytes) and when it was taken."""

    png: bytes = b""
    at: float = 0.0
    lock: threading.Lock = field(default_factory=threading.Lock)


class SessionService:
    """Sessions on one rig, persisted under ``config.root``.

    *rig* and *planner_factory* replace the registered ones (tests use fakes)."""

    def __init__(
        self,
        config: ServiceConfig,
        *,
        rig: Rig | None = None,
        planner_factory: Callable[[str], Planner] | None = None,
        interpreter: Interpreter | None = None,
    ) -> None:
        self.config = config
        self.store = Store(config.root)
        self._own_planners = planner_factory is None
        self._planner_factory = planner_factory or (lambda name: make_planner(name, config.planner_options))
        if planner_factory is None:
            config.validate()
        self.host = RigHost(
            rig if rig is not None else RIGS.create(config.rig_config()), threaded=config.threaded
        )
        if interpreter is None:
            options = {"objects": config.objects} if config.objects is not None else {}
            interpreter = INTERPRETERS.create(config.interpreter, INTERPRETERS.config(config.interpreter, **options))
        self.interpreter = interpreter
        self.checker = RegistryChecker()
        log.info(
            "service in %s: %s; planner %s, interpreter %s",
            config.root,
            self.host.rig.describe(),
            config.planner,
            self.interpreter.name,
        )
        self._planners: dict[str, Planner] = {}
        self._sessions: dict[str, ChatSession] = {}
        self._lock = threading.RLock()
        self.listeners: list[Listener] = []
        self._live = _Live()
        self._recover()

    def _recover(self) -> None:
        """Resume at once the sessions an earlier process left executing (they need a snapshot)."""
        for row in self.store.sessions():
            if row.state == State.EXECUTING.value:
                self.session(row.id)

    @property
    def rig(self) -> Rig:
        return self.host.rig

    # ---- composition -----------------------------------------------------------------
    def planner(self, name: str) -> Planner:
        with self._lock:
            if name not in self._planners:
                self._planners[name] = self._planner_factory(name)
            return self._planners[name]

    def _components(self, planner: str) -> Components:
        return Components(
            self.host, self.interpreter, self.planner(planner), self.checker, planner, self.config.recovery
        )

    def _attach(self, session: ChatSession) -> ChatSession:
        session.listeners.append(self._broadcast)
        self._sessions[session.id] = session
        return session

    def _broadcast(self, message: Message) -> None:
        for listener in list(self.listeners):
            listener(message)

    # ---- sessions --------------------------------------------------------------------
    def create_session(
        self, *, planner: str | None = None, title: str | None = None, session_id: str | None = None
    ) -> ChatSession:
        """A new session (state ``new``: take a snapshot next)."""
        name = planner or self.config.planner
        components = self._components(name)
        sid = check_session_id(session_id) if session_id else new_session_id()
        settings = {
            "planner": name,
            "robot": self.config.robot,
            **self.config.rig.summary(),
            "camera": self.rig.camera,
            "interpreter": self.config.interpreter,
        }
        with self._lock:
            self.store.create_session(
                sid, title or f"session {time.strftime('%Y-%m-%d %H:%M:%S')}", settings, State.NEW.value
            )
            session = self._attach(ChatSession(sid, self.store, components))
        session.note(f"Session started on the {self.rig.describe()}; planner {name}.")
        return session

    def session(self, session_id: str) -> ChatSession:
        """A live session; one written by an earlier process is resumed from the store."""
        check_session_id(session_id)
        with self._lock:
            live = self._sessions.get(session_id)
            if live is not None:
                return live
            record = self.store.load(session_id)
            planner = str(record.row.config.get("planner", self.config.planner))
            session = self._attach(ChatSession.restore(record, self.store, self._components(planner)))
        return session

    def summaries(self) -> list[SessionSummary]:
        return [row.summary() for row in self.store.sessions()]

    def start_execution(
        self, session_id: str, on_step: Callable[[StepEventModel], None] | None = None
    ) -> tuple[ChatSession, list[Any]]:
        """Begin executing the session's approved plan on the rig's thread; returns at once.

        Raises RobotBusyError while another execution runs."""
        session = self.session(session_id)
        turns = session.start_execution()

        def step(event: StepEventModel) -> None:
            if event.status != "running":
                self._grab_live()
            if on_step is not None:
                on_step(event)

        def work() -> None:
            try:
                session.run_execution(step)
            except LeracsError as exc:  # run_execution reports its own failures; this is a last resort
                session.note(f"Execution ended with an error: {exc}")
            self._grab_live()

        self.host.submit(work)
        return session, turns

    # ---- the rig's buttons -----------------------------------------------------------
    def set_camera(self, name: str) -> str:
        """Switch the snapshot camera (the thesis's "change camera index")."""
        self.host.ensure_idle()
        self.host.call(lambda: self.rig.set_camera(name))
        return self.rig.camera

    def reinitialise_robot(self) -> str:
        """Restart the arm's controller and send it home."""
        self.host.ensure_idle()
        self.host.call(self.rig.reinitialise)
        return f"robot re-initialised: {self.rig.describe()}"

    def live_png(self, max_age_s: float = 0.5, wait_s: float = 2.0) -> bytes:
        """The present camera image as PNG; during an execution the latest one taken
        (after each step), never waiting more than *wait_s* for the rig."""
        if not self.host.busy and time.time() - self._live.at > max_age_s:
            grabbed = self.host.submit(self._grab_live)
            with contextlib.suppress(TimeoutError):
                grabbed.result(timeout=wait_s)
        with self._live.lock:
            return self._live.png

    def _grab_live(self) -> None:
        """Render the live view; call on the rig's thread only."""
        data = png_bytes(self.rig.live_frame())
        with self._live.lock:
            self._live.png, self._live.at = data, time.time()

    def options(self) -> dict[str, Any]:
        return {
            "planners": planner_names() if self._own_planners else [self.config.planner],
            "robots": RIGS.names(),
            "interpreters": INTERPRETERS.names(),
            "settings": setting_names(),
            "cameras": list(self.rig.cameras),
            "camera": self.rig.camera,
            "config": {
                k: str(v)
                for k, v in (asdict(self.config) | asdict(self.config.rig)).items()
                if k not in ("rig", "planner_options")
            },
            "rig": self.rig.describe(),
            "executing": self.host.executing_session,
        }

    def close(self) -> None:
        self.host.close()
        self.store.close()


def new_session_id() -> str:
    """``YYYYmmdd-HHMMSS-xxxxxx`` (sortable, unique enough for one machine)."""
    return f"{time.strftime('%Y%m%d-%H%M%S')}-{secrets.token_hex(3)}"


def png_bytes(image: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buffer, format="PNG", compress_level=1)
    return buffer.getvalue()
