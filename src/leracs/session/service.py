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
from leracs.session.chat import ChatSession, Listener, RevisingInterpreter
from leracs.session.components import CheckReport, Components, Interpreter, Planner
from leracs.session.corrections import reads_as_correction
from leracs.session.events import CheckSummary, Message, SessionSummary, StepEventModel, Turn
from leracs.session.interpret import INTERPRETERS
from leracs.session.machine import State
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import RIGS, AnyRigConfig, Rig, RigHost, RobotBusyError, SimRigConfig
from leracs.session.store import Store, check_session_id
from leracs.session.wording import names_of

log = logging.getLogger(__name__)

DEFAULT_PLANNER = "symbolic"
DEFAULT_ROBOT = "mujoco"
DEFAULT_INTERPRETER = "perception"

#: What the chat says when an instruction arrives while the environment is under review.
APPROVED_BY_INSTRUCTION = "You gave an instruction, so I take the environment as approved as shown and plan it."


class HandNotEmptyError(RobotBusyError):
    """Re-initialising would open the gripper on the object it holds."""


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

    def object_names(self, session_id: str) -> dict[str, str]:
        """Marker id -> the words for that object in the live session's environment ({} if none)."""
        session = self._sessions.get(session_id)
        return names_of(None if session is None else session.environment)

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

    # ---- what the user types ---------------------------------------------------------
    def say(self, session_id: str, text: str) -> list[Turn]:
        """The chat's Send: empty text approves (on the plan under review, as the dialogue
        reads an empty line); during the review of the environment a
        correction is feedback and anything else an instruction (which approves the
        environment first); during the review of a plan text is feedback while rounds are
        left; otherwise it is an instruction."""
        session = self.session(session_id)
        words = text.strip() if isinstance(text, str) else text
        if not words and session.machine.state is State.PLAN_REVIEW:
            # as Enter in the terminal: the dialogue approves a plan that can run, and on an
            # open question says how to go on (never the same line twice running)
            return session.feedback("")
        if not words:
            return session.approve()
        state = session.machine.state
        if state is State.ENVIRONMENT_REVIEW:
            revising = isinstance(session.components.interpreter, RevisingInterpreter)
            if revising or reads_as_correction(words):
                return session.feedback(words)
            return self.instruction(session_id, words)
        if state is State.PLAN_REVIEW and "feedback" in session.allowed():
            return session.feedback(words)
        return self.instruction(session_id, words)

    def instruction(self, session_id: str, text: str) -> list[Turn]:
        """Plan *text*; during the review of the environment that approves it first (one line says so)."""
        session = self.session(session_id)
        turns: list[Turn] = []
        if session.machine.state is State.ENVIRONMENT_REVIEW:
            session._text(text, "the instruction")  # refuse bad text before approving anything
            turns += session.approve(because=APPROVED_BY_INSTRUCTION)
        return turns + session.instruction(text)

    # ---- the rig's buttons -----------------------------------------------------------
    def set_camera(self, name: str) -> str:
        """Switch the snapshot camera (the thesis's "change camera index")."""
        self.host.ensure_idle()
        self.host.call(lambda: self.rig.set_camera(name))
        return self.rig.camera

    def reinitialise_robot(self, session_id: str | None = None, *, release: bool = False) -> str:
        """Restart the arm's controller and send it home; the sentence for the chat (also a
        note in *session_id*'s chat). While the hand holds something, this raises
        HandNotEmptyError unless *release* says to open the hand where the arm is; the
        sentence then says where the object was put down."""
        self.host.ensure_idle()
        session = self.session(session_id) if session_id else None
        robot = self.rig.robot
        held = bool(self.host.call(lambda: robot.gripper_state().is_grasped))
        what = _held_words(session)
        if held and not release:
            raise HandNotEmptyError(
                f"the hand is holding {what}: re-initialising opens the gripper and drops it where the arm is; "
                "put it down with an instruction first, or re-initialise again to drop it"
            )
        where_m = self.host.call(lambda: robot.tcp_pose().position_m) if held else None
        self.host.call(self.rig.reinitialise)
        text = "Robot re-initialised: the controller restarted and the arm is back at home."
        if where_m is not None:
            near = _nearest_words(session, where_m)
            text += (
                f" The gripper opened {near}, so {what} was put down there; press Snapshot to see where it is now."
            )
            log.info("re-initialised holding %s; opened at %s m", what, np.round(where_m, 3).tolist())
        if session is not None:
            session.note(text)
        return text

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


def _held_words(session: ChatSession | None) -> str:
    """The object the session believes is in the hand, in words."""
    environment = None if session is None else session.environment
    if environment is not None:
        names = names_of(environment)
        for entity in environment.objects:
            state = environment.state_of(entity)
            if state is not None and state.kind.value == "inside_hand":
                return names.get(entity.marker_id or "", "the " + entity.name.replace("_", " "))
    return "an object"


def _nearest_words(session: ChatSession | None, where_m: np.ndarray) -> str:
    """Where *where_m* is, by the nearest object of the session's markers ("above the blue case")."""
    if session is None or not session.markers:
        return "where the arm was"
    names = names_of(session.environment)
    key, info = min(
        session.markers.items(), key=lambda kv: float(np.linalg.norm(np.asarray(kv[1].position_m)[:2] - where_m[:2]))
    )
    distance_m = float(np.linalg.norm(np.asarray(info.position_m)[:2] - where_m[:2]))
    name = names.get(key, f"marker {key}")
    return f"above {name}" if distance_m < 0.06 else f"about {distance_m * 100:.0f} cm from {name}"


def new_session_id() -> str:
    """``YYYYmmdd-HHMMSS-xxxxxx`` (sortable, unique enough for one machine)."""
    return f"{time.strftime('%Y%m%d-%H%M%S')}-{secrets.token_hex(3)}"


def png_bytes(image: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buffer, format="PNG", compress_level=1)
    return buffer.getvalue()
