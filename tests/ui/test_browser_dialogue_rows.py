"""More rows of the conversation in the page (headless Chromium driven by Playwright), with
the symbolic planner: a question the robot asks leaves nothing to approve (the button is
disabled) until a short answer fills it, and feedback that the plan already meets keeps the
plan shown, with its steps and an enabled Approve."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from leracs.planning.registry import make_planner
from leracs.ui.web.app import create_app
from tests.session.conftest import fake_service
from tests.ui.server import serving
from tests.ui.test_browser import ARGS, CHROMIUM

pytestmark = [
    pytest.mark.skipif(
        not CHROMIUM.exists(), reason="needs Debian's chromium at /usr/bin/chromium (apt-get install chromium)"
    ),
]
playwright_sync = pytest.importorskip(
    "playwright.sync_api", reason="needs the playwright package (pip install playwright)"
)


def _steps(page: Any) -> list[str]:
    return page.eval_on_selector_all("#steps li", "items => items.map(i => i.textContent)")  # type: ignore[no-any-return]


@contextmanager
def _page_with_a_session(tmp_path: Path) -> Iterator[tuple[Any, Callable[[str], None], list[str]]]:
    """The page with a session whose environment is approved; ``say(text)`` sends a message."""
    service = fake_service(tmp_path / "out", planner=make_planner("symbolic"))
    with serving(create_app(service)) as url, playwright_sync.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path / "profile"), executable_path=str(CHROMIUM), headless=True, args=ARGS
        )
        try:
            page = context.new_page()
            errors: list[str] = []
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.goto(url + "/")
            page.click("#btn-start")
            page.wait_for_function("() => document.body.dataset.state === 'environment_review'", timeout=30_000)
            page.wait_for_selector("#env-table tbody tr")
            page.click("#btn-approve")
            page.wait_for_function("() => document.body.dataset.state === 'awaiting_instruction'")

            def say(text: str) -> None:
                page.fill("#text", text)
                page.click("#btn-send")

            yield page, say, errors
        finally:
            context.close()
            service.close()


def test_a_question_disables_approve_until_an_answer_fills_it(tmp_path: Path) -> None:
    with _page_with_a_session(tmp_path) as (page, say, errors):
        say("put the cube in the red case")
        page.wait_for_selector('text=Which one do you mean by "the cube"', timeout=30_000)
        page.wait_for_function("() => document.body.dataset.state === 'plan_review'")
        page.wait_for_function("() => document.getElementById('btn-approve').disabled")
        assert _steps(page) == []

        say("the blue one")  # the answer fills the open slot: no restatement needed
        page.wait_for_function(
            "() => [...document.querySelectorAll('#steps li')].some(li => li.textContent.includes('pick(\"4\")'))",
            timeout=30_000,
        )
        steps = _steps(page)
        assert any('place("2")' in s for s in steps) and not any('pick("3")' in s for s in steps)
        page.wait_for_function("() => !document.getElementById('btn-approve').disabled")
        page.click("#btn-approve")
        page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")
        assert errors == []


def test_feedback_the_plan_already_meets_keeps_it_in_the_page(tmp_path: Path) -> None:
    with _page_with_a_session(tmp_path) as (page, say, errors):
        say("Stack the two cubes")
        page.wait_for_selector("#steps li", timeout=30_000)
        steps = _steps(page)
        assert any('place("4")' in s for s in steps)  # the red cube (3) goes onto the blue cube (4)

        say("red on top")
        page.wait_for_selector("text=The plan already does that", timeout=30_000)
        assert page.locator("text=Where should the object go").count() == 0
        assert _steps(page) == steps
        assert page.is_enabled("#btn-approve")
        page.click("#btn-approve")
        page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")
        assert errors == []
