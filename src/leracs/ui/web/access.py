"""The access log of ``leracs serve``: one line per HTTP request, on the ``leracs.ui.web.access`` logger.

``GET /api/sessions 200 3.1 ms`` at INFO (shown with ``-v``); 4xx and 5xx answers at
WARNING, so they show without ``-v`` as well. Query strings are left out (they may carry
the token). WebSocket connections are logged when they open.
"""

from __future__ import annotations

import logging
import time

from starlette.types import ASGIApp, Message, Receive, Scope, Send

log = logging.getLogger(__name__)


class AccessLog:
    """ASGI middleware writing one log line per request."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "websocket":
            log.info("WS %s", scope.get("path", ""))
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = time.perf_counter()
        status = 500

        async def sending(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = int(message["status"])
                level = logging.WARNING if status >= 400 else logging.INFO
                if log.isEnabledFor(level):
                    took_ms = (time.perf_counter() - started) * 1e3
                    log.log(level, "%s %s %d %.1f ms", scope.get("method", ""), scope.get("path", ""), status, took_ms)
            await send(message)

        try:
            await self.app(scope, receive, sending)
        except Exception:
            log.error("%s %s failed with an exception", scope.get("method", ""), scope.get("path", ""))
            raise
