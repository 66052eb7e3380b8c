"""A small OpenAI-compatible HTTP server for tests: replays scripted chat completions.

It listens on 127.0.0.1 on a free port and answers ``POST /v1/chat/completions`` with the
next scripted :class:`Scripted` response: a reply text, an HTTP error, a delay (to make the
client time out), a body that is not JSON. With ``reject_json_schema`` it behaves like
llama-cpp-python's server, answering HTTP 500 to ``response_format`` of type
``json_schema`` while taking ``{"type": "json_object", "schema": ...}``. Every request body
is recorded for the tests to inspect.
"""

from __future__ import annotations

import json
import threading
import time
from collections import deque
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass(frozen=True)
class Scripted:
    """One planned answer."""

    content: str | None = None
    status: int = 200
    delay_s: float = 0.0
    raw_body: str | None = None
    finish_reason: str = "stop"
    error_message: str = "scripted server error"


class FakeOpenAIServer:
    """``with FakeOpenAIServer() as server: server.push(Scripted(content=...))``."""

    def __init__(self, *, reject_json_schema: bool = False, model: str = "fake-model") -> None:
        self.reject_json_schema = reject_json_schema
        self.model = model
        self.script: deque[Scripted] = deque()
        self.requests: list[dict[str, Any]] = []
        self.schema_refusals = 0
        self._lock = threading.Lock()
        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler(self))
        self._httpd.daemon_threads = True
        self._thread = threading.Thread(
            target=self._httpd.serve_forever, kwargs={"poll_interval": 0.02}, name="fake-openai", daemon=True
        )

    # ---- life cycle -------------------------------------------------------------------
    def __enter__(self) -> FakeOpenAIServer:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._httpd.shutdown()
        self._httpd.server_close()

    @property
    def base_url(self) -> str:
        host, port = self._httpd.server_address[:2]
        return f"http://{host!s}:{port}/v1"

    # ---- scripting --------------------------------------------------------------------
    def push(self, *items: Scripted | str) -> None:
        with self._lock:
            self.script.extend(Scripted(content=i) if isinstance(i, str) else i for i in items)

    def next_response(self, body: dict[str, Any]) -> Scripted:
        with self._lock:
            self.requests.append(body)
            fmt = body.get("response_format") or {}
            if self.reject_json_schema and fmt.get("type") == "json_schema":
                self.schema_refusals += 1
                return Scripted(status=500, error_message="Internal Server Error: json_schema is not supported")
            if not self.script:
                return Scripted(status=400, error_message="the fake server has no scripted response left")
            return self.script.popleft()


def _completion(server: FakeOpenAIServer, item: Scripted, body: dict[str, Any]) -> dict[str, Any]:
    prompt_chars = sum(len(json.dumps(m.get("content", ""))) for m in body.get("messages", []))
    return {
        "id": f"chatcmpl-fake-{len(server.requests)}",
        "object": "chat.completion",
        "created": int(time.time()),
        "model": server.model,
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": item.content},
                "finish_reason": item.finish_reason,
            }
        ],
        "usage": {
            "prompt_tokens": prompt_chars // 4,
            "completion_tokens": len(item.content or "") // 4,
            "total_tokens": (prompt_chars + len(item.content or "")) // 4,
        },
    }


def _handler(server: FakeOpenAIServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, format: str, *args: Any) -> None:
            return None

        def _send(self, status: int, payload: str, content_type: str = "application/json") -> None:
            data = payload.encode()
            try:
                self.send_response(status)
                self.send_header("Content-Type", content_type)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)
            except (BrokenPipeError, ConnectionResetError):
                pass  # the client gave up waiting (a simulated timeout)

        def do_GET(self) -> None:
            if self.path.rstrip("/") == "/v1/models":
                self._send(
                    200,
                    json.dumps({"object": "list", "data": [{"id": server.model, "object": "model"}]}),
                )
            else:
                self._send(404, json.dumps({"error": {"message": f"no route {self.path}"}}))

        def do_POST(self) -> None:
            length = int(self.headers.get("Content-Length", "0"))
            raw = self.rfile.read(length)
            if self.path.rstrip("/") != "/v1/chat/completions":
                self._send(404, json.dumps({"error": {"message": f"no route {self.path}"}}))
                return
            try:
                body = json.loads(raw)
            except json.JSONDecodeError:
                self._send(400, json.dumps({"error": {"message": "request body is not JSON"}}))
                return
            item = server.next_response(body)
            if item.delay_s:
                time.sleep(item.delay_s)
            if item.raw_body is not None:
                self._send(item.status, item.raw_body, "application/json")
            elif item.status != 200:
                self._send(
                    item.status,
                    json.dumps({"error": {"message": item.error_message, "type": "server_error"}}),
                )
            else:
                self._send(200, json.dumps(_completion(server, item, body)))

    return Handler
