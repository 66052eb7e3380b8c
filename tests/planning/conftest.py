"""Shared fixtures of the LLM-planning tests: the fake OpenAI server, thesis files, scenes."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from leracs.scene.environment import Environment, table_environment
from leracs.scene.settings import make_layout
from tests.planning.fake_openai_server import FakeOpenAIServer

HERE = Path(__file__).resolve().parent
THESIS = HERE.parent / "scene" / "fixtures"
REPLIES = HERE / "replies"
GOLDEN = HERE / "golden"


def thesis(name: str) -> str:
    return (THESIS / name).read_text(encoding="utf-8")


def recorded(name: str) -> str:
    return (REPLIES / name).read_text(encoding="utf-8")


def setting_environment(setting: str = "complex") -> Environment:
    """Every object of the setting on the table (what the simulator reports at rest)."""
    return table_environment([s.entity for s in make_layout(setting, 0).objects])


@pytest.fixture
def server() -> Iterator[FakeOpenAIServer]:
    with FakeOpenAIServer() as running:
        yield running


@pytest.fixture
def llama_like_server() -> Iterator[FakeOpenAIServer]:
    """A server that, like llama-cpp-python's, answers HTTP 500 to json_schema output."""
    with FakeOpenAIServer(reject_json_schema=True) as running:
        yield running


@pytest.fixture(autouse=True)
def _no_model_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """Tests never see the developer's own OPENAI_* / LERACS_MODEL settings."""
    for name in ("OPENAI_BASE_URL", "OPENAI_API_KEY", "LERACS_MODEL"):
        monkeypatch.delenv(name, raising=False)
