"""The page as a new user meets it, in headless Chromium at 1400x900 and 800x900.

One server (the fake rig, kinematic and fast) and one browser per viewport. Each test
listens to the console and the network: no JavaScript error, no 4xx other than the ones
it provokes; and the status line is never empty. Screenshots go to each test's tmp_path
(``/tmp/pytest-of-$USER/pytest-N/<test name>/``; set LERACS_SCREENSHOT_DIR to keep a copy).
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import pytest

from leracs.robot.base import CollisionError, Pose
from leracs.session.machine import State
from leracs.session.service import SessionService
from leracs.ui.web.app import create_app
from tests.session.conftest import fake_service
from tests.ui.browser import ARGS, CHROMIUM, keep_screenshot
from tests.ui.server import serving

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="needs Debian's chromium at /usr/bin/chromium (apt-get install chromium)"
)
playwright_sync = pytest.importorskip("playwright.sync_api", reason="needs the playwright package")

VIEWPORTS = {"wide": (1400, 900), "narrow": (800, 900)}
#: How long a wait for the page may take: generous, the machine running the tests may be busy.
WAIT_MS = 90_000
#: What a person would not understand: simulator body names and the thesis's predicates.
INTERNAL = re.compile(r"obj_|<[a-z_]+\(marker_id|\b(?:on_something|inside_something|inside_hand)\(|\(\s*-?\d\.\d+, ")

# Records every text the status line shows, from the first paint on.
WATCH_STATUS = """
window.statusTexts = [];
document.addEventListener('DOMContentLoaded', () => {
  const line = document.getElementById('status-line');
  window.statusTexts.push(line.textContent);
  new MutationObserver(() => window.statusTexts.push(line.textContent))
    .observe(line, {childList: true, characterData: true, subtree: true});
});
"""


@dataclass
class Browser:
    url: str
    service: SessionService
    context: Any
    viewport: tuple[int, int]
    errors: list[str] = field(default_factory=list)
    bad_responses: list[str] = field(default_factory=list)
    expected: list[str] = field(default_factory=list)  # URL parts whose 4xx the test provokes

    def page(self) -> Any:
        page = self.context.new_page()
        page.on("pageerror", lambda exc: self.errors.append(f"pageerror: {exc}"))
        page.on("console", self._console)
        page.on(
            "response",
            lambda r: (
                self.bad_responses.append(f"{r.status} {r.url}")
                if r.status >= 400 and not any(e in r.url for e in self.expected)
                else None
            ),
        )
        page.add_init_script(WATCH_STATUS)
        page.goto(self.url + "/")
        page.wait_for_function("() => !document.body.classList.contains('busy')")
        return page

    def _console(self, message: Any) -> None:
        # A refused request is also a console error; the network listener judges those.
        if message.type == "error" and not message.text.startswith("Failed to load resource"):
            self.errors.append(f"console: {message.text}")

    def check_clean(self, page: Any) -> None:
        statuses = page.evaluate("window.statusTexts")
        assert statuses and all(s.strip() for s in statuses), statuses
        assert not self.errors, self.errors
        assert not self.bad_responses, self.bad_responses


@pytest.fixture(scope="module", params=list(VIEWPORTS), ids=list(VIEWPORTS))
def browser(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Browser]:
    service = fake_service(tmp_path_factory.mktemp("page-out"), threaded=True, move_s=0.02)
    width, height = VIEWPORTS[request.param]
    with serving(create_app(service)) as url, playwright_sync.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=ARGS)
        context = chromium.new_context(viewport={"width": width, "height": height})
        context.set_default_timeout(WAIT_MS)
        try:
            yield Browser(url, service, context, (width, height))
        finally:
            context.close()
            chromium.close()
            service.close()


@pytest.fixture
def b(browser: Browser) -> Iterator[Browser]:
    browser.errors.clear()
    browser.bad_responses.clear()
    browser.expected.clear()
    robot = browser.service.rig.robot
    robot.open_gripper()  # every test starts with the hand empty and the objects where they were
    robot.objects.update(_start_positions())
    yield browser


def _start_positions() -> dict[str, Any]:
    import numpy as np

    from tests.session.fakes import OBJECTS

    return {k: np.array(p, float) for k, (_, _, p) in OBJECTS.items()}


def _turns(page: Any) -> int:
    return int(page.locator("#log .turn").count())


def _start(page: Any) -> None:
    page.click("#btn-start")
    page.wait_for_function("() => document.body.dataset.state === 'environment_review'")
    page.wait_for_selector("#env-table tbody tr")


def _send(page: Any, text: str) -> None:
    page.fill("#text", text)
    page.click("#btn-send")
    page.wait_for_function("() => !document.body.classList.contains('busy')")


def _in_viewport(page: Any, selector: str, height: int) -> bool:
    box = page.locator(selector).bounding_box()
    return box is not None and box["y"] >= 0 and box["y"] + box["height"] <= height


def _collide_while_holding(robot: Any) -> None:
    """The next move with an object in the hand is blocked, as the simulator words it."""
    move = robot.move_to

    def blocked(pose: Pose, *, approach: str = "direct", speed: float = 1.0) -> None:
        if robot.held is not None:
            robot.move_to = move
            raise CollisionError(
                f"the arm was blocked by obj_blue_cube_4 (touching the held obj_red_cube_{robot.held}) "
                "(21 mm off its path) during the move to (0.636, -0.170, 0.083) m"
            )
        move(pose, approach=approach, speed=speed)

    robot.move_to = blocked


def test_a_new_user_instructs_during_the_review_and_reads_failures_in_words(b: Browser, tmp_path: Path) -> None:
    page = b.page()
    assert page.inner_text("#status-line").startswith("Press Start system")
    _start(page)
    keep_screenshot(page, tmp_path, f"review_{b.viewport[0]}.png")
    # The first thing a new user does: type the instruction while the environment is under review.
    _send(page, "put the red cube in the blue case")
    page.wait_for_selector("#steps li")
    assert page.locator("#steps li").count() == 8
    chat = page.inner_text("#log")
    assert "so I take the environment as approved" in chat
    assert "could not apply" not in chat and "cannot read" not in chat
    assert page.input_value("#text") == ""
    assert page.inner_text("#status-line").startswith("Waiting for your approval")

    # A plan that asks a question cannot be approved: the button says so, and so does the API.
    page.click("#btn-snapshot")
    page.wait_for_function("() => document.body.dataset.state === 'environment_review'")
    _send(page, "crush the cube")
    page.wait_for_selector("text=I do not understand")
    assert page.is_disabled("#btn-approve") and page.is_disabled("#btn-execute")
    sid = page.inner_text("#session-id")
    refused = httpx.post(f"{b.url}/api/sessions/{sid}/approve", timeout=10)
    assert refused.status_code == 409 and "no plan to approve" not in refused.text
    assert "the planner asks" in refused.json()["error"]

    _send(page, "put the red cube in the blue case")  # feedback on the question: now a plan
    page.wait_for_selector("#steps li")
    page.click("#btn-approve")
    page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")
    assert page.is_disabled("#btn-approve") and not page.is_disabled("#btn-execute")
    _collide_while_holding(b.service.rig.robot)
    page.click("#btn-execute")
    page.wait_for_function("() => document.body.dataset.state === 'executing'")
    page.wait_for_function("() => document.body.dataset.state !== 'executing'")
    page.wait_for_selector("#outcome:not([hidden])")
    keep_screenshot(page, tmp_path, f"failed_{b.viewport[0]}.png")

    # The failure in words: the objects by name, no body names, no predicates, no coordinates.
    visible = page.evaluate(
        "() => [...document.querySelectorAll('#log .turn')].map(t => [...t.childNodes]"
        ".filter(n => n.nodeName !== 'DETAILS').map(n => n.textContent).join(' ')).join('\\n')"
    )
    assert "blocked by the blue cube" in visible, visible
    assert not INTERNAL.search(visible), INTERNAL.search(visible)
    assert not INTERNAL.search(page.inner_text("#outcome-summary"))
    assert not INTERNAL.search(page.inner_text("#status-line"))
    # ... and the original behind "details".
    blocked = page.locator("#log .turn", has_text="blocked by the blue cube").first
    blocked.locator("details summary").click()
    assert "obj_blue_cube_4" in blocked.inner_text()
    print(visible)
    b.check_clean(page)


def test_each_button_leaves_a_chat_line(b: Browser, tmp_path: Path) -> None:
    page = b.page()

    def answered(selector: str, *, state: str | None = None) -> None:
        before = _turns(page)
        page.click(selector)
        page.wait_for_function(f"() => document.querySelectorAll('#log .turn').length > {before}")
        page.wait_for_function("() => !document.body.classList.contains('busy')")
        if state is not None:
            page.wait_for_function(f"() => document.body.dataset.state === '{state}'")

    # Nothing to approve or execute before a session, nor once the environment is approved.
    assert page.is_disabled("#btn-approve") and page.is_disabled("#btn-execute")
    answered("#btn-start", state="environment_review")
    answered("#btn-refresh")
    answered("#btn-detect")
    page.select_option("#camera", "wrist")
    answered("#btn-camera")
    assert "wrist camera" in page.inner_text("#log")
    answered("#btn-snapshot", state="environment_review")
    answered("#btn-approve", state="awaiting_instruction")
    assert page.is_disabled("#btn-approve") and page.is_disabled("#btn-execute")
    refused = httpx.post(f"{b.url}/api/sessions/{page.inner_text('#session-id')}/approve", timeout=10)
    assert refused.status_code == 409 and "cannot approve now" in refused.json()["error"], refused.text
    page.fill("#text", "put the red cube in the red case")
    answered("#btn-send", state="plan_review")
    answered("#btn-approve", state="plan_approved")
    answered("#btn-execute")
    page.wait_for_function("() => document.body.dataset.state === 'awaiting_instruction'")
    answered("#btn-reinit")
    assert "the arm is back at home" in page.inner_text("#log")

    # With a cube in the hand, re-initialising asks first, then says where the cube was put down.
    robot = b.service.rig.robot
    cube = robot.objects["3"]
    robot.move_to(Pose.at(float(cube[0]), float(cube[1]), float(cube[2])))
    assert robot.grasp()
    b.expected.append("/api/robot/reinitialise")  # the 409 that asks
    answered("#btn-reinit")
    page.wait_for_selector("text=Drop it and re-initialise")
    assert "the hand is holding" in page.inner_text("#log").lower()
    before = _turns(page)
    page.click("text=Drop it and re-initialise")
    page.wait_for_function(f"() => document.querySelectorAll('#log .turn').length > {before}")
    page.wait_for_selector("text=was put down there")
    assert not robot.gripper_state().is_grasped
    page.select_option("#sessions", index=1 if page.locator("#sessions option").count() > 1 else 0)
    answered("#btn-resume")
    keep_screenshot(page, tmp_path, f"buttons_{b.viewport[0]}.png")
    b.check_clean(page)


def test_the_input_stays_in_view_after_30_messages(b: Browser, tmp_path: Path) -> None:
    page = b.page()
    width, height = b.viewport
    _start(page)
    long = "put the red cube in the red case and then tell me a very long story about " + "cubes " * 30
    _send(page, long)  # a long instruction names the session: its title must not break the header
    page.wait_for_selector("#steps li")
    for i in range(30):
        _send(page, f"crush cube number {i}" if i % 2 else "put the red cube in the red case")
    assert _turns(page) >= 60
    for where in ("top", "bottom"):
        if where == "bottom":
            page.evaluate("window.scrollTo(0, document.body.scrollHeight)")
        for selector in ("#text", "#btn-send", "#btn-approve", "#status-line"):
            assert _in_viewport(page, selector, height), (where, selector, page.locator(selector).bounding_box())
    last, log = page.locator("#log .turn").last.bounding_box(), page.locator("#log").bounding_box()
    assert last is not None and log is not None
    assert log["y"] <= last["y"] and last["y"] + last["height"] <= log["y"] + log["height"] + 1  # the chat's end shows
    header = page.locator("header").bounding_box()
    assert header is not None
    if width >= 1400:
        assert header["height"] < 60, header  # one line: the long title does not wrap it
    title = b.service.store.session(page.inner_text("#session-id")).title
    assert "\n" not in title and len(title) <= 60 and title.startswith("put the red cube")
    keep_screenshot(page, tmp_path, f"30_messages_{width}.png", full_page=False)

    # Images open large on click and close again.
    page.wait_for_function("() => document.getElementById('view-annotated').naturalWidth > 0")
    page.click("#view-annotated")
    page.wait_for_selector("#zoom[open]")
    zoomed = page.locator("#zoom-img").bounding_box()
    assert zoomed is not None and zoomed["width"] >= min(800, width * 0.8)
    keep_screenshot(page, tmp_path, f"zoom_{width}.png", full_page=False)
    page.click("#zoom-close")
    page.wait_for_selector("#zoom:not([open])", state="attached")
    b.check_clean(page)


def test_panels_stack_on_narrow_screens_and_refresh_shows_one_run(b: Browser, tmp_path: Path) -> None:
    page = b.page()
    width, _ = b.viewport
    _start(page)
    _send(page, "put the red cube in the red case")
    page.click("#btn-approve")
    page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")
    page.click("#btn-execute")
    page.wait_for_selector("#outcome:not([hidden])")
    page.wait_for_function("() => document.body.dataset.state === 'awaiting_instruction'")
    _send(page, "crush the cube")  # a plan with no steps after the run
    page.click("#btn-refresh")
    page.wait_for_selector("text=Reloaded this session")
    # The latest plan, and nothing of the run before it.
    assert page.locator("#steps li").count() == 0 and page.locator("#outcome").is_hidden()
    vision, chat = page.locator("#vision").bounding_box(), page.locator("#chat").bounding_box()
    assert vision is not None and chat is not None
    if width <= 900:
        assert chat["y"] >= vision["y"] + vision["height"] - 1  # stacked
    else:
        assert chat["x"] >= vision["x"] + vision["width"]  # side by side
    keep_screenshot(page, tmp_path, f"refresh_{width}.png")
    b.check_clean(page)


def test_an_execution_that_ends_before_its_answer_leaves_the_page_ready(b: Browser, tmp_path: Path) -> None:
    """Execute's answer ("executing") reaches the page after the WebSocket said the run ended."""
    page = b.page()
    _start(page)
    _send(page, "put the red cube in the red case")
    page.click("#btn-approve")
    page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")
    session = b.service.session(page.inner_text("#session-id"))
    answered: list[str] = []

    def late(route: Any) -> None:
        response = route.fetch()
        answered.append(response.json()["state"])
        deadline = time.monotonic() + 60
        while session.machine.state is State.EXECUTING and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)  # the WebSocket's state message reaches the page first
        route.fulfill(response=response)

    page.route("**/execute", late)
    page.click("#btn-execute")
    page.wait_for_selector("#outcome:not([hidden])")
    page.wait_for_function("() => !document.body.classList.contains('busy')")
    assert answered == ["executing"]
    assert page.evaluate("document.body.dataset.state") == "awaiting_instruction"
    assert page.inner_text("#status-line").startswith("Type what the robot should do")
    assert not page.is_disabled("#btn-send") and page.is_disabled("#btn-execute")
    keep_screenshot(page, tmp_path, f"late_answer_{b.viewport[0]}.png")
    b.check_clean(page)
