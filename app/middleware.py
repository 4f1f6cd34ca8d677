"""ASGI middleware: HEAD as GET, the request body size limit and the Prometheus request
metrics."""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable, Iterable, Mapping

from starlette.datastructures import Headers
from starlette.middleware.cors import CORSMiddleware
from starlette.responses import Response
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .errors import (
    BODY_TIMEOUT,
    CONTENT_TOO_LARGE,
    QUERY_TOO_LONG,
    ProblemError,
    ProblemResponse,
    field_error,
    http_problem,
)
from .metrics import Metrics


class BodyTooLarge(ProblemError):
    def __init__(self, limit: int, seen: str) -> None:
        super().__init__(
            CONTENT_TOO_LARGE,
            f"the body is {seen}; the limit is {limit} bytes",
            [field_error("", f"is {seen}", f"at most {limit} bytes")],
            # the rest of the body is not read: the connection cannot carry another request
            headers={"Connection": "close"},
        )


class BodyTimeout(ProblemError):
    def __init__(self, timeout_s: float) -> None:
        super().__init__(
            BODY_TIMEOUT,
            f"no part of the body arrived for {timeout_s:g} s; send the whole body at once",
            [field_error("", f"stopped arriving for {timeout_s:g} s", "the whole body")],
            headers={"Connection": "close"},  # the rest of the body is not awaited
        )


class QueryTooLong(ProblemError):
    def __init__(self, limit: int, seen: int) -> None:
        super().__init__(
            QUERY_TOO_LONG,
            f"the query string is {seen} bytes; the limit is {limit} bytes",
            [field_error(None, f"is {seen} bytes", f"at most {limit} bytes", parameter="")],
        )


# One task is a few hundred bytes (every field of it is bounded); its endpoints take at
# most this much, so that a body stuffed with unknown fields or long numbers is refused
# unread instead of costing the event loop seconds of validation errors. The batch
# endpoint keeps the service's whole limit (max_body_bytes).
TASK_MAX_BODY_BYTES = 64 * 1024
SINGLE_TASK_PATHS = (
    "/v1/analyses",
    "/v1/analyses:max-load",
    "/v1/lowback/l4l5",
    "/v1/figures/posture",
    "/v1/motions:predict",  # a lift's end conditions: a task's size (docs/model.md §18)
    "/v1/reports",
    "/v1/ui/analysis",  # the analyst page's own (app/routes/ui.py VIEW_PATH)
)
# A motion's frame (a posture or 12 landmarks, hand loads and held masses, as a client
# writes them) is a few hundred bytes; the body limit of POST /v1/motions is this much a
# frame of the service's frame limit, plus a task's allowance for the rest.
MOTION_PATH = "/v1/motions"
MOTION_PATHS = (MOTION_PATH, "/v1/figures/motion")
MOTION_FRAME_BYTES = 1024


def motion_max_body_bytes(max_frames: int) -> int:
    """The body limit of POST /v1/motions for a limit of ``max_frames`` frames, bytes."""
    return max_frames * MOTION_FRAME_BYTES + TASK_MAX_BODY_BYTES


# The longest query any operation needs is `fields` naming every path of an analysis,
# about 5 KiB URL-encoded; a longer one is refused before it is parsed (a long list of
# bad paths would otherwise be answered by an as long list of errors).
QUERY_MAX_BYTES = 16 * 1024


class HeadAsGetMiddleware:
    """HEAD answered wherever GET is (RFC 9110 §9.3.2: the same status and headers, no
    body), for uptime checkers and caches that probe with it: FastAPI routes a GET
    operation for GET alone, so HEAD got a 405. The request is routed as GET and the
    body dropped here (the server, which knows the request was HEAD, sends none either);
    the schema keeps its GET operations only."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] != "HEAD":
            await self.app(scope, receive, send)
            return

        async def headers_only(message: Message) -> None:
            if message["type"] == "http.response.body":
                message = {**message, "body": b""}
            await send(message)

        await self.app({**scope, "method": "GET"}, receive, headers_only)


class BodyLimitMiddleware:
    """Refuse bodies over ``max_bytes`` (``per_path`` has smaller limits for some paths)
    without reading them whole, and query strings over ``max_query_bytes`` (a 414).

    A declared ``Content-Length`` over the limit is refused before the app runs; a body
    that streams past the limit (chunked, or a Content-Length that lies) is cut off at
    the first chunk that crosses it. A body whose next part does not arrive within
    ``body_timeout_s`` (a client that stopped mid-body) is a 408, its connection closed.
    (A request whose head never completes does not reach the app: the server, or a proxy
    in front of it, must time that out.)
    """

    def __init__(
        self,
        app: ASGIApp,
        max_bytes: int,
        per_path: Mapping[str, int] | None = None,
        max_query_bytes: int = QUERY_MAX_BYTES,
        body_timeout_s: float = 30.0,
    ) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.per_path = dict(per_path or {})
        self.max_query_bytes = max_query_bytes
        self.body_timeout_s = body_timeout_s

    def limit(self, scope: Scope) -> int:
        path: str = scope["path"]
        root = scope.get("root_path", "")
        if root and path.startswith(root):
            path = path[len(root) :]
        return self.per_path.get(path, self.max_bytes)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        query = len(scope.get("query_string", b""))
        if query > self.max_query_bytes:
            await self._refuse(QueryTooLong(self.max_query_bytes, query), scope, send)
            return
        limit = self.limit(scope)
        declared = Headers(scope=scope).get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > limit:
            await self._refuse(BodyTooLarge(limit, f"{declared} bytes"), scope, send)
            return

        received = 0
        started = False
        body_done = False

        async def limited_receive() -> Message:
            nonlocal received, body_done
            if body_done:  # (waiting for a disconnect: no time limit)
                return await receive()
            try:  # (a timeout scope, not wait_for: no task made for each receive)
                async with asyncio.timeout(self.body_timeout_s):
                    message = await receive()
            except TimeoutError:
                raise BodyTimeout(self.body_timeout_s) from None
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    raise BodyTooLarge(limit, f"over {limit} bytes")
                body_done = not message.get("more_body", False)
            else:
                body_done = True
            return message

        async def watched_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, limited_receive, watched_send)
        except (BodyTooLarge, BodyTimeout) as exc:  # raised outside a route's error handling
            if started:
                raise
            await self._refuse(exc, scope, send)

    @staticmethod
    async def _refuse(exc: ProblemError, scope: Scope, send: Send) -> None:
        # the body is not read; the connection closes after the answer (it cannot carry
        # another request behind an unread body)
        response = ProblemResponse(
            exc.body(scope.get("path")),
            status_code=exc.status_code,
            headers={**(exc.headers or {}), "Connection": "close"},
        )
        await response(scope, _no_body, send)


async def _no_body() -> Message:
    return {"type": "http.disconnect"}


class ProblemCORSMiddleware(CORSMiddleware):
    """Starlette's CORS, with a refused preflight answered as a problem like every error.

    (Starlette answers it in plain text; the browser enforces CORS either way, but a
    client reading the answer gets the same kind of body as from any other error.)
    """

    def preflight_response(self, request_headers: Headers) -> Response:
        response = super().preflight_response(request_headers)
        if response.status_code < 400:
            return response
        detail = bytes(response.body).decode("utf-8", "replace")  # "Disallowed CORS origin, …"
        headers = {
            k: v
            for k, v in response.headers.items()
            if k.lower() not in ("content-length", "content-type")
        }
        return ProblemResponse(
            http_problem(response.status_code, detail),
            status_code=response.status_code,
            headers=headers,
        )


class MetricsMiddleware:
    """Count requests and time them, by method, route template and status."""

    def __init__(self, app: ASGIApp, metrics: Metrics, paths: Callable[[], Iterable[str]]) -> None:
        self.app = app
        self.metrics = metrics
        self._paths = paths
        self._known: frozenset[str] | None = None

    def _route_label(self, scope: Scope) -> str:
        path = getattr(scope.get("route"), "path", None)
        if path:
            return str(path)
        # not routed (refused before routing, or no such path): the path if it is one of
        # the API's (none has parameters), so that the label set stays bounded
        if self._known is None:
            self._known = frozenset(self._paths())
        return scope["path"] if scope["path"] in self._known else "unmatched"

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        status = 500
        start = time.perf_counter()

        async def timed_send(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
            await send(message)

        try:
            await self.app(scope, receive, timed_send)
        finally:
            self.metrics.observe_request(
                scope["method"], self._route_label(scope), status, time.perf_counter() - start
            )
