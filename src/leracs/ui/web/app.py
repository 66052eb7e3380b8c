"""The web app: REST under ``/api/``, a WebSocket per session, and one static page.

``create_app(service, token=...)`` wraps a :class:`~leracs.session.service.SessionService`.
The page (``static/index.html``) shows the MJPEG live view (``front`` camera where the rig
has one; routes in :mod:`~leracs.ui.web.camera`), the snapshot with marker ids, the
detection overlay once computed, the environment as a table with corrections
(:mod:`~leracs.ui.web.scene`), the chat, the plan with each step lighting up as it runs,
the execution's recording in a ``<video>``, and the thesis's buttons: start system (a new
session and its first snapshot), re-initialise robot, refresh, run detection and change
camera.

Safety: :func:`check_bind` refuses to serve on a non-loopback address without a token;
with a token every request must carry it (see :mod:`~leracs.ui.web.guard`).
Bodies over ``max_body_bytes`` get 413, malformed JSON 400, invalid fields 422, unknown
sessions 404, and actions the session or the robot cannot take now 409 (approve with no
plan to approve, execute with nothing approved, re-initialise with an object in the hand)
— each with a one-line ``error``.

The chat's turns and step events leave the server worded for people
(:mod:`leracs.session.wording`): object names as in the environment table, no internal
names, raw predicates or coordinates; the original text is in the turn's
``data["details"]``. Every request is logged (:mod:`~leracs.ui.web.access`).
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from importlib import resources
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field

from leracs.errors import LeracsError, UsageError
from leracs.registry import UnknownNameError
from leracs.session.chat import MAX_TEXT_CHARS
from leracs.session.events import Message as SessionMessage
from leracs.session.events import SessionDetail, SessionSummary, Turn
from leracs.session.live import default_live_camera
from leracs.session.machine import SessionStateError
from leracs.session.rig import RobotBusyError
from leracs.session.service import SessionService
from leracs.session.store import UnknownSessionError
from leracs.session.wording import step_for_people, turn_for_people
from leracs.ui.web.access import AccessLog
from leracs.ui.web.camera import camera_router
from leracs.ui.web.guard import TOKEN_COOKIE, Guard
from leracs.ui.web.scene import EnvironmentRow, environment_rows

#: Largest request body accepted (bytes).
MAX_BODY_BYTES = 64 * 1024
_FILE_TYPES = {".png": "image/png", ".json": "application/json", ".mp4": "video/mp4", ".gif": "image/gif"}


class ServeError(UsageError):
    """The server cannot start as asked (e.g. a public address without a token)."""


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def check_bind(host: str, token: str | None) -> None:
    """Refuse a non-loopback *host* without a token (anyone on the network could move the arm)."""
    if not is_loopback(host) and not token:
        raise ServeError(
            f"refusing to serve on {host} without a token: pass --token or set LERACS_TOKEN (or bind 127.0.0.1)"
        )
    if token is not None and len(token) < 8:
        raise ServeError("the token must be at least 8 characters long")


# ---- request and response bodies ------------------------------------------------------
class NewSession(BaseModel):
    model_config = ConfigDict(extra="forbid")

    planner: str | None = Field(default=None, max_length=64, description="planner name; default: the server's")
    title: str | None = Field(default=None, max_length=200)
    snapshot: bool = Field(default=False, description="take the first snapshot at once (the page's 'start system')")


class TextBody(BaseModel):
    model_config = ConfigDict(extra="forbid")

    text: str = Field(max_length=MAX_TEXT_CHARS, description="an instruction or feedback in plain words")


class ActionResponse(BaseModel):
    """What an action did: the turns it added (acknowledged: they are stored) and the state now."""

    session_id: str
    state: str
    allowed: list[str]
    turns: list[Turn]


class EnvironmentResponse(BaseModel):
    session_id: str
    environment: dict[str, Any] | None
    markers: dict[str, Any]
    table: list[EnvironmentRow] = Field(description="one row per object, with the corrections that fit it")


class MessageResponse(BaseModel):
    message: str


class ReinitialiseBody(BaseModel):
    model_config = ConfigDict(extra="forbid")

    session_id: str | None = Field(default=None, max_length=64, description="the session whose chat hears of it")
    release: bool = Field(default=False, description="open the hand even if it holds an object (it is put down)")


class ErrorResponse(BaseModel):
    error: str


_ERRORS: dict[int | str, dict[str, Any]] = {
    400: {"model": ErrorResponse, "description": "malformed request"},
    404: {"model": ErrorResponse, "description": "unknown session"},
    409: {"model": ErrorResponse, "description": "not allowed now (session state or robot busy)"},
    413: {"model": ErrorResponse, "description": "request body too large"},
    422: {"model": ErrorResponse, "description": "invalid field or input the session cannot take"},
}


# ---- WebSocket hub --------------------------------------------------------------------
class Hub:
    """Fans session messages out to the WebSocket clients of that session, worded for people."""

    def __init__(self, service: SessionService) -> None:
        self.service = service
        self.loop: asyncio.AbstractEventLoop | None = None
        self._queues: dict[str, set[asyncio.Queue[str]]] = {}

    def publish(self, message: SessionMessage) -> None:
        """Called from any thread."""
        loop = self.loop
        if loop is None or loop.is_closed():
            return
        names = self.service.object_names(message.session_id)
        if message.turn is not None:
            message = message.model_copy(update={"turn": turn_for_people(message.turn, names)})
        if message.step is not None:
            message = message.model_copy(update={"step": step_for_people(message.step, names)})
        text = message.model_dump_json()
        with contextlib.suppress(RuntimeError):  # the loop is shutting down
            loop.call_soon_threadsafe(self._deliver, message.session_id, text)

    def _deliver(self, session_id: str, text: str) -> None:
        for queue in list(self._queues.get(session_id, ())):
            if queue.qsize() < 1000:
                queue.put_nowait(text)

    def subscribe(self, session_id: str) -> asyncio.Queue[str]:
        queue: asyncio.Queue[str] = asyncio.Queue()
        self._queues.setdefault(session_id, set()).add(queue)
        return queue

    def unsubscribe(self, session_id: str, queue: asyncio.Queue[str]) -> None:
        self._queues.get(session_id, set()).discard(queue)


def _static_dir() -> Path:
    return Path(str(resources.files("leracs.ui.web") / "static"))


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse(status_code=status, content={"error": message})


def create_app(service: SessionService, *, token: str | None = None, max_body_bytes: int = MAX_BODY_BYTES) -> FastAPI:
    """The FastAPI app serving *service*; see the module docstring for the rules."""
    hub = Hub(service)
    service.listeners.append(hub.publish)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        hub.loop = asyncio.get_running_loop()
        yield
        hub.loop = None

    app = FastAPI(
        title="LERACS",
        version="0.1.0",
        description="Instruct a robot arm in plain language: snapshot, environment, instruction, plan, execute.",
        lifespan=lifespan,
    )
    app.state.service = service
    app.state.hub = hub

    # ---- errors ----------------------------------------------------------------------
    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        errors = exc.errors()
        if any(e.get("type") == "json_invalid" for e in errors):
            return _error(
                400, "malformed JSON body: " + str(errors[0].get("ctx", {}).get("error", errors[0].get("msg", "")))
            )
        first = errors[0] if errors else {"loc": (), "msg": "invalid request"}
        where = ".".join(str(p) for p in first.get("loc", ()) if p != "body")
        return _error(422, f"{where}: {first.get('msg')}" if where else str(first.get("msg")))

    @app.exception_handler(LeracsError)
    async def _leracs(request: Request, exc: LeracsError) -> JSONResponse:
        if isinstance(exc, UnknownSessionError):
            return _error(404, str(exc))
        if isinstance(exc, RobotBusyError | SessionStateError):
            return _error(409, str(exc))
        return _error(422, str(exc))

    # ---- page ------------------------------------------------------------------------
    static = _static_dir()
    app.mount("/static", StaticFiles(directory=static), name="static")

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon() -> Response:
        return FileResponse(static / "favicon.svg", media_type="image/svg+xml")

    @app.get("/", include_in_schema=False)
    def index(request: Request) -> Response:
        response = HTMLResponse((static / "index.html").read_text(encoding="utf-8"))
        if token and request.query_params.get("token"):
            response.set_cookie(TOKEN_COOKIE, request.query_params["token"], httponly=True, samesite="strict")
        return response

    # ---- API -------------------------------------------------------------------------
    def worded(session_id: str, turns: list[Turn]) -> list[Turn]:
        names = service.object_names(session_id)
        return [turn_for_people(t, names) for t in turns]

    def act(session_id: str, turns: list[Turn]) -> ActionResponse:
        session = service.session(session_id)
        return ActionResponse(
            session_id=session.id,
            state=session.machine.state.value,
            allowed=session.allowed(),
            turns=worded(session_id, turns),
        )

    @app.get("/api/health", response_model=MessageResponse)
    def health() -> MessageResponse:
        return MessageResponse(message="ok")

    @app.get("/api/options")
    def options() -> dict[str, Any]:
        """Registered planners, robots, interpreters, settings, the rig's cameras and the live view's."""
        return {**service.options(), "live_camera": default_live_camera(service.rig)}

    @app.get("/api/sessions", response_model=list[SessionSummary])
    def list_sessions() -> list[SessionSummary]:
        """Every stored session, the most recently updated first (to resume one)."""
        return service.summaries()

    @app.post("/api/sessions", status_code=201, response_model=ActionResponse, responses=_ERRORS)
    def create_session(body: NewSession | None = None) -> ActionResponse:
        """Start a session; with ``snapshot: true`` also take its first snapshot."""
        request = body or NewSession()
        if request.planner is not None and request.planner not in service.options()["planners"]:
            raise UnknownNameError("planner", request.planner, list(service.options()["planners"]))
        session = service.create_session(planner=request.planner, title=request.title)
        turns = service.store.turns(session.id)
        if request.snapshot:
            try:
                turns += session.snapshot()
            except LeracsError as exc:  # the session exists; say why it has no snapshot yet
                turns.append(session.note(f"No snapshot yet: {exc}"))
        return act(session.id, turns)

    @app.get("/api/sessions/{session_id}", response_model=SessionDetail, responses=_ERRORS)
    def get_session(session_id: str) -> SessionDetail:
        """Everything about a session: turns, environment, plan, images, latest run (resumes it)."""
        detail = service.session(session_id).detail()
        names = service.object_names(session_id)
        return detail.model_copy(
            update={
                "turns": [turn_for_people(t, names) for t in detail.turns],
                "steps": [step_for_people(s, names) for s in detail.steps],
            }
        )

    @app.get("/api/sessions/{session_id}/turns", response_model=list[Turn], responses=_ERRORS)
    def get_turns(session_id: str, after: int = 0) -> list[Turn]:
        """The session's turns after sequence number *after*."""
        service.session(session_id)
        return worded(session_id, service.store.turns(session_id, after_seq=max(0, after)))

    @app.post("/api/sessions/{session_id}/snapshot", response_model=ActionResponse, responses=_ERRORS)
    def snapshot(session_id: str) -> ActionResponse:
        """Look at the table and show the interpreted environment for review."""
        return act(session_id, service.session(session_id).snapshot())

    @app.get("/api/sessions/{session_id}/environment", response_model=EnvironmentResponse, responses=_ERRORS)
    def environment(session_id: str) -> EnvironmentResponse:
        """The session's current environment (thesis format) and marker map (m)."""
        from leracs.session.chat import markers_to_json

        session = service.session(session_id)
        env = None if session.environment is None else session.environment.to_thesis_dict()
        markers = markers_to_json(session.markers)
        table = [] if session.environment is None else environment_rows(session.environment, markers)
        return EnvironmentResponse(session_id=session.id, environment=env, markers=markers, table=table)

    @app.post("/api/sessions/{session_id}/say", response_model=ActionResponse, responses=_ERRORS)
    def say(session_id: str, body: TextBody) -> ActionResponse:
        """What the user typed (the page's Send): empty approves; a correction of the
        environment or feedback on the plan under review is feedback; anything else is an
        instruction (during the review of the environment it approves the environment first)."""
        return act(session_id, service.say(session_id, body.text))

    @app.post("/api/sessions/{session_id}/instruction", response_model=ActionResponse, responses=_ERRORS)
    def instruction(session_id: str, body: TextBody) -> ActionResponse:
        """Plan an instruction; during the review of the environment this approves it first."""
        return act(session_id, service.instruction(session_id, body.text))

    @app.post("/api/sessions/{session_id}/feedback", response_model=ActionResponse, responses=_ERRORS)
    def feedback(session_id: str, body: TextBody) -> ActionResponse:
        """Correct the environment or the plan under review (empty text approves)."""
        return act(session_id, service.session(session_id).feedback(body.text))

    @app.post("/api/sessions/{session_id}/approve", response_model=ActionResponse, responses=_ERRORS)
    def approve(session_id: str) -> ActionResponse:
        """Approve the environment or the plan under review (an approved plan is saved as JSON);
        409 when there is nothing to approve (no plan, a question, a plan that fails the check)."""
        return act(session_id, service.session(session_id).approve())

    @app.post("/api/sessions/{session_id}/execute", status_code=202, response_model=ActionResponse, responses=_ERRORS)
    def execute(session_id: str) -> ActionResponse:
        """Start executing the approved plan; progress comes over the WebSocket. 409 while
        the robot is executing (one robot, one execution at a time)."""
        session, turns = service.start_execution(session_id)
        return act(session.id, turns)

    @app.post("/api/sessions/{session_id}/cancel", response_model=MessageResponse, responses=_ERRORS)
    def cancel(session_id: str) -> MessageResponse:
        """Stop the running execution before its next step."""
        stopped = service.session(session_id).cancel()
        return MessageResponse(message="cancelling before the next step" if stopped else "nothing is executing")

    @app.post("/api/sessions/{session_id}/detection", response_model=ActionResponse, responses=_ERRORS)
    def detection(session_id: str) -> ActionResponse:
        """Run detection: boxes, labels and masks of the manipulable objects."""
        return act(session_id, service.session(session_id).detect())

    @app.post("/api/sessions/{session_id}/close", response_model=ActionResponse, responses=_ERRORS)
    def close(session_id: str) -> ActionResponse:
        return act(session_id, service.session(session_id).close())

    @app.get("/api/sessions/{session_id}/files/{path:path}", responses={**_ERRORS, 200: {"content": {"image/png": {}}}})
    def session_file(session_id: str, path: str) -> Response:
        """An image, plan or recording file of a session (under its folder only)."""
        service.session(session_id)
        folder = service.store.session_dir(session_id).resolve()
        target = (folder / path).resolve()
        if not target.is_relative_to(folder) or target.suffix not in _FILE_TYPES or not target.is_file():
            return _error(
                404, f"no file {path!r} in session {session_id}; files are images/*.png, <n>.json, recordings/<run>.mp4"
            )
        return FileResponse(target, media_type=_FILE_TYPES[target.suffix], headers={"Cache-Control": "no-store"})

    app.include_router(camera_router(service, _ERRORS))

    @app.post("/api/robot/reinitialise", response_model=MessageResponse, responses=_ERRORS)
    def reinitialise(body: ReinitialiseBody | None = None) -> MessageResponse:
        """Restart the robot's controller and send the arm home; the message says what it did
        (also in the session's chat). 409 while the hand holds an object, unless ``release``."""
        request = body or ReinitialiseBody()
        return MessageResponse(message=service.reinitialise_robot(request.session_id, release=request.release))

    @app.websocket("/api/sessions/{session_id}/ws")
    async def stream(websocket: WebSocket, session_id: str) -> None:
        """Turns, step events and state changes of one session as they happen."""
        try:
            session = await asyncio.to_thread(service.session, session_id)
        except LeracsError as exc:
            await websocket.close(code=1008, reason=str(exc)[:120])
            return
        await websocket.accept()
        queue = hub.subscribe(session_id)
        try:
            hello = SessionMessage(
                type="hello", session_id=session_id, state=session.machine.state.value, allowed=session.allowed()
            )
            await websocket.send_text(hello.model_dump_json())
            receiver = asyncio.create_task(_drain(websocket))
            while not receiver.done():
                getter = asyncio.create_task(queue.get())
                done, _ = await asyncio.wait({getter, receiver}, return_when=asyncio.FIRST_COMPLETED)
                if getter in done:
                    await websocket.send_text(getter.result())
                else:
                    getter.cancel()
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            hub.unsubscribe(session_id, queue)

    app.add_middleware(Guard, token=token, max_body_bytes=max_body_bytes)
    app.add_middleware(AccessLog)
    return app


async def _drain(websocket: WebSocket) -> None:
    """Read (and ignore) what the client sends until it disconnects."""
    try:
        while True:
            await websocket.receive_text()
    except (WebSocketDisconnect, RuntimeError):
        return
