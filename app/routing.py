"""The request and response plumbing every route shares.

- Bodies must be JSON (415 otherwise) in UTF-8 (400 otherwise), parsed with orjson.
  Python's ``json`` is the fallback, because it reads the literals ``NaN`` and
  ``Infinity``: the body is then well-formed enough for validation to name the field
  (422) instead of a bare 400.
- Responses are what ssp_core.encode builds, written by orjson without passing through
  pydantic again; the ``response_model`` of each route documents them.
- An unexpected exception in a route answers a 500 problem and is logged there.
"""

from __future__ import annotations

import functools
import json
import math
from collections import Counter
from collections.abc import Callable, Coroutine, Mapping
from email.message import Message
from typing import Any, NamedTuple

import orjson
from fastapi import Request, Response
from fastapi.dependencies.models import Dependant
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from pydantic import BaseModel
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import JSONResponse as StarletteJSONResponse

from ssp_core import InvalidInput, gcpause
from ssp_core.errors import FormatError
from ssp_core.interop import textfile
from ssp_core.validation import MAX_FIELD_ERRORS

from .errors import (
    INVALID_ENCODING,
    INVALID_JSON,
    NOT_ACCEPTABLE,
    UNSUPPORTED_MEDIA_TYPE,
    VALIDATION,
    ProblemError,
    field_error,
    internal_error_response,
    validation_detail,
)


class JSONResponse(StarletteJSONResponse):
    """``application/json`` written by orjson (ssp_core.encode builds plain floats)."""

    def render(self, content: Any) -> bytes:
        return orjson.dumps(content)


# Above this size the cycle collector is paused while orjson builds the value: a
# 10 000-item batch (9 MiB) took 87-91 ms of the event loop with it on, 34-43 ms off.
_PAUSE_GC_ABOVE_BYTES = 64 * 1024


def parse_json(body: bytes) -> Any:
    """The JSON value of ``body``; a 400 problem when it is not UTF-8 or not JSON. A
    leading byte order mark (a file saved by Notepad, sent with curl --data-binary) is
    dropped, as RFC 8259 lets a parser (ssp_core.interop.textfile)."""
    body = textfile.unmarked(body)
    try:
        if len(body) > _PAUSE_GC_ABOVE_BYTES:
            with gcpause.paused():  # a parsed body holds no cycles
                return orjson.loads(body)
        return orjson.loads(body)
    except orjson.JSONDecodeError:
        pass
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ProblemError(
            INVALID_ENCODING,
            f"byte {exc.start} of the body is not valid UTF-8",
            [field_error("", "is not valid UTF-8", "JSON text encoded in UTF-8 (RFC 8259)")],
        ) from None
    try:
        # accepts NaN and Infinity (and integers beyond 64 bits): validation rejects them
        return json.loads(text)
    except json.JSONDecodeError as exc:
        where = f"line {exc.lineno} column {exc.colno}"
        raise ProblemError(
            INVALID_JSON,
            f"{exc.msg} at {where} (character {exc.pos})",
            [field_error("", f"is not well-formed JSON: {exc.msg} at {where}", "a JSON object")],
        ) from None
    except RecursionError:
        raise ProblemError(
            INVALID_JSON,
            "the body is nested too deeply",
            [field_error("", "is nested too deeply", "a JSON object as the schema describes")],
        ) from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise ProblemError(
            INVALID_JSON,
            f"the body is not usable JSON: {exc}",
            [field_error("", "holds a number too long to read", "numbers of ordinary size")],
        ) from None


@functools.lru_cache(maxsize=256)
def _content_type(value: str) -> tuple[str, str, str | None]:
    """A Content-Type value's (main type, subtype, charset as given or None), lower case
    but the charset. (Parsed once per distinct value: email's parser costs more than the
    checks that read it.)"""
    message = Message()
    message["content-type"] = value
    charset = message.get_param("charset")
    return (
        message.get_content_maintype(),
        message.get_content_subtype(),
        None if charset is None else str(charset),
    )


def _utf8(charset: str | None) -> bool:
    return charset is None or charset.lower() in ("utf-8", "utf8")


def _json_charset(value: str) -> str | None:
    """For a Content-Type value: "" if it declares JSON in UTF-8, the charset if it
    declares JSON in another, None if it is not JSON."""
    main, subtype, charset = _content_type(value)
    if main != "application" or not (subtype == "json" or subtype.endswith("+json")):
        return None
    return "" if _utf8(charset) else charset


def _utf8_only(request: Request, media_type: str) -> None:
    """415 when a text body (``media_type``) declares a charset other than UTF-8: it would
    be read as UTF-8 all the same (a Latin-1 file's accents misread, or refused as bytes)."""
    charset = _content_type(request.headers.get("content-type", ""))[2]
    if _utf8(charset):
        return
    raise ProblemError(
        UNSUPPORTED_MEDIA_TYPE,
        f"{media_type} must be UTF-8, not charset={charset}",
        [field_error("", f"charset {charset} is not accepted", f"{media_type} (UTF-8)")],
    )


def check_content_encoding(request: Request) -> None:
    """415 for a body sent with a content coding (gzip, br, …): the service reads bodies
    as they are, so a compressed one would be misread as bad UTF-8, and a plain one
    labelled compressed would be taken on trust (RFC 9110 §15.5.16)."""
    coding = request.headers.get("content-encoding", "").strip().lower()
    if coding in ("", "identity"):
        return
    raise ProblemError(
        UNSUPPORTED_MEDIA_TYPE,
        f"the body must be sent uncompressed; got Content-Encoding {coding}",
        [
            field_error(
                "",
                f"Content-Encoding {coding} is not accepted",
                "no Content-Encoding (identity)",
            )
        ],
        headers={"Accept-Encoding": "identity"},
    )


def check_content_type(request: Request, also: str | None = None) -> None:
    """415 unless the body is declared JSON (``application/json`` or ``…+json``) in UTF-8
    (``also``: the operation's other media type, named in the answer)."""
    value = request.headers.get("content-type")
    headers = request.headers
    if (
        value is None
        and headers.get("content-length", "0") == "0"
        and ("transfer-encoding" not in headers)
    ):
        return  # no body at all: validation says the body is required
    accepted = "application/json (UTF-8)" + (f" or {also} (UTF-8)" if also else "")
    charset = None if value is None else _json_charset(value)
    if charset == "":
        return
    if charset is not None:
        raise ProblemError(
            UNSUPPORTED_MEDIA_TYPE,
            f"JSON must be UTF-8, not charset={charset}",
            [field_error("", f"charset {charset} is not accepted", accepted)],
        )
    raise ProblemError(
        UNSUPPORTED_MEDIA_TYPE,
        f"the body must be JSON{f' or {also}' if also else ''}; "
        f"got Content-Type {value or '(none)'}",
        [field_error("", f"Content-Type {value or '(none)'} is not accepted", accepted)],
    )


JSON_MEDIA_TYPE = "application/json"


@functools.lru_cache(maxsize=256)
def _accept_ranges(value: str) -> tuple[tuple[str, str, float], ...]:
    """An Accept header's media ranges as (type, subtype, q), in order; a range with a
    weight that is not a number from 0 to 1 is left out (RFC 9110 §12.4.2)."""
    out = []
    for part in value.split(","):
        kind, *params = (p.strip() for p in part.split(";"))
        if not kind:
            continue
        q = 1.0
        for param in params:
            name, _, weight = param.partition("=")
            if name.strip().lower() == "q":
                try:
                    q = float(weight)
                except ValueError:
                    q = math.nan
        if not 0.0 <= q <= 1.0:  # (NaN too)
            continue
        main, _, sub = kind.lower().partition("/")
        out.append((main, sub or "*", q))
    return tuple(out)


def negotiate(request: Request, offered: tuple[str, ...]) -> str:
    """The media type of ``offered`` (the first is the default) to answer in, by the
    request's Accept (RFC 9110 §12.5.1): each offered type takes the weight of the most
    specific range that matches it; the highest weight above 0 wins, a tie going to the
    range named first, then to the order of ``offered``. A 406 problem when Accept admits
    none of them; no Accept (or an empty one) admits any."""
    value = request.headers.get("accept", "")
    if not value.strip():
        return offered[0]
    ranges = _accept_ranges(value)
    best: tuple[float, int] | None = None
    chosen = None
    for media in offered:
        main, _, sub = media.partition("/")
        match: tuple[int, float, int] | None = None  # (specificity, q, position)
        for pos, (r_main, r_sub, q) in enumerate(ranges):
            if (r_main, r_sub) == (main, sub):
                spec = 2
            elif (r_main, r_sub) == (main, "*"):
                spec = 1
            elif (r_main, r_sub) == ("*", "*"):
                spec = 0
            else:
                continue
            if match is None or spec > match[0]:
                match = (spec, q, pos)
        if match is None or match[1] <= 0.0:
            continue
        key = (match[1], -match[2])
        if best is None or key > best:
            best, chosen = key, media
    if chosen is None:
        raise ProblemError(
            NOT_ACCEPTABLE,
            f"Accept: {value} admits none of the media types this operation answers: "
            + ", ".join(offered),
        )
    return chosen


def _query_names(d: Dependant) -> set[str]:
    """The query parameters of an operation and of its dependencies."""
    names = set()
    for p in d.query_params:
        model = p.field_info.annotation
        if isinstance(model, type) and issubclass(model, BaseModel):  # a query model's fields
            names |= {f.alias or name for name, f in model.model_fields.items()}
        else:
            names.add(p.alias)
    for sub in d.dependencies:
        names |= _query_names(sub)
    return names


def check_query_names(request: Request, known: list[str]) -> None:
    """422 naming every query parameter the operation does not have (a misspelt or
    misplaced one would otherwise be ignored without a word)."""
    if not request.scope.get("query_string"):
        return  # (most requests: nothing to parse)
    counts = Counter(k for k, _ in request.query_params.multi_items())  # each time given
    unknown = [name for name in counts if name not in known]
    if not unknown:
        repeated = {name: n for name, n in counts.items() if n > 1}
        if repeated:  # which one would count is a guess: the last, silently, before
            raise ProblemError(
                VALIDATION,
                validation_detail(len(repeated)),
                [
                    field_error(None, f"is given {n} times", "once", parameter=name)
                    for name, n in list(repeated.items())[:MAX_FIELD_ERRORS]
                ],
            )
        return
    accepted = (
        "the operation's parameters: " + ", ".join(known)
        if known
        else "no query parameters (this operation has none)"
    )
    raise ProblemError(
        VALIDATION,
        validation_detail(len(unknown)),
        [
            field_error(None, "is not a parameter of this operation", accepted, parameter=name)
            for name in unknown[:MAX_FIELD_ERRORS]
        ],
    )


class JSONBodyRequest(Request):
    """A request whose ``json()`` is :func:`parse_json`, read once."""

    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            self._json = parse_json(await self.body())
        return self._json


PASS_THROUGH = (StarletteHTTPException, RequestValidationError, InvalidInput)


# The one table of request media types beyond JSON: for an operation (by path), the
# other media type its body may have and the reader that turns such a body (and the
# query) into the value the operation reads. An operation with a body model takes JSON
# or that type (the value then stands for the JSON body's); one without takes that type
# alone (the value is in ``request.state.body``). A FormatError of a reader is the
# client's 422; any other exception of it is a bug (a 500).
Reader = Callable[[bytes, Mapping[str, str]], Any]


class BodyReader(NamedTuple):
    media_type: str
    read: Reader
    #: query parameters that describe a body of this type alone (name -> the JSON
    #: body's field that says the same): with a JSON body each is a 422 naming it
    own_query: Mapping[str, str] = {}


BODY_READERS: dict[str, BodyReader] = {}


def _refuse_own_query(request: Request, reader: BodyReader) -> None:
    """A 422 for each of ``reader``'s own query parameters given with a JSON body (which
    gives its own rate, subject, … : the parameter would be ignored without a word)."""
    given = [n for n in dict.fromkeys(request.query_params) if n in reader.own_query]
    if not given:
        return
    raise ProblemError(
        VALIDATION,
        validation_detail(len(given)),
        [
            field_error(
                None,
                f"is for a {reader.media_type} body; a JSON body gives its own "
                f"({reader.own_query[n]})",
                f"with a JSON body, {reader.own_query[n]} in the body, not {n} in the query",
                parameter=n,
            )
            for n in given
        ],
    )


def _media_type(request: Request) -> str:
    return request.headers.get("content-type", "").split(";", 1)[0].strip().lower()


async def _read(request: Request, read: Reader, as_json: bool) -> JSONBodyRequest:
    """``request`` with its body read once by ``read``: as the JSON body's value
    (``as_json``, declared JSON; no JSON text is written and parsed again) or in
    ``request.state.body``."""
    raw = await request.body()
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as exc:  # a 400 as for JSON, before any reader sees it
        raise ProblemError(
            INVALID_ENCODING,
            f"byte {exc.start} of the body is not valid UTF-8",
            [field_error("", "is not valid UTF-8", f"{_media_type(request)} text in UTF-8")],
        ) from None
    try:
        value = read(raw, request.query_params)
    except FormatError as exc:
        raise ProblemError(
            VALIDATION, str(exc), [field_error("", str(exc), "see the operation's description")]
        ) from None
    scope = dict(request.scope)
    if as_json:
        scope["headers"] = [
            (k, v)
            for k, v in request.scope["headers"]
            if k not in (b"content-type", b"content-length")
        ] + [(b"content-type", b"application/json"), (b"content-length", str(len(raw)).encode())]
    out = JSONBodyRequest(scope, request.receive)
    out._body = raw or b" "  # read already (FastAPI reads a JSON value only if there is one)
    if as_json:
        out._json = value
    else:
        out.state.body = value
    return out


def _only(request: Request, media_type: str) -> None:
    """415 unless the body is declared ``media_type`` (in UTF-8)."""
    if _media_type(request) == media_type:
        _utf8_only(request, media_type)
        return
    value = request.headers.get("content-type", "")
    raise ProblemError(
        UNSUPPORTED_MEDIA_TYPE,
        f"the body must be {media_type}; got Content-Type {value or '(none)'}",
        [
            field_error(
                "", f"Content-Type {value or '(none)'} is not accepted", f"{media_type} (UTF-8)"
            )
        ],
    )


class Route(APIRoute):
    """An ``APIRoute`` with the plumbing above."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()
        takes_body = self.body_field is not None

        other = BODY_READERS.get(self.path_format)
        # the API's operations name an unknown query parameter; health and metrics
        # (probes, scrapers) take whatever a prober appends
        known = sorted(_query_names(self.dependant)) if self.path.startswith("/v1/") else None

        async def route_handler(request: Request) -> Response:
            if known is not None:
                check_query_names(request, known)
            try:
                if takes_body or other is not None:
                    check_content_encoding(request)
                if other is not None and not takes_body:
                    _only(request, other.media_type)
                    request = await _read(request, other.read, as_json=False)
                elif other is not None and _media_type(request) == other.media_type:
                    _utf8_only(request, other.media_type)
                    request = await _read(request, other.read, as_json=True)
                else:
                    if takes_body:
                        check_content_type(request, other.media_type if other else None)
                    if other is not None:
                        _refuse_own_query(request, other)
                    request = JSONBodyRequest(request.scope, request.receive)
                return await handler(request)
            except PASS_THROUGH:
                raise  # answered by the problem handlers
            except Exception as exc:
                return internal_error_response(request, exc)

        return route_handler
