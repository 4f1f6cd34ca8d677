"""Every error as RFC 9457 ``application/problem+json``.

A problem names each bad field by a JSON pointer (RFC 6901) into the request body and
says what is accepted there, so a caller can fix the request without reading code.
Pydantic's errors are translated here: ``loc`` becomes the pointer, the field's
constraints (``ge``/``le``, literals, the model's fields) become ``accepted``.
"""

from __future__ import annotations

import json
import logging
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from http import HTTPStatus
from typing import Any

import annotated_types
import orjson
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from pydantic import BaseModel, Tag
from pydantic.fields import FieldInfo
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import Response

from ssp_core import InvalidInput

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
CONTENT_TOO_LARGE = ProblemType("content-too-large", "The body is too large", 413)
BATCH_TOO_LARGE = ProblemType("batch-too-large", "The batch has too many items", 413)
QUERY_TOO_LONG = ProblemType("query-too-long", "The query string is too long", 414)
UNSUPPORTED_MEDIA_TYPE = ProblemType("unsupported-media-type", "The body must be JSON", 415)
VALIDATION = ProblemType("validation-error", "The request failed validation", 422)
INVALID_TASK = ProblemType("invalid-task", "The task cannot be analysed", 422)
INTERNAL = ProblemType("internal-error", "Internal server error", 500)
TIMEOUT = ProblemType("computation-timeout", "The computation took too long", 503)
NOT_READY = ProblemType("not-ready", "The service is not ready yet", 503)

PROBLEM_TYPES: tuple[ProblemType, ...] = (
    INVALID_JSON,
    INVALID_ENCODING,
    UNAUTHORIZED,
    CONTENT_TOO_LARGE,
    BATCH_TOO_LARGE,
    QUERY_TOO_LONG,
    UNSUPPORTED_MEDIA_TYPE,
    VALIDATION,
    INVALID_TASK,
    INTERNAL,
    TIMEOUT,
    NOT_READY,
)


# A problem lists at most this many fields. A body can hold any number of bad fields
# (a million unknown keys fit in the size limit); translating and sending each would
# cost far more than reading the body did, so the first ones are listed and the detail
# says there are more.
MAX_FIELD_ERRORS = 50


def field_error(pointer: str | None, message: str, accepted: str, **extra: str) -> dict[str, Any]:
    """One entry of a problem's ``errors``."""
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


# --- JSON pointers ----------------------------------------------------------------------


def escape_token(token: str | int) -> str:
    """One reference token of a JSON pointer (RFC 6901 §4)."""
    return str(token).replace("~", "~0").replace("/", "~1")


def join_pointer(*tokens: str | int) -> str:
    return "".join("/" + escape_token(t) for t in tokens)


def invalid_input_error(exc: InvalidInput, prefix: str = "") -> dict[str, Any]:
    """The ``errors`` entry of a core rejection, its pointer re-rooted below ``prefix``."""
    return field_error(prefix + exc.pointer, exc.message, exc.accepted)


# --- pydantic errors to problem entries ------------------------------------------------------

UNITS = {  # name suffix -> unit, for the "accepted" text; longest suffix first
    "_n_per_cm2": "N/cm²",
    "_nm": "N·m",
    "_deg": "deg",
    "_kg": "kg",
    "_pa": "Pa",
    "_n": "N",
    "_m": "m",
    "_s": "s",
}


def unit_of(name: str) -> str:
    for suffix, unit in UNITS.items():
        if name.endswith(suffix):
            return unit
    return ""


def _fmt(x: float) -> str:
    return f"{x:g}"


def _strip(tp: Any) -> Any:
    """``tp`` without ``Annotated`` wrappers and without ``None`` in a union."""
    while True:
        if typing.get_origin(tp) is typing.Annotated:
            tp = typing.get_args(tp)[0]
            continue
        if _is_union(tp):
            members = [m for m in typing.get_args(tp) if m is not type(None)]
            if len(members) == 1:
                tp = members[0]
                continue
        return tp


def _is_union(tp: Any) -> bool:
    return typing.get_origin(tp) in (typing.Union, types.UnionType)


def _is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _tag(tp: Any) -> str | None:
    if typing.get_origin(tp) is typing.Annotated:
        for meta in typing.get_args(tp)[1:]:
            if isinstance(meta, Tag):
                return meta.tag
    return None


def _number_text(metadata: Iterable[Any], unit: str) -> str | None:
    lo: Any = None
    hi: Any = None
    lo_open = hi_open = False
    for m in metadata:
        if isinstance(m, annotated_types.Ge):
            lo = m.ge
        elif isinstance(m, annotated_types.Gt):
            lo, lo_open = m.gt, True
        elif isinstance(m, annotated_types.Le):
            hi = m.le
        elif isinstance(m, annotated_types.Lt):
            hi, hi_open = m.lt, True
    if lo is None and hi is None:
        return None
    u = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        if lo_open or hi_open:
            left = "above" if lo_open else "at least"
            right = "below" if hi_open else "at most"
            return f"a number {left} {_fmt(lo)} and {right} {_fmt(hi)}{u}"
        return f"a number from {_fmt(lo)} to {_fmt(hi)}{u}"
    if lo is not None:
        return f"a number {'above' if lo_open else 'at least'} {_fmt(lo)}{u}"
    return f"a number {'below' if hi_open else 'at most'} {_fmt(hi)}{u}"


def describe(tp: Any, name: str = "", field: FieldInfo | None = None) -> str:
    """What a field of type ``tp`` accepts, in words (for ``accepted``)."""
    metadata: list[Any] = list(field.metadata) if field is not None else []
    if typing.get_origin(tp) is typing.Annotated:  # e.g. the items of a list of bounded floats
        for meta in typing.get_args(tp)[1:]:
            metadata += getattr(meta, "metadata", [meta])
    text = _number_text(metadata, unit_of(name))
    if text:
        return text
    tp = _strip(tp)
    if typing.get_origin(tp) is typing.Literal:
        return " | ".join(orjson.dumps(v).decode() for v in typing.get_args(tp))
    if _is_union(tp):
        return " or ".join(describe(m) for m in typing.get_args(tp) if m is not type(None))
    if _is_model(tp):
        return "an object with " + ", ".join(tp.model_fields)
    origin = typing.get_origin(tp)
    if origin in (list, Sequence):
        return "an array"
    if tp is float or tp is int:
        return "a number"
    if tp is str:
        return "a string"
    if tp is bool:
        return "true or false"
    return "see the schema"


@dataclass(slots=True)
class _Located:
    tokens: list[str | int]
    tp: Any
    field: FieldInfo | None
    name: str
    parent: Any


def _locate(root: Any, loc: Sequence[str | int]) -> _Located:
    """Follow pydantic's ``loc`` through the model: the pointer tokens and the field."""
    at = _Located([], root, None, "", None)
    for part in loc:
        tp = _strip(at.tp)
        if _is_union(tp):
            members = typing.get_args(tp)
            if isinstance(part, str) and not any(
                _is_model(_strip(m)) and part in _strip(m).model_fields for m in members
            ):
                # a union member's tag (or name) in loc: not a key of the body
                chosen = next(
                    (
                        m
                        for m in members
                        if _tag(m) == part or getattr(_strip(m), "__name__", "") == part
                    ),
                    None,
                )
                if chosen is not None:
                    at.tp = chosen
                continue
            tp = next(
                (
                    _strip(m)
                    for m in members
                    if _is_model(_strip(m)) and part in _strip(m).model_fields
                ),
                tp,
            )
        at.tokens.append(part)
        if isinstance(part, int):
            args = typing.get_args(tp)
            # an item keeps its list's name, for the unit of its accepted range
            at.tp, at.field, at.parent = (args[0] if args else Any), None, None
        elif _is_model(tp) and part in tp.model_fields:
            f = tp.model_fields[part]
            at.tp, at.field, at.name, at.parent = f.annotation, f, part, tp
        else:
            at.tp, at.field, at.name, at.parent = Any, None, str(part), tp
    return at


MESSAGES = {  # pydantic error type -> our message (None: keep pydantic's)
    "missing": "is required",
    "extra_forbidden": "is not a known field",
    "finite_number": "must be a finite number (NaN and infinity are not accepted)",
    "float_type": "must be a number",
    "int_type": "must be an integer",
    "string_type": "must be a string",
    "model_type": "must be an object",
    "model_attributes_type": "must be an object",
    "dict_type": "must be an object",
    "list_type": "must be an array",
    "literal_error": "is not one of the accepted values",
}


def validation_detail(listed: int, more: bool = False) -> str:
    """The ``detail`` of a validation problem listing ``listed`` errors (``more``: cut off)."""
    if more:
        return f"more than {listed} fields failed validation; the first {listed} are in errors"
    return f"{listed} field{'s' if listed != 1 else ''} failed validation; see errors"


def listed_detail(errors: Sequence[Any], raised: int) -> str:
    """``validation_detail`` for ``errors``, listed out of the ``raised`` ones (pydantic's
    count): "more than" once the list has reached its cap with some left out."""
    return validation_detail(len(errors), len(errors) >= MAX_FIELD_ERRORS and raised > len(errors))


def pydantic_errors(
    errors: Iterable[Mapping[str, Any]],
    root: Any,
    prefix: Sequence[str | int] = (),
    limit: int = MAX_FIELD_ERRORS,
) -> list[dict[str, Any]]:
    """Pydantic's errors (``loc`` relative to ``root``) as problem entries, at most ``limit``.

    ``prefix`` is the pointer of ``root`` in the body (``("items", 3)`` for a batch item).
    A ``ctx`` with ``field`` (set by our own model validators) names the field within
    the located object; ``accepted`` in ``ctx`` overrides the derived text.
    """
    out: list[dict[str, Any]] = []
    seen: set[tuple[str, str]] = set()
    for err in errors:
        if len(out) >= limit:
            break
        loc = list(err.get("loc", ()))
        at = _locate(root, loc)
        ctx = err.get("ctx") or {}
        tokens: list[str | int] = [*prefix, *at.tokens]
        etype = err.get("type", "")
        if etype == "extra_forbidden":
            accepted = (
                "one of " + ", ".join(at.parent.model_fields)
                if _is_model(at.parent)
                else "no other fields"
            )
        elif "field" in ctx:
            tokens.append(ctx["field"])
            accepted = ctx.get("accepted", "see the schema")
        else:
            accepted = ctx.get("accepted") or describe(at.tp, at.name, at.field)
        message = MESSAGES.get(etype) or str(err.get("msg", "is not valid"))
        if etype in ("less_than_equal", "greater_than_equal", "less_than", "greater_than"):
            inp = err.get("input")
            message = f"{_fmt(inp) if isinstance(inp, int | float) else inp} is out of range"
        pointer = join_pointer(*tokens)
        if (pointer, message) in seen:
            continue
        seen.add((pointer, message))
        out.append(field_error(pointer, message, accepted))
    return out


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
    if not _is_model(model) or not await request.body():
        return
    body = await request.json()  # parsed once already; the request keeps it
    errors = unknown_field_errors(model, body)
    if errors is not None:
        raise ProblemError(VALIDATION, validation_detail(len(errors), more=True), errors)


def unknown_field_errors(
    model: type[BaseModel], body: Any, prefix: tuple[str | int, ...] = ()
) -> list[dict[str, Any]] | None:
    """The first MAX_FIELD_ERRORS unknown top-level fields of ``body`` as ``errors``, if it
    has more unknown fields than pydantic should be left to report one by one; else None.

    ``prefix`` roots the pointers (a batch item's ``("items", i)``).
    """
    if not isinstance(body, dict) or len(body) <= len(model.model_fields) + MAX_FIELD_ERRORS:
        return None
    known = {field.alias or name for name, field in model.model_fields.items()}
    accepted = "one of " + ", ".join(model.model_fields)
    errors = []
    for key in body:
        if key not in known:
            errors.append(
                field_error(join_pointer(*prefix, key), MESSAGES["extra_forbidden"], accepted)
            )
            if len(errors) == MAX_FIELD_ERRORS:
                break
    return errors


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
                    MESSAGES.get(err.get("type", "")) or str(err.get("msg", "is not valid")),
                    "see the parameter's description",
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
        out.append(entry)
    return out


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
    return _respond(
        problem(INVALID_TASK, exc.message, [invalid_input_error(exc)], request.url.path)
    )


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
