"""The OpenAPI document: what FastAPI derives, with problems as application/problem+json.

``render`` gives the committed form (``openapi/openapi.json``): pretty-printed with
sorted keys, so that a change to the API is a readable diff.
"""

from __future__ import annotations

import json
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from fastapi.routing import APIRoute

from .errors import (
    CONTENT_TOO_LARGE,
    INVALID_JSON,
    PROBLEM_MEDIA_TYPE,
    PROBLEM_TYPES,
    TIMEOUT,
    UNAUTHORIZED,
    UNSUPPORTED_MEDIA_TYPE,
    VALIDATION,
    field_error,
    problem,
)
from .schemas import Problem

API_VERSION = "1.0.0"
TITLE = "ssp: 3-D static strength prediction"

_PROBLEM_LIST = "\n".join(f"| `{p.uri}` | {p.status} | {p.title} |" for p in PROBLEM_TYPES)

DESCRIPTION = f"""
The University of Michigan static strength model (as in 3DSSPP): a subject, a posture
and the loads on the hands give the joint loads, the low-back compression and shear at
L5/S1 (Chaffin) and L4/L5 (Schultz–Andersson), the NIOSH verdicts and the balance.

**Units** are SI and in every field name (`_m`, `_kg`, `_n`, `_nm`, `_pa`,
`_n_per_cm2`); angles are degrees (`_deg`). Vectors are `[x, y, z]` in the global frame:
+X toward the subject's right, +Y forward, +Z up, origin on the floor midway between the
ankles. Each field's `x-unit` gives its unit.

**Errors** are RFC 9457 problem details (`application/problem+json`): `type`, `title`,
`status`, `detail` and `errors`, a list of `{{pointer, message, accepted}}` naming each bad
field by JSON pointer into the request body and what it accepts.

| type | status | title |
|---|---|---|
{_PROBLEM_LIST}
| `about:blank` | 404, 405 | the HTTP status's own meaning |
"""

TAGS = [
    {"name": "analyses", "description": "Static strength analysis of tasks."},
    {"name": "low back", "description": "The L4/L5 muscle model on its own."},
    {"name": "reference", "description": "The tables the model uses."},
    {"name": "operations", "description": "Health and metrics."},
]

RESPONSE_TEXT = {
    400: "Malformed JSON or invalid UTF-8.",
    401: "A valid X-API-Key is required (when the service has keys configured).",
    413: "The body is over the size limit, or the batch over its item limit.",
    415: "The body is not declared as JSON (Content-Type: application/json).",
    422: "The body failed validation: each bad field is named by JSON pointer.",
    503: "The computation took longer than the service's time limit.",
}

EXAMPLE_ERRORS = {  # status -> (problem type, detail, errors) of the documented example
    400: (
        INVALID_JSON,
        "Expecting ',' delimiter at line 3 column 5 (character 52)",
        [
            field_error(
                "",
                "is not well-formed JSON: Expecting ',' delimiter at line 3 column 5",
                "a JSON object",
            )
        ],
    ),
    401: (UNAUTHORIZED, "send a valid API key in the X-API-Key header", []),
    413: (
        CONTENT_TOO_LARGE,
        "the body is 20000000 bytes; the limit is 16777216 bytes",
        [field_error("", "is 20000000 bytes", "at most 16777216 bytes")],
    ),
    415: (
        UNSUPPORTED_MEDIA_TYPE,
        "the body must be JSON; got Content-Type text/plain",
        [field_error("", "Content-Type text/plain is not accepted", "application/json (UTF-8)")],
    ),
    422: (
        VALIDATION,
        "1 field failed validation; see errors",
        [
            field_error(
                "/posture/trunk/flexion_deg", "200 is out of range", "a number from 0 to 180 deg"
            )
        ],
    ),
    503: (TIMEOUT, "the computation took longer than 120 s; send fewer items per call", []),
}


def problem_responses(*codes: int, path: str = "/v1/analyses") -> dict[int | str, dict[str, Any]]:
    """The documented error responses of an operation, each with an example problem."""
    out: dict[int | str, dict[str, Any]] = {}
    for code in codes:
        kind, detail, errors = EXAMPLE_ERRORS[code]
        example = problem(kind, detail, errors, path)
        out[code] = {
            "model": Problem,
            "description": RESPONSE_TEXT[code],
            "content": {"application/json": {"example": example}},
        }
    return out


def operation_id(route: APIRoute) -> str:
    return route.name


def build(app: FastAPI) -> dict[str, Any]:
    """The schema as served at /openapi.json."""
    if app.openapi_schema is None:
        schema = get_openapi(
            title=app.title,
            version=app.version,
            description=app.description,
            routes=app.routes,
            tags=app.openapi_tags,
        )
        for path_item in schema.get("paths", {}).values():
            for operation in path_item.values():
                for code, response in operation.get("responses", {}).items():
                    content = response.get("content", {})
                    if code[:1] in ("4", "5") and "application/json" in content:
                        content[PROBLEM_MEDIA_TYPE] = content.pop("application/json")
        app.openapi_schema = schema
    return app.openapi_schema


def render(schema: dict[str, Any]) -> str:
    """The committed form: two-space indents, sorted keys, UTF-8, a final newline."""
    return json.dumps(schema, indent=2, sort_keys=True, ensure_ascii=False) + "\n"
