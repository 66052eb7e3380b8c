"""What an execution's MCAP holds besides motion and frames, and rebuilding it from the store.

A :class:`Journal` keeps a run's samples and description and answers, when the file is
finished, with the run's :class:`History`: the chat turns until then, the plan's step
events and the scenes perception saw (environment and marker map). :class:`StoreJournal`
reads and writes the session store; :class:`MemoryJournal` serves ``leracs execute``, which
has no store. :func:`export_mcap` (``leracs export SESSION --format mcap``) rebuilds a run's
file from the store and its MP4: the same channels, samples, steps, turns and scenes; the
camera frames come back from the video (so they carry its compression, and a frame the
renderer repeated to keep the video's time appears as often as the video shows it).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from leracs.errors import UsageError
from leracs.session.events import StepEventModel, Turn
from leracs.session.foxglove_channels import Channels
from leracs.session.mcap_log import JPEG_QUALITY, Feed, RunInfo, Sample, Timeline
from leracs.session.store import Store


@dataclass
class Scene:
    at: float  # Unix time, s
    environment: dict[str, Any]
    markers: dict[str, Any] | None


@dataclass
class History:
    turns: list[Turn] = field(default_factory=list)
    steps: list[StepEventModel] = field(default_factory=list)
    #: The scene when the run began first, then those seen during it (by time).
    scenes: list[Scene] = field(default_factory=list)


class Journal(Protocol):
    def begin(self) -> None:
        """Forget what an earlier, unfinished try of the same run left."""

    def step(self, event: Any) -> None: ...

    def save_samples(self, rows: list[Sample]) -> None: ...

    def save_info(self, info: RunInfo) -> None: ...

    def history(self, timeline: Timeline, info: RunInfo) -> History: ...


def write_history(channels: Channels, timeline: Timeline, history: History) -> None:
    """Log *history* on the recording's clock; the first scene at the run's start."""
    for i, scene in enumerate(history.scenes):
        at = timeline.first_at if i == 0 and timeline.started else scene.at
        channels.scene(timeline.ns_at(at), scene.environment, scene.markers)
    for turn in history.turns:
        channels.turn(timeline.ns_at(turn.at), turn.role.value, turn.kind.value, turn.text)
    for event in history.steps:
        channels.step(timeline.ns_at(event.at), event.index, event.total, event.call, event.status, event.message)


class MemoryJournal:
    """A run without a store: the step events it saw and the scene it started on."""

    def __init__(self, scene: Scene | None = None) -> None:
        self.scene = scene
        self.steps: list[StepEventModel] = []
        self.samples = 0

    def begin(self) -> None:
        self.steps.clear()
        self.samples = 0

    def step(self, event: Any) -> None:
        status = getattr(event.status, "value", event.status)
        self.steps.append(
            StepEventModel(
                run=0,
                index=event.index,
                total=event.total,
                call=str(event.call),
                status=status,
                duration_s=float(event.duration_s),
                reason=str(event.reason),
                message=str(event.message),
                at=float(getattr(event, "at", 0.0) or _now()),
            )
        )

    def save_samples(self, rows: list[Sample]) -> None:
        self.samples += len(rows)

    def save_info(self, info: RunInfo) -> None:
        return None

    def history(self, timeline: Timeline, info: RunInfo) -> History:
        return History(steps=list(self.steps), scenes=[self.scene] if self.scene is not None else [])


class StoreJournal:
    """Run *run* of session *session_id* in *store* (step events are stored by the session)."""

    def __init__(self, store: Store, session_id: str, run: int) -> None:
        self.store, self.session_id, self.run = store, session_id, run

    def begin(self) -> None:
        self.store.clear_recording(self.session_id, self.run)

    def step(self, event: Any) -> None:
        return None

    def save_samples(self, rows: list[Sample]) -> None:
        self.store.add_samples(self.session_id, self.run, [(t, at, json.dumps(values)) for t, at, values in rows])

    def save_info(self, info: RunInfo) -> None:
        self.store.save_recording(self.session_id, self.run, info.model_dump_json())

    def history(self, timeline: Timeline, info: RunInfo) -> History:
        until = info.closed_at if info.closed_at is not None else _now()
        since = timeline.first_at if timeline.started else until
        turns = [t for t in self.store.turns(self.session_id) if t.at <= until]
        steps = [e for e in self.store.events(self.session_id, self.run) if e.at <= until]
        scenes = [Scene(at, env, markers) for at, env, markers in self.store.environments(self.session_id)]
        before = [s for s in scenes if s.at <= since]
        during = [s for s in scenes if since < s.at <= until]
        return History(turns, steps, before[-1:] + during)


def _now() -> float:
    import time

    return time.time()


# ---- export ----------------------------------------------------------------------------
def export_mcap(store: Store, session_id: str, path: Path, run: int | None = None) -> Path:
    """Rebuild run *run* (default: the latest recorded) of a stored session as MCAP at *path*.

    Raises UsageError for an unknown session, a session with no recorded execution, an
    unknown run, or a *path* that exists (nothing is overwritten)."""
    import foxglove

    if not store.has_session(session_id):
        known = [row.id for row in store.sessions()[:5]]
        raise UsageError(
            f"unknown session {session_id!r}; stored sessions (latest first): {', '.join(known) or 'none'}"
        )
    runs = store.recorded_runs(session_id)
    if not runs:
        raise UsageError(
            f"session {session_id} has no recorded execution; export a session that executed a plan "
            "(approve a plan in the chat, with recording on)"
        )
    chosen = runs[-1] if run is None else run
    if chosen not in runs:
        raise UsageError(
            f"session {session_id} has no recorded run {chosen}; recorded runs: {', '.join(map(str, runs))}"
        )
    if path.exists():
        raise UsageError(f"{path} exists already; give another --output (nothing was overwritten)")
    body = store.recording(session_id, chosen)
    assert body is not None
    info = RunInfo.model_validate_json(body)
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(path.name + ".part")
    part.unlink(missing_ok=True)
    context = foxglove.Context()
    writer = foxglove.open_mcap(part, context=context)
    try:
        channels = Channels(context, info.camera.name)
        feed = Feed(info, [channels])
        for t_s, at, values in store.samples(session_id, chosen):
            feed.sample(t_s, at, json.loads(values))
        video = store.session_dir(session_id) / "recordings" / f"{chosen}.mp4"
        if video.is_file() and info.first_frame_s is not None:
            for k, (jpeg, width, height) in enumerate(_video_frames(video)):
                feed.frame(info.first_frame_s + k / info.fps, jpeg, width, height)
        write_history(channels, feed.timeline, StoreJournal(store, session_id, chosen).history(feed.timeline, info))
        channels.close()
    finally:
        writer.close()
    part.replace(path)
    return path


def _video_frames(video: Path) -> Any:
    """(JPEG, width, height) of each frame of an MP4, decoded by ffmpeg."""
    import imageio_ffmpeg
    import numpy as np

    from leracs.session.live import jpeg_bytes

    reader = imageio_ffmpeg.read_frames(str(video), pix_fmt="rgb24")
    meta = next(reader)
    width, height = meta["size"]
    for raw in reader:
        image = np.frombuffer(raw, np.uint8).reshape(height, width, 3)
        yield jpeg_bytes(image, JPEG_QUALITY), width, height
