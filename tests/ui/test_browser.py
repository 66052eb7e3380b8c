"""The page in headless Chromium (Playwright driving Debian's /usr/bin/chromium).

Start the system, see the annotated image, send an instruction, approve, watch the steps
light up and complete, see the final comparison; a screenshot is taken (set
LERACS_SCREENSHOT_DIR to keep it).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from leracs.session.service import ServiceConfig, SessionService
from leracs.ui.web.app import create_app
from tests.ui.server import serving

CHROMIUM = Path("/usr/bin/chromium")
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
INSTRUCTION = "Sort the blocks in the cases by color"

pytestmark = [
    pytest.mark.skipif(
        not CHROMIUM.exists(), reason="needs Debian's chromium at /usr/bin/chromium (apt-get install chromium)"
    ),
]
playwright_sync = pytest.importorskip(
    "playwright.sync_api", reason="needs the playwright package (pip install playwright)"
)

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
            page.wait_for_selector("text=Feedback for environment", timeout=30_000)
            page.wait_for_function(
                "() => { const i = document.getElementById('view-annotated');"
                " return i.complete && i.naturalWidth >= 320; }",
                timeout=15_000,
            )
            assert "/images/0_annotated.png" in (page.get_attribute("#view-annotated", "src") or "")
            page.wait_for_function("() => document.getElementById('view-live').naturalWidth >= 320", timeout=15_000)

            page.click("#btn-detect")
            page.wait_for_function("() => document.getElementById('view-overlay').naturalWidth >= 320", timeout=15_000)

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
            page.wait_for_selector("#outcome:not([hidden])", timeout=90_000)
            assert page.locator("#steps li.done").count() == steps
            log = page.evaluate("window.stepLog")
            for i in range(steps):
                assert log.index(f"step-{i}:running") < log.index(f"step-{i}:done")
            assert page.get_attribute("#outcome", "class") == "reached"
            assert page.inner_text("#outcome-summary").startswith("Goal reached: 13/13 steps")
            rows = page.locator("#comparison tbody tr")
            assert rows.count() == 6 and page.locator("#comparison tbody tr.differs").count() == 0
            assert "inside_something(<red_case" in page.inner_text("#comparison")
            page.wait_for_selector("text=Enter the next task instructions")

            shot = tmp_path / "leracs_page.png"
            page.screenshot(path=str(shot), full_page=True)
            assert shot.stat().st_size > 20_000
            keep = os.environ.get("LERACS_SCREENSHOT_DIR")
            if keep:
                shutil.copy(shot, Path(keep) / shot.name)
            assert not errors, errors
        finally:
            context.close()
