"""The store's tables of recorded executions: each run's description and its joint samples.

A mixin of :class:`~leracs.session.store.Store` (same database, same locking), written by
:class:`~leracs.session.mcap_journal.StoreJournal` while an execution runs, read by
``leracs export``. ``samples.data`` is a JSON list: joints (rad), gripper width (m), TCP
position (m) and quaternion (w x y z) in the base frame; ``t_s`` is the source's clock
(simulated time in the simulator), ``at`` Unix time.
"""

from __future__ import annotations

import sqlite3
import threading
import time
from collections.abc import Iterator
from contextlib import AbstractContextManager
from typing import Any

RECORDING_SCHEMA = """
CREATE TABLE IF NOT EXISTS recordings (
    session_id TEXT NOT NULL REFERENCES sessions(id),
    run INTEGER NOT NULL,
    at REAL NOT NULL,
    info TEXT NOT NULL,
    PRIMARY KEY (session_id, run)
);
CREATE TABLE IF NOT EXISTS samples (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    session_id TEXT NOT NULL REFERENCES sessions(id),
    run INTEGER NOT NULL,
    t_s REAL NOT NULL,
    at REAL NOT NULL,
    data TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS samples_by_run ON samples(session_id, run);
"""


class RecordingTables:
    """Runs' descriptions (JSON) and samples; see the module docstring."""

    _db: sqlite3.Connection
    _lock: threading.RLock

    def _write(self) -> AbstractContextManager[sqlite3.Connection]:
        raise NotImplementedError

    def save_recording(self, session_id: str, run: int, info: str) -> None:
        with self._write() as db:
            db.execute(
                "INSERT OR REPLACE INTO recordings (session_id, run, at, info) VALUES (?, ?, ?, ?)",
                (session_id, run, time.time(), info),
            )

    def clear_recording(self, session_id: str, run: int) -> None:
        """Delete a run's description and samples (a run that starts again)."""
        with self._write() as db:
            db.execute("DELETE FROM samples WHERE session_id = ? AND run = ?", (session_id, run))
            db.execute("DELETE FROM recordings WHERE session_id = ? AND run = ?", (session_id, run))

    def recording(self, session_id: str, run: int) -> str | None:
        with self._lock:
            row = self._db.execute(
                "SELECT info FROM recordings WHERE session_id = ? AND run = ?", (session_id, run)
            ).fetchone()
        return None if row is None else str(row["info"])

    def recorded_runs(self, session_id: str) -> list[int]:
        with self._lock:
            rows = self._db.execute(
                "SELECT run FROM recordings WHERE session_id = ? ORDER BY run", (session_id,)
            ).fetchall()
        return [int(r["run"]) for r in rows]

    def add_samples(self, session_id: str, run: int, rows: list[tuple[float, float, str]]) -> None:
        """Samples (source time s, Unix time s, JSON values) in one transaction."""
        with self._write() as db:
            db.executemany(
                "INSERT INTO samples (session_id, run, t_s, at, data) VALUES (?, ?, ?, ?, ?)",
                [(session_id, run, t, at, data) for t, at, data in rows],
            )

    def samples(self, session_id: str, run: int) -> Iterator[tuple[float, float, str]]:
        with self._lock:
            rows = self._db.execute(
                "SELECT t_s, at, data FROM samples WHERE session_id = ? AND run = ? ORDER BY id", (session_id, run)
            ).fetchall()
        for r in rows:
            yield float(r["t_s"]), float(r["at"]), str(r["data"])

    def environments(self, session_id: str) -> list[tuple[float, dict[str, Any], dict[str, Any] | None]]:
        """Every environment of the session with its marker map, oldest first: (Unix time s, body, markers)."""
        import json

        with self._lock:
            rows = self._db.execute(
                "SELECT at, body, markers FROM environments WHERE session_id = ? ORDER BY id", (session_id,)
            ).fetchall()
        return [
            (float(r["at"]), json.loads(r["body"]), None if r["markers"] is None else json.loads(r["markers"]))
            for r in rows
        ]
