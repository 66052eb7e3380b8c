"""More rows of the conversation in the page (headless Chromium driven by Playwright), with
the symbolic planner: a question the robot asks leaves nothing to approve (the button is
disabled) until a short answer fills it; Enter on the open question says how to go on, in
other words each time; an answer naming two objects fills "both"; a follow-up after an
execution refers to what was moved; and feedback that the plan already meets keeps the plan
shown, with its steps and an enabled Approve."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from leracs.planning.registry import make_planner
from leracs.session.service import SessionService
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


def _turn_texts(page: Any) -> list[str]:
    return page.eval_on_selector_all("#log .turn", "items => items.map(i => i.textContent)")  # type: ignore[no-any-return]


@contextmanager
def _page_with_a_session(
    tmp_path: Path, service: SessionService | None = None
) -> Iterator[tuple[Any, Callable[[str], None], list[str]]]:
    """The page with a session whose environment is approved; ``say(text)`` sends a message."""
    service = service or fake_service(tmp_path / "out", planner=make_planner("symbolic"))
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


def test_enter_on_an_open_question_says_how_to_go_on_in_the_page(tmp_path: Path) -> None:
    with _page_with_a_session(tmp_path) as (page, say, errors):
        say("put the cube in the red case")
        question = 'Which one do you mean by "the cube"'
        page.wait_for_selector(f"text={question}", timeout=30_000)
        page.wait_for_function("() => !document.getElementById('btn-send').disabled")
        before = len(_turn_texts(page))
        replies: list[str] = []
        for _ in range(2):
            count = len(_turn_texts(page))
            page.focus("#text")
            page.keyboard.press("Enter")  # nothing typed
            page.wait_for_function(
                f"() => document.querySelectorAll('#log .turn').length > {count} "
                "&& !document.getElementById('btn-send').disabled",
                timeout=30_000,
            )
            added = _turn_texts(page)[count:]
            replies.append(next((t for t in added if "red cube (marker 3)" in t), " / ".join(added)))
        assert len(set(replies)) == 2, replies  # never the same line again
        assert all("red cube (marker 3)" in r and "blue cube (marker 4)" in r for r in replies), replies
        assert not any("the planner asks" in t for t in _turn_texts(page)[before:])
        assert page.is_disabled("#btn-approve")

        say("the blue one")
        page.wait_for_function(
            "() => [...document.querySelectorAll('#steps li')].some(li => li.textContent.includes('pick(\"4\")'))",
            timeout=30_000,
        )
        assert errors == []


def test_an_answer_naming_both_objects_fills_the_question_in_the_page(tmp_path: Path) -> None:
    from tests.session.tables import table_service

    service = table_service(tmp_path / "out", "complex", make_planner("symbolic"))
    with _page_with_a_session(tmp_path, service) as (page, say, errors):
        say("Put both long pieces into the blue box")
        page.wait_for_selector('text=What does "both" refer to?', timeout=30_000)
        say("I mean the yellow rectangle and the green rectangle")
        page.wait_for_function(
            "() => document.querySelectorAll('#steps li').length > 0 "
            "&& !document.getElementById('btn-approve').disabled",
            timeout=30_000,
        )
        assert not any("I did not understand" in t for t in _turn_texts(page))
        steps = "\n".join(_steps(page))
        assert 'pick("0")' in steps and 'pick("5")' in steps  # the yellow and the green rectangle
        page.click("#btn-approve")
        page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")
        assert errors == []


def test_a_follow_up_after_execution_refers_to_what_was_moved_in_the_page(tmp_path: Path) -> None:
    with _page_with_a_session(tmp_path) as (page, say, errors):
        say("Put the red cube in the blue case")
        page.wait_for_selector("#steps li", timeout=30_000)
        page.click("#btn-approve")
        page.wait_for_function("() => document.body.dataset.state === 'plan_approved'")
        page.click("#btn-execute")
        page.wait_for_selector("#outcome:not([hidden])", timeout=120_000)
        assert page.inner_text("#outcome-summary").startswith("Goal reached")
        page.wait_for_function("() => document.body.dataset.state === 'awaiting_instruction'", timeout=30_000)

        say("now give it to me")
        page.wait_for_function(
            "() => [...document.querySelectorAll('#steps li')].some(li => li.textContent.includes('hand_over'))",
            timeout=30_000,
        )
        steps = "\n".join(_steps(page))
        assert 'pick("3")' in steps and 'pick("4")' not in steps  # "it" is the red cube just moved
        assert not any('What does "it" refer to' in t for t in _turn_texts(page))
        assert page.is_enabled("#btn-approve")
        assert errors == []
