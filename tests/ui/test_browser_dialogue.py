"""The conversation in the page (headless Chromium driven by Playwright), with the symbolic
planner: a correction edits the plan shown, and a question plus a negation keeps a plan to
approve (the API test pins that a plan that only asks cannot be approved)."""

from __future__ import annotations

from pathlib import Path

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


def _steps(page: object) -> list[str]:
    return page.eval_on_selector_all("#steps li", "items => items.map(i => i.textContent)")  # type: ignore[attr-defined, no-any-return]


def test_the_page_corrects_the_plan_and_keeps_it_approvable(tmp_path: Path) -> None:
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
            page.click("#btn-approve")  # the environment is right
            page.wait_for_function("() => document.body.dataset.state === 'awaiting_instruction'")
            page.fill("#text", "Put the red cube in the red case")
            page.click("#btn-send")
            page.wait_for_selector("#steps li", timeout=30_000)
            assert any('place("2")' in s for s in _steps(page))

            # the correction row: the plan shown is edited, not dropped
            page.fill("#text", "No, into the blue case")
            page.click("#btn-send")
            page.wait_for_selector("text=Changed: now put the red cube into the blue case", timeout=30_000)
            page.wait_for_function(
                "() => [...document.querySelectorAll('#steps li')].some(li => li.textContent.includes('place(\"1\")'))"
            )
            assert not any('place("2")' in s for s in _steps(page))
            assert page.is_enabled("#btn-approve")

            # a question plus a negation: the plan stays, with its steps, and Approve works
            steps = len(_steps(page))
            page.fill("#text", "Why does the red cube go into the blue case? Don't put it in the blue case.")
            page.click("#btn-send")
            page.wait_for_selector("text=Where should it go instead of the blue case", timeout=30_000)
            assert len(_steps(page)) == steps and page.is_enabled("#btn-approve")
            page.click("#btn-approve")
            page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")

            assert errors == []
        finally:
            context.close()
            service.close()
