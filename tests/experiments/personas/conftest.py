"""Fixtures of the persona-experiment tests: personas, scripted persona replies, fast sessions."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from leracs.experiments.personas.models import Persona, PersonaCategory
from leracs.experiments.personas.profiles import profile_personas
from tests.planning.fake_openai_server import FakeOpenAIServer

#: Ratings a persona gives in the thesis's own example (App. 6.2.2): usefulness 1.8, satisfaction 1.5.
THESIS_RATINGS_REPLY = """Here are my initial ratings using the Van der Laan Acceptance Scale:

- Useful: +2
- Pleasant: +1
- Bad: -2
- Nice: +1
- Effective: +2
- Irritating: -2
- Assisting: +2
- Undesirable: -2
- Raising Alertness: +1

I am ready for the next instructions."""

#: All nine at +2 (mirrored items count -2): usefulness (2-2+2+2+2)/5 = 1.2, satisfaction (2+2-2-2)/4 = 0.
ALL_PLUS_TWO_REPLY = "\n".join(
    f"{a}: +2"
    for a in ("Useful", "Pleasant", "Bad", "Nice", "Effective", "Irritating", "Assisting", "Undesirable",
              "Raising alertness")
)


@pytest.fixture
def five_personas() -> list[Persona]:
    return profile_personas(5)


@pytest.fixture
def expert() -> Persona:
    return next(p for p in profile_personas(5) if p.category is PersonaCategory.TECHNICIAN_EXPERT)


@pytest.fixture
def server() -> Iterator[FakeOpenAIServer]:
    with FakeOpenAIServer() as running:
        yield running


@pytest.fixture(autouse=True)
def _no_model_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("OPENAI_BASE_URL", "OPENAI_API_KEY", "LERACS_MODEL"):
        monkeypatch.delenv(name, raising=False)
