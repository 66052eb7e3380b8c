"""The chat, serve and demo commands, run as a user runs them."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

from tests.session.mcap_read import read_mcap

ENV = {**os.environ, "MUJOCO_GL": "egl"}


def leracs(*args: str, stdin: str = "", timeout_s: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "leracs", *args],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=timeout_s,
        env=ENV,
        check=False,
    )


def test_demo_reaches_the_goal_and_writes_everything(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    run = leracs("demo", "--out", str(out))
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    text = run.stdout
    assert "You: Sort the blocks in the cases by color" in text
    assert "Robot: Goal reached: 13/13 steps" in text
    assert text.rstrip().endswith("demo: goal reached")
    db = out / "sessions.db"
    (sid,) = [row[0] for row in sqlite3.connect(db).execute("SELECT id FROM sessions")]
    plan = json.loads((out / sid / "0.json").read_text())
    assert plan["task_cohesion"]["task_sequence"][:2] == ["all_update()", "init_constraints()"]
    assert {p.name for p in (out / sid / "images").iterdir()} >= {
        "0_rgb.png",
        "0_annotated.png",
        "0_overlay.png",
        "1_annotated.png",
    }
    # The execution was recorded: the path is printed, the MP4 has at least 20 frames.
    (line,) = [ln for ln in text.splitlines() if ln.startswith("recording: ")]
    video = Path(line.removeprefix("recording: "))
    assert video == out / sid / "recordings" / "0.mp4"
    assert _frames(video) >= 20
    # ... and beside the video the MCAP file for Foxglove, with every channel.
    (line,) = [ln for ln in text.splitlines() if ln.startswith("mcap: ")]
    mcap = Path(line.removeprefix("mcap: "))
    assert mcap == video.with_suffix(".mcap")
    logged = read_mcap(mcap)
    assert set(logged.schemas) == {
        "/joint_states",
        "/tf",
        "/camera/front/image",
        "/camera/front/calibration",
        "/plan/steps",
        "/chat",
        "/scene",
    }
    assert len(logged.times("/camera/front/image")) >= 20
    joints = logged.times("/joint_states")
    assert (len(joints) - 1) / ((joints[-1] - joints[0]) / 1e9) >= 50  # Hz of simulated time
    # `leracs execute` replays the saved plan and records it under --out, not beside the plan.
    replays = tmp_path / "replays"
    replay = leracs("execute", str(out / sid / "0.json"), "--setting", "complex", "--seed", "0", "--out", str(replays))
    assert replay.returncode == 0, replay.stdout[-2000:] + replay.stderr[-2000:]
    (line,) = [ln for ln in replay.stdout.splitlines() if ln.startswith("recording: ")]
    assert line.startswith(f"recording: {replays / '0' / 'recordings' / '0.mp4'} (")
    assert _frames(replays / "0" / "recordings" / "0.mp4") >= 20
    assert not (out / sid / "0.mp4").exists() and not (out / sid / "0.mcap").exists()


def _frames(video: Path) -> int:
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(video))
    next(reader)
    return sum(1 for _ in reader)


def test_chat_from_piped_input_and_resume(tmp_path: Path) -> None:
    out = tmp_path / "chat"
    first = leracs("chat", "--out", str(out), "--camera", "top", stdin="\n")
    assert first.returncode == 0, first.stderr
    assert "Robot: Snapshot 0 from the top camera" in first.stdout
    assert "Robot: Environment approved. Enter task instructions." in first.stdout
    sid = first.stdout.strip().splitlines()[-1].split()[1].rstrip(":")
    second = leracs("chat", "--out", str(out), "--resume", sid, stdin="q\n")
    assert second.returncode == 0, second.stderr
    assert "Robot: Environment approved. Enter task instructions." in second.stdout  # the stored turns first
    assert "Robot: Goodbye." in second.stdout


def test_bad_usage_is_one_line_and_status_2(tmp_path: Path) -> None:
    refused = leracs("serve", "--host", "0.0.0.0", "--out", str(tmp_path))
    assert refused.returncode == 2
    assert refused.stderr.strip() == (
        "leracs: refusing to serve on 0.0.0.0 without a token: pass --token or set LERACS_TOKEN (or bind 127.0.0.1)"
    )
    bad = leracs("chat", "--setting", "kitchen", "--out", str(tmp_path))
    assert bad.returncode == 2 and "unknown setting 'kitchen'; choose one of: simple, complex, fuse_rack" in bad.stderr
    missing = leracs("chat", "--resume", "nope", "--out", str(tmp_path))
    assert missing.returncode == 2 and "unknown session 'nope'" in missing.stderr
