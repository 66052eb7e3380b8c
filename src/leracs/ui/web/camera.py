"""Camera routes: the live image, the MJPEG live stream and the snapshot camera switch.

``GET /api/camera/stream.mjpg?camera=front&fps=15`` is a ``multipart/x-mixed-replace``
stream of JPEG frames (an ``<img>`` shows it). While the rig is idle each frame is
rendered (simulator) or grabbed (real camera) on the rig's thread; during an execution
the frames come from the execution's recorder, so the stream shows the arm moving.
``frames=N`` ends the stream after N frames (for scripts and tests).
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import AsyncIterator
from typing import Any

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response, StreamingResponse
from pydantic import BaseModel, ConfigDict, Field

from leracs.session.live import LiveView, jpeg_bytes
from leracs.session.service import SessionService

BOUNDARY = "leracs-frame"


class CameraBody(BaseModel):
    model_config = ConfigDict(extra="forbid")

    camera: str = Field(min_length=1, max_length=64, description="camera name or device index")


class CameraResponse(BaseModel):
    camera: str
    cameras: list[str]


def live_view(service: SessionService) -> LiveView:
    host = service.host
    return LiveView(service.rig, host.frames, host.submit, lambda: host.busy)


def camera_router(service: SessionService, errors: dict[int | str, dict[str, Any]]) -> APIRouter:
    router = APIRouter()
    view = live_view(service)

    @router.get("/api/camera/live.png", responses={200: {"content": {"image/png": {}}}})
    def live() -> Response:
        """The present camera image (during an execution: the latest one, after each step)."""
        return Response(service.live_png(), media_type="image/png", headers={"Cache-Control": "no-store"})

    @router.get(
        "/api/camera/stream.mjpg",
        responses={**errors, 200: {"content": {f"multipart/x-mixed-replace; boundary={BOUNDARY}": {}}}},
    )
    async def stream(
        request: Request,
        camera: str | None = Query(default=None, max_length=64, description="default: front where the rig has it"),
        fps: float = Query(default=15.0, gt=0, le=30, description="most frames per second"),
        frames: int = Query(default=0, ge=0, le=100_000, description="stop after this many frames (0: never)"),
    ) -> StreamingResponse:
        """MJPEG live view of *camera*: frames as they are rendered, at most *fps* per second."""
        name = view.check_camera(camera)
        period_s = 1.0 / fps

        async def body() -> AsyncIterator[bytes]:
            seq, sent = 0, 0
            while not frames or sent < frames:
                started = time.monotonic()
                frame = await asyncio.to_thread(view.next_frame, name, seq, period_s)
                if await request.is_disconnected():
                    return
                if frame is not None:
                    seq = frame.seq
                    jpeg = await asyncio.to_thread(jpeg_bytes, frame.image)
                    head = f"--{BOUNDARY}\r\nContent-Type: image/jpeg\r\nContent-Length: {len(jpeg)}\r\n\r\n"
                    yield head.encode() + jpeg + b"\r\n"
                    sent += 1
                await asyncio.sleep(max(0.0, period_s - (time.monotonic() - started)))

        return StreamingResponse(
            body(),
            media_type=f"multipart/x-mixed-replace; boundary={BOUNDARY}",
            headers={"Cache-Control": "no-store", "X-Camera": name},
        )

    @router.post("/api/camera", response_model=CameraResponse, responses=errors)
    def change_camera(body: CameraBody) -> CameraResponse:
        """Change the camera snapshots are taken with (the thesis's "change camera index")."""
        chosen = service.set_camera(body.camera)
        return CameraResponse(camera=chosen, cameras=list(service.rig.cameras))

    return router
