from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from leracs.planning.registry import Planner
from leracs.session.service import ServiceConfig, SessionService
from tests.session.fakes import FakeInterpreter, FakePlanner, FakeRig


def fake_service(
    root: Path, *, threaded: bool = False, move_s: float = 0.0, planner: FakePlanner | Planner | None = None
) -> SessionService:
    chosen = planner or FakePlanner()
    return SessionService(
        ServiceConfig(root=root, threaded=threaded, planner="fake"),
        rig=FakeRig(move_s=move_s),
        planner_factory=lambda name: chosen,
        interpreter=FakeInterpreter(),
    )


@pytest.fixture
def service(tmp_path: Path) -> Iterator[SessionService]:
    svc = fake_service(tmp_path / "out")
    yield svc
    svc.close()
