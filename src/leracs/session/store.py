"""SQLite persistence of chat sessions: nothing shown to the user is lost.

Every session, turn, image reference, environment, plan, check result and execution
event is committed as it happens (WAL journal, ``synchronous=FULL``), so a process killed
at any moment loses nothing it had already shown. Each approved plan is also written as
the thesis's JSON file ``<root>/<session>/<n>.json`` (n = 0, 1, ... per session). Files of
a session (images, plans) live under ``<root>/<session>/``; the database is
``<root>/sessions.db``.
"""

from __future__ import annotations

import json
import os
import re
import sqlite3
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel

from leracs.errors import LeracsError, UsageError
from leracs.session.events import (
    CheckSummary,
    ImageRef,
    Role,
    SessionSummary,
    StepEventModel,
    Turn,
    TurnKind,
)

DB_NAME = "sessions.db"
SCHEMA_VERSION = 1
_SESSION_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS sessions (
    id TEXT PRIMARY KEY,
    title TEXT NOT NULL,
    created_at REAL NOT NULL,
    updated_at REAL NOT NULL,
    config TEXT NOT NULL,
    state TEXT NOT NULL,
    environment_rounds INTEGER NOT NULL DEFAULT 0,
    plan_rounds INTEGER NOT NULL DEFAULT 0,
    environment_id INTEGER,
    plan_id INTEGER,
    snapshots INTEGER NOT NULL DEFAULT 0,
    runs INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE IF NOT EXISTS turns (
    session_id TEXT NOT NULL REFERENCES sessions(id),
    seq INTEGER NOT NULL,
    at REAL NOT NULL,
    role TEXT NOT NULL,
    kind TEXT NOT NULL,
    text TEXT NOT NULL,
    data TEXT NOT NULL,
    PRIMARY KEY (session_id, seq)
);
CREATE TABLE IF NOT EXISTS images (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id TEXT NOT NULL REFERENCES sessions(id),
    at REAL NOT NULL,
    snapshot INTEGER NOT NULL,
    kind TEXT NOT NULL,
    path TEXT NOT NULL,
    camera TEXT NOT NULL,
    width INTEGER NOT NULL,
    height INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS environments (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id TEXT NOT NULL REFERENCES sessions(id),
    at REAL NOT NULL,
    role TEXT NOT NULL,
    body TEXT NOT NULL,
    markers TEXT
);
CREATE TABLE IF NOT EXISTS plans (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id TEXT NOT NULL REFERENCES sessions(id),
    at REAL NOT NULL,
    instruction TEXT NOT NULL,
    body TEXT NOT NULL,
    approved_no INTEGER,
    approved_at REAL,
    path TEXT,
    intent TEXT
);
CREATE TABLE IF NOT EXISTS checks (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id TEXT NOT NULL REFERENCES sessions(id),
    plan_id INTEGER NOT NULL REFERENCES plans(id),
    at REAL NOT NULL,
    ok INTEGER NOT NULL,
    body TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id TEXT NOT NULL REFERENCES sessions(id),
    run INTEGER NOT NULL,
    plan_id INTEGER,
    idx INTEGER NOT NULL,
    total INTEGER NOT NULL,
    call TEXT NOT NULL,
    status TEXT NOT NULL,
    duration_s REAL NOT NULL,
    reason TEXT NOT NULL,
    message TEXT NOT NULL,
    at REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS events_by_run ON events(session_id, run);
CREATE INDEX IF NOT EXISTS images_by_session ON images(session_id, snapshot);
"""


class StoreError(LeracsError):
    """The session database cannot be opened or does not hold what was asked for."""


class UnknownSessionError(StoreError, UsageError):
    """A session id that the store does not hold."""


def check_session_id(session_id: str) -> str:
    """A session id is 1-64 letters, digits, ``-`` or ``_`` (it names a folder)."""
    if not isinstance(session_id, str) or not _SESSION_ID.match(session_id):
        raise UsageError(
            f"bad session id {session_id!r}; allowed: 1-64 letters, digits, '-' or '_', starting with a letter or digit"
        )
    return session_id


@dataclass
class SessionRow:
    """A session's row: its state and what it currently refers to."""

    id: str
    title: str
    created_at: float
    updated_at: float
    config: dict[str, Any]
    state: str
    environment_rounds: int
    plan_rounds: int
    environment_id: int | None
    plan_id: int | None
    snapshots: int
    runs: int
    turns: int = 0

    def summary(self) -> SessionSummary:
        return SessionSummary(
            id=self.id,
            title=self.title,
            created_at=self.created_at,
            updated_at=self.updated_at,
            state=self.state,
            planner=str(self.config.get("planner", "")),
            turns=self.turns,
        )


@dataclass
class PlanRow:
    id: int
    instruction: str
    body: dict[str, Any]
    approved_no: int | None
    path: str | None
    check: CheckSummary | None = None
    intent: dict[str, Any] | None = None  # what the plan was made for (a planning Intent)


@dataclass
class SessionRecord:
    """A session read back: its row, turns, current environment and plan, latest images and run."""

    row: SessionRow
    turns: list[Turn]
    environment: dict[str, Any] | None = None
    markers: dict[str, Any] | None = None
    plan: PlanRow | None = None
    images: list[ImageRef] = field(default_factory=list)
    events: list[StepEventModel] = field(default_factory=list)


class Store:
    """The session database under *root*; safe to share between threads."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.root / DB_NAME, timeout=10.0, isolation_level=None, check_same_thread=False)
            self._db.row_factory = sqlite3.Row
            mode = self._db.execute("PRAGMA journal_mode=WAL").fetchone()[0]
            self._db.execute("PRAGMA synchronous=FULL")
            self._db.execute("PRAGMA foreign_keys=ON")
            self._db.executescript(_SCHEMA)
            _add_missing_columns(self._db)
            version = self._db.execute("PRAGMA user_version").fetchone()[0]
            if version == 0:
                self._db.execute(f"PRAGMA user_version={SCHEMA_VERSION}")
            elif version != SCHEMA_VERSION:
                raise StoreError(
                    f"{self.root / DB_NAME} has schema version {version}; this LERACS reads version {SCHEMA_VERSION}"
                )
        except (OSError, sqlite3.Error) as exc:
            raise StoreError(f"cannot open the session database under {self.root}: {exc}") from None
        self.journal_mode = str(mode)
        self._lock = threading.RLock()

    def close(self) -> None:
        with self._lock:
            self._db.close()

    @contextmanager
    def _write(self) -> Iterator[sqlite3.Connection]:
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            done = False
            try:
                yield self._db
                done = True
            finally:
                self._db.execute("COMMIT" if done else "ROLLBACK")

    def session_dir(self, session_id: str) -> Path:
        return self.root / check_session_id(session_id)

    # ---- sessions ------------------------------------------------------------------
    def create_session(self, session_id: str, title: str, config: dict[str, Any], state: str) -> SessionRow:
        check_session_id(session_id)
        now = time.time()
        with self._write() as db:
            if db.execute("SELECT 1 FROM sessions WHERE id = ?", (session_id,)).fetchone():
                raise StoreError(f"session {session_id} exists already")
            db.execute(
                "INSERT INTO sessions (id, title, created_at, updated_at, config, state) VALUES (?, ?, ?, ?, ?, ?)",
                (session_id, title, now, now, json.dumps(config), state),
            )
        self.session_dir(session_id).mkdir(parents=True, exist_ok=True)
        return self.session(session_id)

    def update_session(self, session_id: str, **values: Any) -> None:
        """Set columns of the session row (state, rounds, environment_id, plan_id, ...)."""
        allowed = {
            "state",
            "environment_rounds",
            "plan_rounds",
            "environment_id",
            "plan_id",
            "snapshots",
            "runs",
            "title",
        }
        unknown = set(values) - allowed
        if unknown:
            raise StoreError(f"unknown session columns {sorted(unknown)}; allowed: {sorted(allowed)}")
        values["updated_at"] = time.time()
        columns = ", ".join(f"{name} = ?" for name in values)
        with self._write() as db:
            db.execute(f"UPDATE sessions SET {columns} WHERE id = ?", (*values.values(), session_id))

    def session(self, session_id: str) -> SessionRow:
        check_session_id(session_id)
        with self._lock:
            row = self._db.execute(
                "SELECT s.*, (SELECT COUNT(*) FROM turns t WHERE t.session_id = s.id) AS turns "
                "FROM sessions s WHERE s.id = ?",
                (session_id,),
            ).fetchone()
        if row is None:
            raise UnknownSessionError(f"unknown session {session_id!r}; list the sessions with GET /api/sessions")
        return _session_row(row)

    def has_session(self, session_id: str) -> bool:
        with self._lock:
            return self._db.execute("SELECT 1 FROM sessions WHERE id = ?", (session_id,)).fetchone() is not None

    def sessions(self) -> list[SessionRow]:
        """All sessions, the most recently updated first."""
        with self._lock:
            rows = self._db.execute(
                "SELECT s.*, (SELECT COUNT(*) FROM turns t WHERE t.session_id = s.id) AS turns "
                "FROM sessions s ORDER BY s.updated_at DESC, s.id"
            ).fetchall()
        return [_session_row(r) for r in rows]

    # ---- turns ---------------------------------------------------------------------
    def add_turn(
        self, session_id: str, role: Role, kind: TurnKind, text: str, data: dict[str, Any] | None = None
    ) -> Turn:
        now = time.time()
        body = data or {}
        with self._write() as db:
            seq = db.execute(
                "SELECT COALESCE(MAX(seq), 0) + 1 FROM turns WHERE session_id = ?", (session_id,)
            ).fetchone()[0]
            db.execute(
                "INSERT INTO turns (session_id, seq, at, role, kind, text, data) VALUES (?, ?, ?, ?, ?, ?, ?)",
                (session_id, seq, now, role.value, kind.value, text, json.dumps(body)),
            )
            db.execute("UPDATE sessions SET updated_at = ? WHERE id = ?", (now, session_id))
        return Turn(seq=seq, at=now, role=role, kind=kind, text=text, data=body)

    def turns(self, session_id: str, after_seq: int = 0) -> list[Turn]:
        with self._lock:
            rows = self._db.execute(
                "SELECT * FROM turns WHERE session_id = ? AND seq > ? ORDER BY seq", (session_id, after_seq)
            ).fetchall()
        return [
            Turn(
                seq=r["seq"],
                at=r["at"],
                role=Role(r["role"]),
                kind=TurnKind(r["kind"]),
                text=r["text"],
                data=json.loads(r["data"]),
            )
            for r in rows
        ]

    # ---- images, environments, plans, checks, events ---------------------------------
    def add_image(self, session_id: str, image: ImageRef) -> None:
        with self._write() as db:
            db.execute(
                "INSERT INTO images (session_id, at, snapshot, kind, path, camera, width, height) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    session_id,
                    time.time(),
                    image.snapshot,
                    image.kind,
                    image.path,
                    image.camera,
                    image.width,
                    image.height,
                ),
            )

    def images(self, session_id: str, snapshot: int | None = None) -> list[ImageRef]:
        """Images of one snapshot (default: the latest one that has images)."""
        rows = self._group_rows("images", "snapshot", session_id, snapshot)
        return [_model(ImageRef, r) for r in rows]

    def add_environment(
        self, session_id: str, role: str, environment: dict[str, Any], markers: dict[str, Any] | None = None
    ) -> int:
        """Store an environment (thesis dict) and the marker map seen with it (JSON form);
        *role* is observed, corrected or predicted."""
        with self._write() as db:
            cursor = db.execute(
                "INSERT INTO environments (session_id, at, role, body, markers) VALUES (?, ?, ?, ?, ?)",
                (
                    session_id,
                    time.time(),
                    role,
                    json.dumps(environment),
                    None if markers is None else json.dumps(markers),
                ),
            )
        return int(cursor.lastrowid or 0)

    def environment(self, environment_id: int) -> dict[str, Any]:
        return self.environment_with_markers(environment_id)[0]

    def environment_with_markers(self, environment_id: int) -> tuple[dict[str, Any], dict[str, Any] | None]:
        with self._lock:
            row = self._db.execute("SELECT body, markers FROM environments WHERE id = ?", (environment_id,)).fetchone()
        if row is None:
            raise StoreError(f"no environment {environment_id}")
        return json.loads(row["body"]), None if row["markers"] is None else json.loads(row["markers"])

    def add_plan(
        self, session_id: str, instruction: str, plan: dict[str, Any], intent: dict[str, Any] | None = None
    ) -> int:
        """Store a plan (its thesis dictionary) and what it was made for (its Intent, None
        from a planner that writes whole plans); returns the plan's id."""
        with self._write() as db:
            cursor = db.execute(
                "INSERT INTO plans (session_id, at, instruction, body, intent) VALUES (?, ?, ?, ?, ?)",
                (session_id, time.time(), instruction, json.dumps(plan), _json_or_none(intent)),
            )
        return int(cursor.lastrowid or 0)

    def approve_plan(self, session_id: str, plan_id: int) -> Path:
        """Mark a plan approved and write it as ``<session>/<n>.json``; returns the file."""
        plan = self.plan(session_id, plan_id)
        if plan.approved_no is not None and plan.path:
            return self.root / plan.path
        with self._lock:
            n = self._db.execute(
                "SELECT COUNT(*) FROM plans WHERE session_id = ? AND approved_no IS NOT NULL", (session_id,)
            ).fetchone()[0]
            folder = self.session_dir(session_id)
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"{n}.json"
            _write_atomic(path, json.dumps(plan.body, indent=2, ensure_ascii=False) + "\n")
            relative = str(path.relative_to(self.root))
            with self._write() as db:
                db.execute(
                    "UPDATE plans SET approved_no = ?, approved_at = ?, path = ? WHERE id = ?",
                    (n, time.time(), relative, plan_id),
                )
        return path

    def plan(self, session_id: str, plan_id: int) -> PlanRow:
        with self._lock:
            row = self._db.execute(
                "SELECT * FROM plans WHERE id = ? AND session_id = ?", (plan_id, session_id)
            ).fetchone()
            check = self._db.execute(
                "SELECT body FROM checks WHERE plan_id = ? ORDER BY id DESC LIMIT 1", (plan_id,)
            ).fetchone()
        if row is None:
            raise StoreError(f"session {session_id} has no plan {plan_id}")
        return PlanRow(
            id=row["id"],
            instruction=row["instruction"],
            body=json.loads(row["body"]),
            approved_no=row["approved_no"],
            path=row["path"],
            check=CheckSummary.model_validate_json(check["body"]) if check else None,
            intent=None if row["intent"] is None else json.loads(row["intent"]),
        )

    def approved_plans(self, session_id: str) -> list[PlanRow]:
        with self._lock:
            ids = [
                r["id"]
                for r in self._db.execute(
                    "SELECT id FROM plans WHERE session_id = ? AND approved_no IS NOT NULL ORDER BY approved_no",
                    (session_id,),
                ).fetchall()
            ]
        return [self.plan(session_id, i) for i in ids]

    def add_check(self, session_id: str, plan_id: int, check: CheckSummary) -> None:
        with self._write() as db:
            db.execute(
                "INSERT INTO checks (session_id, plan_id, at, ok, body) VALUES (?, ?, ?, ?, ?)",
                (session_id, plan_id, time.time(), int(check.ok), check.model_dump_json()),
            )

    def add_event(self, session_id: str, event: StepEventModel, plan_id: int | None = None) -> None:
        with self._write() as db:
            db.execute(
                "INSERT INTO events (session_id, run, plan_id, idx, total, call, status, duration_s, reason, message, "
                "at) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    session_id,
                    event.run,
                    plan_id,
                    event.index,
                    event.total,
                    event.call,
                    event.status,
                    event.duration_s,
                    event.reason,
                    event.message,
                    event.at or time.time(),
                ),
            )

    def events(self, session_id: str, run: int | None = None) -> list[StepEventModel]:
        """Step events of one run (default: the latest run)."""
        rows = self._group_rows("events", "run", session_id, run)
        return [_model(StepEventModel, r, index="idx") for r in rows]

    def _group_rows(self, table: str, group: str, session_id: str, value: int | None) -> list[sqlite3.Row]:
        """The rows of *table* whose *group* column (snapshot, run) is *value*, default the latest, by id."""
        with self._lock:
            if value is None:
                found = self._db.execute(
                    f"SELECT MAX({group}) FROM {table} WHERE session_id = ?", (session_id,)
                ).fetchone()[0]
                if found is None:
                    return []
                value = int(found)
            rows: list[sqlite3.Row] = self._db.execute(
                f"SELECT * FROM {table} WHERE session_id = ? AND {group} = ? ORDER BY id", (session_id, value)
            ).fetchall()
        return rows

    def counts(self, session_id: str) -> dict[str, int]:
        """Rows per table for one session (for reports and tests)."""
        out: dict[str, int] = {}
        with self._lock:
            for table in ("turns", "images", "environments", "plans", "checks", "events"):
                out[table] = int(
                    self._db.execute(f"SELECT COUNT(*) FROM {table} WHERE session_id = ?", (session_id,)).fetchone()[0]
                )
        return out

    # ---- reading a whole session ----------------------------------------------------
    def load(self, session_id: str) -> SessionRecord:
        row = self.session(session_id)
        record = SessionRecord(row=row, turns=self.turns(session_id))
        if row.environment_id is not None:
            record.environment, record.markers = self.environment_with_markers(row.environment_id)
        if row.plan_id is not None:
            record.plan = self.plan(session_id, row.plan_id)
        record.images = self.images(session_id)
        record.events = self.events(session_id)
        return record


def _session_row(row: sqlite3.Row) -> SessionRow:
    return SessionRow(
        id=row["id"],
        title=row["title"],
        created_at=row["created_at"],
        updated_at=row["updated_at"],
        config=json.loads(row["config"]),
        state=row["state"],
        environment_rounds=row["environment_rounds"],
        plan_rounds=row["plan_rounds"],
        environment_id=row["environment_id"],
        plan_id=row["plan_id"],
        snapshots=row["snapshots"],
        runs=row["runs"],
        turns=row["turns"],
    )


ModelT = TypeVar("ModelT", bound=BaseModel)


def _model(cls: type[ModelT], row: sqlite3.Row, **columns: str) -> ModelT:
    """*cls* from the row's columns of the same names (*columns*: field = column where they
    differ); a field without a column keeps its default."""
    present = set(row.keys())
    names = {name: columns.get(name, name) for name in cls.model_fields}
    return cls.model_validate({name: row[column] for name, column in names.items() if column in present})


#: Columns added after the first release of a table, with their SQL type: a database made
#: before gets them (empty) when it is opened.
_ADDED_COLUMNS = {"plans": {"intent": "TEXT"}}


def _json_or_none(value: Any) -> str | None:
    return None if value is None else json.dumps(value)


def _add_missing_columns(db: sqlite3.Connection) -> None:
    for table, columns in _ADDED_COLUMNS.items():
        present = {row[1] for row in db.execute(f"PRAGMA table_info({table})")}
        for name, kind in columns.items():
            if name not in present:
                db.execute(f"ALTER TABLE {table} ADD COLUMN {name} {kind}")


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", encoding="utf-8") as handle:
        handle.write(text)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)
