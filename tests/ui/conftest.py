from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from leracs.session.service import SessionService
from leracs.ui.web.app import create_app
from tests.session.conftest import fake_service


@pytest.fixture
def fake(tmp_path: Path) -> Iterator[SessionService]:
    svc = fake_service(tmp_path / "out", threaded=True, move_s=0.002)
    yield svc
    svc.close()


@pytest.fixture
def client(fake: SessionService) -> Iterator[TestClient]:
    with TestClient(create_app(fake)) as c:
        yield c
