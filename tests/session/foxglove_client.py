"""A Foxglove WebSocket client in a thread: subscribes to every channel and counts messages (test helper)."""

from __future__ import annotations

import asyncio
import collections
import json
import struct
import threading
from typing import Any

import websockets

#: The Foxglove SDK's server speaks foxglove.sdk.v1; older servers foxglove.websocket.v1.
SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 0x01  # binary opcode: uint32 subscription id, uint64 timestamp ns, payload


class LiveClient:
    """Connects to *url*, waits for *channels* advertised channels, subscribes to them all."""

    def __init__(self, url: str, channels: int = 7) -> None:
        self.url, self.wanted = url, channels
        self.topics: dict[int, str] = {}  # subscription id -> topic
        self.counts: collections.Counter[str] = collections.Counter()
        self.payloads: dict[str, bytes] = {}  # topic -> the latest payload
        self.subprotocol: str | None = None
        self.error: BaseException | None = None
        self.ready = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as exc:
            self.error = exc
            self.ready.set()

    async def _main(self) -> None:
        async with websockets.connect(self.url, subprotocols=SUBPROTOCOLS, open_timeout=10) as ws:  # type: ignore[arg-type]
            self.subprotocol = ws.subprotocol
            advertised: dict[int, str] = {}
            while len(advertised) < self.wanted:
                message = await asyncio.wait_for(ws.recv(), 10)
                if isinstance(message, str):
                    body: dict[str, Any] = json.loads(message)
                    if body.get("op") == "advertise":
                        advertised.update({c["id"]: c["topic"] for c in body["channels"]})
            subscriptions = [{"id": i, "channelId": cid} for i, cid in enumerate(sorted(advertised))]
            self.topics = {s["id"]: advertised[s["channelId"]] for s in subscriptions}
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            self.ready.set()
            while not self._stop.is_set():
                try:
                    message = await asyncio.wait_for(ws.recv(), 0.2)
                except TimeoutError:
                    continue
                if isinstance(message, bytes) and message[0] == MESSAGE_DATA:
                    (subscription,) = struct.unpack_from("<I", message, 1)
                    topic = self.topics[subscription]
                    self.counts[topic] += 1
                    self.payloads[topic] = message[13:]

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10)
