"""Every error as RFC 9457 ``application/problem+json``.

A problem names each bad field by a JSON pointer (RFC 6901) into the request body and
says what is accepted there, so a caller can fix the request without reading code. The
entries are the core's field errors (:mod:`ssp_core.validation` turns pydantic's errors
into them, for Python callers and HTTP alike); this module only wraps them in problems.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from http import HTTPStatus
from typing import Any

import orjson
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import Response

from ssp_core import InvalidInput
from ssp_core.validation import (
    MAX_FIELD_ERRORS,
    fmt,
    is_model,
    message,
    pydantic_errors,
    unknown_field_errors,
)

log = logging.getLogger("app.errors")

PROBLEM_MEDIA_TYPE = "application/problem+json"


@dataclass(frozen=True, slots=True)
class ProblemType:
    """One kind of problem: its ``type`` URI, its ``title`` and its HTTP status."""

    slug: str
    title: str
    status: int

    @property
    def uri(self) -> str:
        return f"urn:ssp:problem:{self.slug}"


INVALID_JSON = ProblemType("invalid-json", "The body is not well-formed JSON", 400)
INVALID_ENCODING = ProblemType("invalid-encoding", "The body is not valid UTF-8", 400)
UNAUTHORIZED = ProblemType("unauthorized", "A valid API key is required", 401)
BODY_TIMEOUT = ProblemType("body-timeout", "The body did not arrive in time", 408)
CONTENT_TOO_LARGE = ProblemType("content-too-large", "The body is too large", 413)
BATCH_TOO_LARGE = ProblemType("batch-too-large", "The batch has too many items", 413)
MOTION_TOO_LARGE = ProblemType("motion-too-large", "The motion has too many frames", 413)
NOT_ACCEPTABLE = ProblemType(
    "not-acceptable", "No media type the operation answers is acceptable", 406
)
QUERY_TOO_LONG = ProblemType("query-too-long", "The query string is too long", 414)
UNSUPPORTED_MEDIA_TYPE = ProblemType(
    "unsupported-media-type", "The body's media type is not accepted", 415
)
VALIDATION = ProblemType("validation-error", "The request failed validation", 422)
INVALID_TASK = ProblemType("invalid-task", "The task cannot be analysed", 422)
INTERNAL = ProblemType("internal-error", "Internal server error", 500)
TIMEOUT = ProblemType("computation-timeout", "The computation took too long", 503)
NOT_READY = ProblemType("not-ready", "The service is not ready yet", 503)

PROBLEM_TYPES: tuple[ProblemType, ...] = (
    INVALID_JSON,
    INVALID_ENCODING,
    UNAUTHORIZED,
    NOT_ACCEPTABLE,
    BODY_TIMEOUT,
    CONTENT_TOO_LARGE,
    BATCH_TOO_LARGE,
    MOTION_TOO_LARGE,
    QUERY_TOO_LONG,
    UNSUPPORTED_MEDIA_TYPE,
    VALIDATION,
    INVALID_TASK,
    INTERNAL,
    TIMEOUT,
    NOT_READY,
)


def field_error(pointer: str | None, message: str, accepted: str, **extra: str) -> dict[str, Any]:
    """One entry of a problem's ``errors`` (``pointer`` None: not in the body, e.g. a
    query parameter named in ``extra``)."""
    return {"pointer": pointer, "message": message, "accepted": accepted, **extra}


def problem(
    kind: ProblemType,
    detail: str,
    errors: Sequence[Mapping[str, Any]] = (),
    instance: str | None = None,
) -> dict[str, Any]:
    """The problem document (a JSON-ready dict), listing at most MAX_FIELD_ERRORS errors."""
    listed = list(errors)
    if len(listed) > MAX_FIELD_ERRORS:
        detail = f"{detail} (the first {MAX_FIELD_ERRORS} of {len(listed)} errors are listed)"
        listed = listed[:MAX_FIELD_ERRORS]
    body: dict[str, Any] = {
        "type": kind.uri,
        "title": kind.title,
        "status": kind.status,
        "detail": detail,
        "errors": listed,
    }
    if instance is not None:
        body["instance"] = instance
    return body


def http_problem(status: int, detail: str, instance: str | None = None) -> dict[str, Any]:
    """A problem with no more meaning than its HTTP status (RFC 9457 ``about:blank``)."""
    body: dict[str, Any] = {
        "type": "about:blank",
        "title": HTTPStatus(status).phrase,
        "status": status,
        "detail": detail,
        "errors": [],
    }
    if instance is not None:
        body["instance"] = instance
    return body


class ProblemResponse(Response):
    media_type = PROBLEM_MEDIA_TYPE

    def render(self, content: Any) -> bytes:
        try:
            return orjson.dumps(content)
        except TypeError:  # a client's text orjson refuses (a lone surrogate): escape it
            return json.dumps(content, ensure_ascii=True).encode("ascii")


class ProblemError(StarletteHTTPException):
    """Raise to answer with a problem.

    A subclass of Starlette's ``HTTPException`` on purpose: FastAPI re-raises those
    untouched while it reads the body, so a problem raised there keeps its status.
    """

    def __init__(
        self,
        kind: ProblemType,
        detail: str,
        errors: Sequence[Mapping[str, Any]] = (),
        headers: Mapping[str, str] | None = None,
    ) -> None:
        super().__init__(kind.status, detail, dict(headers) if headers else None)
        self.kind = kind
        self.errors = list(errors)

    def body(self, instance: str | None = None) -> dict[str, Any]:
        return problem(self.kind, str(self.detail), self.errors, instance)


# --- the core's field errors in problems --------------------------------------------------


def invalid_input_error(exc: InvalidInput, prefix: str = "") -> list[dict[str, Any]]:
    """The ``errors`` entries of a core rejection, their pointers re-rooted below ``prefix``."""
    return [{**e, "pointer": prefix + e["pointer"]} for e in exc.errors]


def invalid_input_problem(exc: InvalidInput, prefix: str = "", where: str = "") -> dict[str, Any]:
    """The problem for a core rejection: a validation error (422 validation-error) or a
    task that cannot be analysed (422 invalid-task). ``where`` prefixes the detail."""
    errors = invalid_input_error(exc, prefix)
    if exc.kind == "validation":
        return problem(VALIDATION, where + listed_detail(errors, exc.raised), errors)
    return problem(INVALID_TASK, where + exc.message, errors)


def validation_detail(listed: int, more: bool = False) -> str:
    """The ``detail`` of a validation problem listing ``listed`` errors (``more``: cut off)."""
    if more:
        return f"more than {listed} fields failed validation; the first {listed} are in errors"
    return f"{listed} field{'s' if listed != 1 else ''} failed validation; see errors"


def listed_detail(errors: Sequence[Any], raised: int) -> str:
    """``validation_detail`` for ``errors``, listed out of the ``raised`` ones (pydantic's
    count): "more than" once the list has reached its cap with some left out."""
    return validation_detail(len(errors), len(errors) >= MAX_FIELD_ERRORS and raised > len(errors))


def _body_root(request: Request) -> Any:
    route = request.scope.get("route")
    body_field = getattr(route, "body_field", None)
    return body_field.field_info.annotation if body_field is not None else None


async def screen_unknown_fields(request: Request) -> None:
    """A router dependency: refuse a body with a great many unknown top-level fields at once.

    Pydantic reports each unknown field of a model as its own error, and building those
    (in pydantic and FastAPI, before any handler of ours runs) takes about 15 µs each on
    the event loop: the batch endpoint's 16 MiB body holds a million unknown keys, which
    would stall the worker for many seconds. Dependencies run after the body is parsed
    and before it is validated, so this looks at the parsed body's top-level keys (a
    dict lookup each) and answers the same 422 pydantic would, with the first ones listed.
    Bodies with only a few unknown fields are left to validation, which names them along
    with every other error. Batch items get the same screening (routes/analyses.py).
    """
    model = _body_root(request)
    if not is_model(model) or not await request.body():
        return
    body = await request.json()  # parsed once already; the request keeps it
    errors = unknown_field_errors(model, body)
    if errors is not None:
        raise ProblemError(VALIDATION, validation_detail(len(errors), more=True), errors)


def request_validation_errors(
    exc: RequestValidationError, request: Request
) -> list[dict[str, Any]]:
    """FastAPI's errors: parameter errors by parameter name, then body errors by pointer
    (at most :data:`MAX_FIELD_ERRORS` in all)."""
    raw = exc.errors()
    out: list[dict[str, Any]] = []
    for err in raw:
        loc = tuple(err.get("loc", ()))
        if loc[:1] != ("body",) and len(out) < MAX_FIELD_ERRORS:
            out.append(
                field_error(
                    None,
                    message(err.get("type", ""), err),
                    parameter_accepted(err),
                    parameter=str(loc[1]) if len(loc) > 1 else "",
                )
            )
    body_errors = (  # lazily: only as many as get listed are translated
        {**err, "loc": tuple(err["loc"])[1:]}
        for err in raw
        if tuple(err.get("loc", ()))[:1] == ("body",)
    )
    root = _body_root(request)
    for entry in pydantic_errors(body_errors, root, limit=MAX_FIELD_ERRORS - len(out)):
        if entry["pointer"] == "" and entry["message"] == "is required":
            entry["message"] = "a request body is required"
            entry["accepted"] = "a JSON object"
        out.append(dict(entry))  # (a motion's frame count: app.routes.motions.validated_motion)
    return out


def parameter_accepted(err: Mapping[str, Any]) -> str:
    """What a query parameter accepts, from pydantic's error context."""
    ctx = err.get("ctx") or {}
    kind = err.get("type", "")
    if kind == "literal_error" and "expected" in ctx:
        return f"one of {ctx['expected']}"
    bounds = {"greater_than_equal": "at least", "less_than_equal": "at most",
              "greater_than": "more than", "less_than": "less than"}  # fmt: skip
    if kind in bounds:
        (value,) = [v for k, v in ctx.items() if k in ("ge", "le", "gt", "lt")] or [""]
        return f"a number {bounds[kind]} {fmt(value) if isinstance(value, int | float) else value}"
    return {
        "float_parsing": "a number",
        "int_parsing": "an integer",
        "bool_parsing": "true or false",
        "missing": "a value (the parameter is required)",
    }.get(kind, "see the parameter's description")


# --- handlers ---------------------------------------------------------------------------------


def _respond(body: dict[str, Any], headers: Mapping[str, str] | None = None) -> ProblemResponse:
    return ProblemResponse(body, status_code=body["status"], headers=dict(headers or {}))


async def _on_problem(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, ProblemError)
    return _respond(exc.body(request.url.path), exc.headers)


async def _on_http(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, StarletteHTTPException)
    if isinstance(exc, ProblemError):
        return await _on_problem(request, exc)
    status = exc.status_code
    detail = str(exc.detail) if exc.detail else HTTPStatus(status).description
    if status == 404:
        detail = f"no resource at {request.url.path}; see /docs for the endpoints"
    elif status == 405:
        allow = (exc.headers or {}).get("Allow") or (exc.headers or {}).get("allow")
        detail = f"{request.method} is not allowed on {request.url.path}" + (
            f"; allowed: {allow}" if allow else ""
        )
    return _respond(http_problem(status, detail, request.url.path), exc.headers)


async def _on_validation(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, RequestValidationError)
    errors = request_validation_errors(exc, request)
    detail = listed_detail(errors, len(exc.errors()))
    return _respond(problem(VALIDATION, detail, errors, request.url.path))


async def _on_invalid_input(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, InvalidInput)
    body = invalid_input_problem(exc)
    body["instance"] = request.url.path
    return _respond(body)


def internal_error_response(request: Request, exc: BaseException) -> Response:
    """The 500 problem: no stack trace to the client, the whole of it to the log."""
    log.error("unhandled error on %s %s", request.method, request.url.path, exc_info=exc)
    return _respond(
        problem(INTERNAL, "an unexpected error occurred; it has been logged", (), request.url.path)
    )


async def _on_unexpected(request: Request, exc: Exception) -> Response:
    return internal_error_response(request, exc)


def install(app: FastAPI) -> None:
    """Register the problem handlers on ``app``."""
    app.add_exception_handler(ProblemError, _on_problem)
    app.add_exception_handler(StarletteHTTPException, _on_http)
    app.add_exception_handler(RequestValidationError, _on_validation)
    app.add_exception_handler(InvalidInput, _on_invalid_input)
    app.add_exception_handler(Exception, _on_unexpected)
