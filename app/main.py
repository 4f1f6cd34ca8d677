"""The FastAPI application: ``app.main:app``, or ``create_app(settings)`` for another one."""

from __future__ import annotations

import asyncio
import logging
from collections.abc import AsyncIterator, Callable
from contextlib import AbstractAsyncContextManager as AsyncContextManager
from contextlib import asynccontextmanager

import anyio.to_thread
from fastapi import Depends, FastAPI
from fastapi.middleware.cors import CORSMiddleware

import ssp_core

from . import docs, errors, openapi
from .metrics import Metrics
from .middleware import BodyLimitMiddleware, MetricsMiddleware
from .routes import analyses, health, lowback, reference
from .routing import JSONResponse
from .security import HEADER, require_api_key
from .settings import Settings

log = logging.getLogger("app")


def warm_core() -> None:
    """One analysis through the core, so that the first client does not pay for it."""
    ssp_core.warm_up()


def _lifespan(warmup: Callable[[], object]) -> Callable[[FastAPI], AsyncContextManager[None]]:
    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        readiness: health.Readiness = app.state.readiness

        def start() -> None:
            warmup()
            processes = app.state.settings.batch_processes
            if processes != 1:  # worker processes for large batches, each warmed up
                app.state.analyzer = ssp_core.ParallelAnalyzer(processes or None)

        async def warm() -> None:
            try:
                await anyio.to_thread.run_sync(start, abandon_on_cancel=True)
            except Exception:
                log.exception("warm-up failed; /readyz stays 503")
                readiness.failure = "the warm-up analysis failed; see the service log"
            else:
                readiness.ready.set()
                log.info("core warmed up; ready")
            finally:
                readiness.settled.set()

        task = asyncio.create_task(warm())
        try:
            yield
        finally:
            readiness.ready.clear()
            # let a warm-up in progress finish (it takes well under a second): a thread
            # abandoned inside the solver aborts the interpreter at exit
            await asyncio.wait([task], timeout=30)
            task.cancel()
            await anyio.to_thread.run_sync(app.state.analyzer.close)

    return lifespan


def create_app(
    settings: Settings | None = None, *, warmup: Callable[[], object] = warm_core
) -> FastAPI:
    """A new application; ``warmup`` runs once in the background at startup."""
    settings = settings or Settings()
    app = FastAPI(
        title=openapi.TITLE,
        version=openapi.API_VERSION,
        description=openapi.DESCRIPTION,
        openapi_tags=openapi.TAGS,
        docs_url=None,
        redoc_url=None,
        lifespan=_lifespan(warmup),
        generate_unique_id_function=openapi.operation_id,
        default_response_class=JSONResponse,
    )
    app.state.settings = settings
    app.state.metrics = metrics = Metrics()
    app.state.readiness = health.Readiness()
    # in-process until the lifespan starts worker processes (if batch_processes says so)
    app.state.analyzer = ssp_core.ParallelAnalyzer(1)

    errors.install(app)
    guarded = [Depends(require_api_key)]
    app.include_router(analyses.router, dependencies=guarded)
    app.include_router(lowback.router, dependencies=guarded)
    app.include_router(reference.router, dependencies=guarded)
    app.include_router(health.router)
    docs.install(app)
    app.openapi = lambda: openapi.build(app)  # type: ignore[method-assign]

    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["GET", "POST"],
            allow_headers=["Content-Type", HEADER],
        )
    app.add_middleware(BodyLimitMiddleware, max_bytes=settings.max_body_bytes)
    app.add_middleware(MetricsMiddleware, metrics=metrics, paths=lambda: app.openapi()["paths"])
    return app


app = create_app()
