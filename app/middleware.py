"""ASGI middleware: the request body size limit and the Prometheus request metrics."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .errors import CONTENT_TOO_LARGE, ProblemError, ProblemResponse, field_error
from .metrics import Metrics


class BodyTooLarge(ProblemError):
    def __init__(self, limit: int, seen: str) -> None:
        super().__init__(
            CONTENT_TOO_LARGE,
            f"the body is {seen}; the limit is {limit} bytes",
            [field_error("", f"is {seen}", f"at most {limit} bytes")],
        )


class BodyLimitMiddleware:
    """Refuse bodies over ``max_bytes`` without reading them whole.

    A declared ``Content-Length`` over the limit is refused before the app runs; a body
    that streams past the limit (chunked, or a Content-Length that lies) is cut off at
    the first chunk that crosses it.
    """

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = Headers(scope=scope).get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > self.max_bytes:
            await self._refuse(BodyTooLarge(self.max_bytes, f"{declared} bytes"), scope, send)
            return

        received = 0
        started = False

        async def limited_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise BodyTooLarge(self.max_bytes, f"over {self.max_bytes} bytes")
            return message

        async def watched_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, limited_receive, watched_send)
        except BodyTooLarge as exc:  # raised outside a route's error handling
            if started:
                raise
            await self._refuse(exc, scope, send)

    @staticmethod
    async def _refuse(exc: BodyTooLarge, scope: Scope, send: Send) -> None:
        response = ProblemResponse(
            exc.body(scope.get("path")),
            status_code=exc.status_code,
            headers={"Connection": "close"},
        )
        await response(scope, _no_body, send)


async def _no_body() -> Message:
    return {"type": "http.disconnect"}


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
