"""Property-based fuzzing of the OpenAPI document (schemathesis): no request gets a 5xx."""

from pathlib import Path

import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from leracs.ui.web.app import create_app
from tests.session.conftest import fake_service

EXAMPLES_PER_OPERATION = 8


def test_no_request_gets_a_server_error(tmp_path: Path) -> None:
    service = fake_service(tmp_path, threaded=True)
    session = service.create_session(session_id="fuzz")  # an id that exists, so examples get past 404
    session.snapshot()
    schema = schemathesis.openapi.from_asgi("/openapi.json", create_app(service))
    operations = [result.ok() for result in schema.get_all_operations()]
    assert len(operations) >= 15
    # The MJPEG stream never ends unless asked to (frames=N): tests/ui/test_stream.py covers it.
    operations = [op for op in operations if not op.path.endswith("/stream.mjpg")]
    failures: list[str] = []
    for operation in operations:

        @given(case=operation.as_strategy(), known=st.booleans())
        @settings(
            max_examples=EXAMPLES_PER_OPERATION, deadline=None, database=None, suppress_health_check=list(HealthCheck)
        )
        def fuzz(case, known: bool) -> None:  # type: ignore[no-untyped-def]
            if known and case.path_parameters and "session_id" in case.path_parameters:
                case.path_parameters["session_id"] = "fuzz"
            response = case.call()
            if response.status_code >= 500:
                failures.append(f"{case.method} {case.formatted_path} -> {response.status_code}: {response.text[:200]}")

        fuzz()
    service.close()
    assert not failures, "\n".join(failures)
