"""The page in headless Chromium (Playwright driving Debian's /usr/bin/chromium).

Start the system, see the annotated image and the environment table, send an instruction,
approve, execute: the MJPEG live view delivers frames while the arm moves, the steps light
up and complete, the final comparison shows, and the execution's recording plays in a
<video>. Screenshots are taken (set LERACS_SCREENSHOT_DIR, e.g. to docs/, to keep them).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from leracs.session.service import ServiceConfig, SessionService
from leracs.ui.web.app import create_app
from tests.ui.browser import ARGS, CHROMIUM, keep_screenshot
from tests.ui.server import serving

INSTRUCTION = "Sort the blocks in the cases by color"

pytestmark = [
    pytest.mark.skipif(
        not CHROMIUM.exists(), reason="needs Debian's chromium at /usr/bin/chromium (apt-get install chromium)"
    ),
]
playwright_sync = pytest.importorskip(
    "playwright.sync_api", reason="needs the playwright package (pip install playwright)"
)

# Reads the MJPEG stream with fetch() and counts its JPEG frames, and the page state at each.
COUNT_STREAM_FRAMES = """
async (n) => {
  const response = await fetch('/api/camera/stream.mjpg?camera=front&fps=15&frames=' + n);
  const reader = response.body.getReader();
  let frames = 0, executing = 0, last = 0;
  const started = performance.now();
  for (;;) {
    const {done, value} = await reader.read();
    if (done) break;
    for (let i = 0; i + 1 < value.length; i++) {
      if (value[i] === 0xff && value[i + 1] === 0xd8) {
        frames++;
        if (document.body.dataset.state === 'executing') executing++;
      }
    }
    last = performance.now();
  }
  return {frames, executing, seconds: (last - started) / 1000, type: response.headers.get('content-type')};
}
"""

# Draws the live view's present frame on a canvas and returns a few of its pixels.
LIVE_PIXELS = """
() => {
  const img = document.getElementById('view-live');
  const canvas = document.createElement('canvas');
  canvas.width = 160; canvas.height = 120;
  const ctx = canvas.getContext('2d');
  ctx.drawImage(img, 0, 0, 160, 120);
  return Array.from(ctx.getImageData(0, 0, 160, 120).data.filter((_, i) => i % 97 === 0));
}
"""

# Plays the recording; resolves with what the video element decoded.
PLAY_RECORDING = """
async () => {
  const v = document.getElementById('recording');
  v.muted = true;
  if (v.readyState < 2) await new Promise((ok, bad) => {
    v.addEventListener('loadeddata', ok, {once: true});
    v.addEventListener('error', () => bad(new Error('video error ' + (v.error && v.error.code))), {once: true});
  });
  await v.play();
  await new Promise((ok) => setTimeout(ok, 1500));
  return {width: v.videoWidth, height: v.videoHeight, duration: v.duration, time: v.currentTime,
          error: v.error && v.error.code, src: v.currentSrc};
}
"""

# Records every class a plan step gets, in order, so "running" before "done" can be seen.
OBSERVE_STEPS = """
() => {
  window.stepLog = [];
  new MutationObserver((records) => {
    for (const r of records) if (r.target.id && r.target.id.startsWith('step-'))
      window.stepLog.push(r.target.id + ':' + r.target.className);
  }).observe(document.getElementById('steps'), {subtree: true, attributes: true, attributeFilter: ['class']});
}
"""


@pytest.fixture(scope="module")
def real_service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[SessionService]:
    """The default stack: simulated complex setting, wrist camera, perception, offline planner."""
    root = tmp_path_factory.mktemp("web")
    service = SessionService(ServiceConfig(root=root, threaded=True))
    yield service
    service.close()


def test_the_page_drives_a_session_to_the_goal(real_service: SessionService, tmp_path: Path) -> None:
    with serving(create_app(real_service)) as url, playwright_sync.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path / "profile"),
            executable_path=str(CHROMIUM),
            headless=True,
            args=ARGS,
            viewport={"width": 1400, "height": 1000},
        )
        try:
            page = context.new_page()
            errors: list[str] = []
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.goto(url + "/")
            page.click("#btn-start")
            page.wait_for_selector("text=Is this what is on the table?", timeout=30_000)
            page.wait_for_function(
                "() => { const i = document.getElementById('view-annotated');"
                " return i.complete && i.naturalWidth >= 320; }",
                timeout=15_000,
            )
            assert "/images/0_annotated.png" in (page.get_attribute("#view-annotated", "src") or "")
            page.wait_for_function("() => document.getElementById('view-live').naturalWidth >= 320", timeout=15_000)
            assert "/api/camera/stream.mjpg?camera=front" in (page.get_attribute("#view-live", "src") or "")

            # The environment as a table: every object of the environment, with its marker id.
            sid = page.inner_text("#session-id")
            environment = httpx.get(f"{url}/api/sessions/{sid}/environment", timeout=30).json()
            objects = environment["environment"]["objects"]
            page.wait_for_function(f"() => document.querySelectorAll('#env-table tbody tr').length === {len(objects)}")
            assert len(objects) == 6
            listed = page.eval_on_selector_all("#env-table tbody tr", "rows => rows.map(r => r.dataset.object)")
            assert listed == objects
            markers = page.eval_on_selector_all(
                "#env-table td:nth-child(4)", "cells => cells.map(c => c.firstChild.textContent)"
            )
            assert sorted(markers) == sorted(o.split('"')[1] for o in objects)
            assert page.locator("#env-table .swatch").count() == 6
            page.click("#env-json summary")
            assert '"object_states"' in page.inner_text("#env-json pre")
            page.click("#env-json summary")  # closed again

            # No broken image: the detection figure stays hidden until its overlay is computed.
            assert page.locator("#fig-overlay").is_hidden()
            page.click("#btn-detect")
            page.wait_for_function("() => document.getElementById('view-overlay').naturalWidth >= 320", timeout=15_000)
            page.wait_for_selector("#fig-overlay:not([hidden])")

            page.click("#btn-send")  # an empty line approves the environment
            page.wait_for_function("() => document.body.dataset.state === 'awaiting_instruction'")
            page.fill("#text", INSTRUCTION)
            page.click("#btn-send")
            page.wait_for_selector("#steps li", timeout=30_000)
            steps = page.locator("#steps li").count()
            assert steps == 13
            assert page.locator("#steps li").first.inner_text().startswith("all_update()")
            page.click("#btn-approve")
            page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")

            page.evaluate(OBSERVE_STEPS)
            page.click("#btn-execute")
            page.wait_for_function("() => document.body.dataset.state === 'executing'")
            stream = page.evaluate(COUNT_STREAM_FRAMES, 20)
            assert stream["type"].startswith("multipart/x-mixed-replace")
            assert stream["frames"] == 20 and stream["executing"] >= 10, stream
            before = page.evaluate(LIVE_PIXELS)
            page.wait_for_selector("#steps li.done", timeout=120_000)
            page.wait_for_timeout(1500)
            if page.evaluate("document.body.dataset.state") == "executing":
                assert page.evaluate(LIVE_PIXELS) != before  # the live view shows the arm moving
                keep_screenshot(page, tmp_path, "leracs_executing.png")
            page.wait_for_selector("#outcome:not([hidden])", timeout=300_000)
            assert page.locator("#steps li.done").count() == steps
            log = page.evaluate("window.stepLog")
            for i in range(steps):
                assert log.index(f"step-{i}:running") < log.index(f"step-{i}:done")
            assert page.get_attribute("#outcome", "class") == "reached"
            assert page.inner_text("#outcome-summary").startswith("Goal reached: 13/13 steps")
            rows = page.locator("#comparison tbody tr")
            assert rows.count() == 6 and page.locator("#comparison tbody tr.differs").count() == 0
            assert "in red case (marker 2)" in page.inner_text("#comparison")
            page.wait_for_selector("text=Type the next instruction")

            # The recording of the execution plays in the page.
            page.wait_for_selector("#fig-recording:not([hidden])")
            assert "/recordings/0.mp4" in (page.get_attribute("#recording", "src") or "")
            played = page.evaluate(PLAY_RECORDING)
            assert played["error"] is None and played["width"] == 480 and played["height"] == 360, played
            assert played["duration"] >= 2.0 and played["time"] > 0.3, played
            page.evaluate("document.getElementById('recording').pause()")

            shot = keep_screenshot(page, tmp_path, "leracs_page.png")
            assert shot.stat().st_size > 20_000
            assert not errors, errors
        finally:
            context.close()
