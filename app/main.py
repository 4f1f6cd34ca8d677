"""The FastAPI application: ``app.main:app``, or ``create_app(settings)`` for another one."""

from __future__ import annotations

import asyncio
import gc
import logging
from collections.abc import AsyncIterator, Callable
from contextlib import AbstractAsyncContextManager as AsyncContextManager
from contextlib import asynccontextmanager

import anyio.to_thread
from fastapi import Depends, FastAPI

import ssp_core

from . import docs, errors, openapi
from .metrics import Metrics
from .middleware import (
    MOTION_PATHS,
    SINGLE_TASK_PATHS,
    TASK_MAX_BODY_BYTES,
    BodyLimitMiddleware,
    HeadAsGetMiddleware,
    MetricsMiddleware,
    ProblemCORSMiddleware,
    motion_max_body_bytes,
)
from .routes import (
    analyses,
    figures,
    health,
    imports,
    lowback,
    motions,
    predict,
    reference,
    reports,
    ui,
)
from .routing import JSONResponse
from .security import HEADER, ApiKeyGuard, KeyRing, require_api_key
from .settings import Settings, batch_pool_processes

log = logging.getLogger("app")


def warm_core() -> None:
    """One analysis through the core, so that the first client does not pay for it."""
    ssp_core.warm_up()


def freeze_startup_objects() -> None:
    """Keep what import and warm-up built out of every later garbage collection.

    A full (generation 2) collection walks every container object in the process: with
    the model's modules, the compiled solvers, the pydantic and OpenAPI models, about 90 ms
    here, with the GIL held, so every thread stops; under load one came every few
    seconds, and /livez waited 80–340 ms behind each. Those objects live as long as the
    process: frozen (``gc.freeze``) they are not walked again, and a full collection of
    what requests leave behind takes well under a millisecond.

    No collection first: the warm-up leaves no cyclic garbage behind (a full collection
    right after it finds none), and one would cost every start, and every test's app, as
    long as the pause it is there to prevent.
    """
    gc.freeze()


def _lifespan(warmup: Callable[[], object]) -> Callable[[FastAPI], AsyncContextManager[None]]:
    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        readiness: health.Readiness = app.state.readiness

        def start() -> None:
            warmup()
            settings: Settings = app.state.settings
            processes = batch_pool_processes(
                settings.batch_processes, settings.workers, ssp_core.parallel.usable_cpus()
            )
            if processes:  # worker processes for large batches, each warmed up
                app.state.analyzer = ssp_core.ParallelAnalyzer(
                    processes,
                    preload=["app.routes.analyses"],
                    pool=True,
                    nice=settings.batch_nice,
                )
            freeze_startup_objects()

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
            gc.unfreeze()  # what was frozen is collectable again (another app may follow)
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
    app.state.api_keys = KeyRing(settings.api_keys)
    app.state.metrics = metrics = Metrics()
    app.state.readiness = health.Readiness()
    # in-process until the lifespan starts worker processes (if batch_processes says so)
    app.state.analyzer = ssp_core.ParallelAnalyzer(1)

    errors.install(app)
    guarded = [Depends(require_api_key), Depends(errors.screen_unknown_fields)]
    app.include_router(analyses.router, dependencies=guarded)
    app.include_router(motions.router, dependencies=guarded)
    app.include_router(predict.router, dependencies=guarded)
    app.include_router(lowback.router, dependencies=guarded)
    app.include_router(imports.router, dependencies=guarded)
    app.include_router(reference.router, dependencies=guarded)
    app.include_router(figures.router, dependencies=guarded)
    app.include_router(reports.router, dependencies=guarded)
    app.include_router(health.router)
    docs.install(app)
    ui.install(app)
    app.openapi = lambda: openapi.build(app)  # type: ignore[method-assign]

    # Middleware, innermost first (each add wraps the ones before): HEAD routed as GET,
    # the body limits, then
    # the API key (refused before any body is read), then CORS (which answers preflights,
    # and puts its headers on the 401 and 413 too, so that a browser client can read
    # them), then the metrics, which see every response.
    task_bytes = min(settings.max_body_bytes, TASK_MAX_BODY_BYTES)
    app.add_middleware(HeadAsGetMiddleware)
    app.add_middleware(
        BodyLimitMiddleware,
        max_bytes=settings.max_body_bytes,
        per_path={
            **{path: task_bytes for path in SINGLE_TASK_PATHS},
            **{path: motion_max_body_bytes(settings.motion_max_frames) for path in MOTION_PATHS},
        },
        body_timeout_s=settings.body_timeout_s,
    )
    app.add_middleware(ApiKeyGuard, keys=app.state.api_keys)
    if settings.cors_origins:
        app.add_middleware(
            ProblemCORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["GET", "POST"],
            allow_headers=["Content-Type", HEADER],
        )
    app.add_middleware(MetricsMiddleware, metrics=metrics, paths=lambda: app.openapi()["paths"])
    return app


app = create_app()
