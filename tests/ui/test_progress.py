"""Progress bars: plain lines with an ETA off a terminal, rich's bar on one."""

from __future__ import annotations

import io
import re

from leracs.ui.progress import open_bar, progress, track


def test_off_a_terminal_a_plain_line_is_written_every_tenth_with_the_eta() -> None:
    out = io.StringIO()
    seen = list(track(range(20), "labeling complex", stream=out))
    assert seen == list(range(20))
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("labeling complex: 1/20 (5%), 0:00 elapsed, ETA ")
    assert lines[-1] == "labeling complex: 20/20 (100%), 0:00 elapsed"
    assert len(lines) == 11  # the first step, then every 2 of 20
    assert "\x1b[" not in out.getvalue()  # no control codes in a log file


def test_a_total_learnt_late_and_logged_lines() -> None:
    out = io.StringIO()
    bar = open_bar(None, "validation", stream=out)
    bar.log("[1/4] simple 0: TSE 1")
    bar.update(1, 4)
    assert bar.eta_s() is not None
    bar.update(4)
    bar.close()
    text = out.getvalue()
    assert text.startswith("[1/4] simple 0: TSE 1\nvalidation: 1/4 (25%)")
    assert "validation: 4/4 (100%)" in text


def test_on_a_terminal_rich_draws_the_bar_in_colour() -> None:
    out = io.StringIO()
    with progress(3, "bench", stream=out, tty=True) as bar:
        bar.log("rgb_ms: 15.7 ms")
        for _ in range(3):
            bar.advance()
    text = out.getvalue()
    assert "bench" in text and "3/3" in text and "rgb_ms" in text
    assert re.search(r"\x1b\[[0-9;]*m", text)  # colour
