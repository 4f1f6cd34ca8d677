"""GET /livez, /readyz and /metrics."""

from __future__ import annotations

import threading

from fastapi import APIRouter, Request, Response

from .. import schemas
from ..errors import NOT_READY, ProblemError
from ..openapi import RESPONSE_HEADERS
from ..routing import JSONResponse, Route

router = APIRouter(tags=["operations"], route_class=Route)


class Readiness:
    """``ready`` once the core has answered its first analysis (the lifespan's warm-up);
    ``settled`` once the warm-up has finished, well or not (then ``failure`` says why)."""

    def __init__(self) -> None:
        self.ready = threading.Event()
        self.settled = threading.Event()
        self.failure: str | None = None


@router.get("/livez", response_model=schemas.Status, summary="Liveness")
async def livez() -> Response:
    """200 while the process serves requests."""
    return JSONResponse({"status": "ok"})


@router.get(
    "/readyz",
    response_model=schemas.Status,
    summary="Readiness",
    responses={
        503: {
            "model": schemas.Problem,
            "description": "Still warming up (or failed to).",
            "headers": RESPONSE_HEADERS[503],
        }
    },
)
async def readyz(request: Request) -> Response:
    """200 once the core has been warmed up by one analysis at startup; 503 before."""
    readiness: Readiness = request.app.state.readiness
    if not readiness.ready.is_set():
        detail = readiness.failure or "the model is warming up"
        raise ProblemError(NOT_READY, detail, headers={"Retry-After": "1"})
    return JSONResponse({"status": "ready"})


@router.get(
    "/metrics",
    summary="Prometheus metrics",
    response_class=Response,
    responses={
        200: {
            "content": {"text/plain": {"schema": {"type": "string"}}},
            "description": "Prometheus text exposition format.",
        }
    },
)
async def metrics(request: Request) -> Response:
    """Request counts and latency histograms by route and status, analyses counted."""
    m = request.app.state.metrics
    return Response(m.exposition(), media_type=m.content_type)
