"""Safety middleware of the web app: the request body size limit and the token check.

With a token every request must carry it (``Authorization: Bearer``, ``X-Leracs-Token``,
a ``token`` query parameter, or the cookie the page gets when opened with ``?token=``).
"""

from __future__ import annotations

import secrets
from typing import Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

TOKEN_COOKIE = "leracs_token"


class Guard:
    """Pure ASGI middleware: body size limit and token check (HTTP and WebSocket)."""

    def __init__(self, app: ASGIApp, token: str | None, max_body_bytes: int) -> None:
        self.app = app
        self.token = token
        self.max_body_bytes = max_body_bytes

    def _token_ok(self, scope: Scope) -> bool:
        if not self.token:
            return True
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}
        offered: list[str] = []
        auth = headers.get("authorization", "")
        if auth.lower().startswith("bearer "):
            offered.append(auth[7:].strip())
        if "x-leracs-token" in headers:
            offered.append(headers["x-leracs-token"])
        for part in headers.get("cookie", "").split(";"):
            name, _, value = part.strip().partition("=")
            if name == TOKEN_COOKIE:
                offered.append(value)
        query = scope.get("query_string", b"").decode("latin-1")
        for part in query.split("&"):
            name, _, value = part.partition("=")
            if name == "token":
                from urllib.parse import unquote

                offered.append(unquote(value))
        return any(secrets.compare_digest(o.encode(), self.token.encode()) for o in offered)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        if not self._token_ok(scope):
            if scope["type"] == "websocket":
                await send({"type": "websocket.close", "code": 1008, "reason": "a valid token is required"})
                return
            await _send_json(send, 401, {"error": "a valid token is required: send 'Authorization: Bearer <token>'"})
            return
        if scope["type"] == "websocket":
            await self.app(scope, receive, send)
            return
        headers = dict(scope.get("headers", []))
        length = headers.get(b"content-length")
        if length is not None:
            try:
                declared = int(length)
            except ValueError:
                await _send_json(send, 400, {"error": "bad Content-Length header"})
                return
            if declared > self.max_body_bytes:
                await _send_json(
                    send,
                    413,
                    {"error": f"request body of {declared} bytes is too large; at most {self.max_body_bytes} bytes"},
                )
                return
        # Read the whole body first (it is small by construction), so an oversized one is
        # refused before the app sees any of it, whether or not it declared its length.
        chunks: list[bytes] = []
        received = 0
        while True:
            message = await receive()
            if message["type"] != "http.request":
                await self.app(scope, _replay([message]), send)
                return
            body = message.get("body", b"")
            received += len(body)
            if received > self.max_body_bytes:
                await _send_json(
                    send, 413, {"error": f"request body is too large; at most {self.max_body_bytes} bytes"}
                )
                return
            chunks.append(body)
            if not message.get("more_body", False):
                break
        await self.app(
            scope, _replay([{"type": "http.request", "body": b"".join(chunks), "more_body": False}], receive), send
        )


def _replay(messages: list[Message], then: Receive | None = None) -> Receive:
    """A receive() that gives *messages* first, then defers to *then* (e.g. for disconnects)."""
    queue = list(messages)

    async def receive() -> Message:
        if queue:
            return queue.pop(0)
        if then is not None:
            return await then()
        return {"type": "http.disconnect"}

    return receive


async def _send_json(send: Send, status: int, body: dict[str, Any]) -> None:
    import json

    data = json.dumps(body).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(data)).encode())],
        }
    )
    await send({"type": "http.response.body", "body": data})
