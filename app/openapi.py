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
    NOT_ACCEPTABLE,
    PROBLEM_MEDIA_TYPE,
    PROBLEM_TYPES,
    QUERY_TOO_LONG,
    TIMEOUT,
    UNAUTHORIZED,
    UNSUPPORTED_MEDIA_TYPE,
    VALIDATION,
    field_error,
    problem,
)
from .schemas import Problem
from .security import CHALLENGE, SCHEME
from .selection import EXAMPLE, known_paths

API_VERSION = "1.0.0"
TITLE = "ssp: 3-D static strength prediction"

_PROBLEM_LIST = "\n".join(f"| `{p.uri}` | {p.status} | {p.title} |" for p in PROBLEM_TYPES)

DESCRIPTION = """
The University of Michigan static strength model (as in 3DSSPP): a subject, a posture
and the loads on the hands give the joint loads, the low-back compression and shear at
L5/S1 (Chaffin) and L4/L5 (Schultz–Andersson), the NIOSH verdicts and the balance.

**Units** are SI and in every field name (`_m`, `_kg`, `_n`, `_nm`, `_pa`,
`_n_per_cm2`); angles are degrees (`_deg`). Vectors are `[x, y, z]` in the global frame:
+X toward the subject's right, +Y forward, +Z up, origin on the floor midway between the
ankles. Each field's `x-unit` gives its unit.

**Errors** are RFC 9457 problem details (`application/problem+json`): `type`, `title`,
`status`, `detail` and `errors`, a list of `{pointer, message, accepted}` naming each bad
field by JSON pointer into the request body and what it accepts. The problem types are
listed with the `Problem` schema, at the end of this page.

**Figures**: `POST /v1/figures/posture` draws an analysis as SVG; `/ui` is a page for
trying postures and loads with sliders.
"""

# The problem types, with the Problem schema (at the end of Swagger's page): in the API's
# description they filled the first screen and pushed the operations below the fold.
PROBLEM_TYPES_TABLE = f"""

| type | status | title |
|---|---|---|
{_PROBLEM_LIST}
| `about:blank` | 404, 405 | the HTTP status's own meaning |
"""

TAGS = [
    {"name": "analyses", "description": "Static strength analysis of tasks."},
    {"name": "motions", "description": "Lifting motions, frame by frame, static and dynamic."},
    {"name": "low back", "description": "The L4/L5 muscle model on its own."},
    {"name": "figures", "description": "Analyses drawn as SVG figures."},
    {"name": "reports", "description": "A task's analysis as a printable report (HTML, PDF)."},
    {"name": "reference", "description": "The tables the model uses."},
    {"name": "imports", "description": "Other tools' files (3DSSPP batch files) as tasks."},
    {"name": "operations", "description": "Health and metrics."},
]

RESPONSE_TEXT = {
    400: "Malformed JSON or invalid UTF-8.",
    401: "A valid X-API-Key is required (when the service has keys configured).",
    406: "The Accept header admits none of the media types the operation answers.",
    413: "The body is over the size limit, the batch over its item limit, or the motion "
    "over its frame limit.",
    414: "The query string is over its size limit.",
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
    406: (
        NOT_ACCEPTABLE,
        "Accept: image/png admits none of the media types this operation answers: "
        "application/json, text/csv",
        [],
    ),
    413: (
        CONTENT_TOO_LARGE,
        "the body is 20000000 bytes; the limit is 16777216 bytes",
        [field_error("", "is 20000000 bytes", "at most 16777216 bytes")],
    ),
    414: (
        QUERY_TOO_LONG,
        "the query string is 20000 bytes; the limit is 16384 bytes",
        [field_error(None, "is 20000 bytes", "at most 16384 bytes", parameter="")],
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


RESPONSE_HEADERS = {  # status -> the headers its problem always carries
    401: {
        "WWW-Authenticate": {
            "description": f"The challenge: `{CHALLENGE}`.",
            "schema": {"type": "string"},
        }
    },
    503: {
        "Retry-After": {
            "description": "Seconds to wait before trying again.",
            "schema": {"type": "string"},
        }
    },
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
        if code in RESPONSE_HEADERS:
            out[code]["headers"] = RESPONSE_HEADERS[code]
    return out


def operation_id(route: APIRoute) -> str:
    return route.name


def build(app: FastAPI) -> dict[str, Any]:
    """The schema as served at /openapi.json; the API key is declared only where the
    service has keys (``SSP_API_KEYS``), so that an open service shows no *Authorize*."""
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
        refine(schema, keyed=bool(getattr(app.state, "api_keys", None)))
        app.openapi_schema = schema
    return app.openapi_schema


# --- what the models cannot say through FastAPI -------------------------------------------
#
# Each refinement below makes the schema state a rule the service enforces, so that a
# client (or a fuzzer) that follows the schema is not refused. Each checks that what it
# refines is there, so that a renamed model or parameter fails here, loudly.

SUBJECT_FORMS = [
    {
        "title": "By percentile",
        "required": ["percentile"],
        "properties": {
            "percentile": {"type": "number"},
            "stature_m": {"type": "null"},
            "mass_kg": {"type": "null"},
        },
    },
    {
        "title": "By stature and mass",
        "required": ["stature_m", "mass_kg"],
        "properties": {
            "percentile": {"type": "null"},
            "stature_m": {"type": "number"},
            "mass_kg": {"type": "number"},
        },
    },
]


def _security(schema: dict[str, Any], keyed: bool) -> None:
    """The API key, as the routers' dependency declares it on every /v1 operation: kept
    (and required) where the service has keys, so that Swagger's *Authorize* sends it;
    removed where it has none, where Swagger would otherwise show an *Authorize* button
    and padlocks for a key that nothing asks for. Each /v1 operation documents its 401
    either way."""
    schemes = schema["components"]["securitySchemes"]
    assert SCHEME in schemes
    for path, path_item in schema["paths"].items():
        for operation in path_item.values():
            if path.startswith("/v1/"):
                assert operation.get("security") == [{SCHEME: []}], path
                if not keyed:
                    del operation["security"]
            else:
                assert "security" not in operation, path
    if not keyed:
        del schemes[SCHEME]
        if not schemes:
            del schema["components"]["securitySchemes"]


def _problem_types(schema: dict[str, Any]) -> None:
    """The table of problem types, with the Problem schema."""
    problem = schema["components"]["schemas"]["Problem"]
    problem["description"] = problem.get("description", "").rstrip() + PROBLEM_TYPES_TABLE


def _subject_forms(schema: dict[str, Any]) -> None:
    """A subject is a percentile or a stature with a mass, never both (a 422 otherwise)."""
    subject = schema["components"]["schemas"]["Subject"]
    assert {"percentile", "stature_m", "mass_kg"} <= subject["properties"].keys()
    subject["oneOf"] = SUBJECT_FORMS


def _fields_parameter(schema: dict[str, Any]) -> None:
    """``fields``: comma-separated paths, each one of the analysis's (a 422 otherwise) —
    in OpenAPI terms an array of those names in the form style, not exploded."""
    operation = schema["paths"]["/v1/analyses:batch"]["post"]
    (parameter,) = [p for p in operation["parameters"] if p["name"] == "fields"]
    parameter["style"] = "form"
    parameter["explode"] = False
    parameter["schema"] = {
        "type": "array",
        "items": {"type": "string", "enum": sorted(known_paths())},
        "minItems": 1,
        "title": "Fields",
        "description": parameter["description"],
        "examples": [EXAMPLE.split(",")],
    }


def _query_limit(schema: dict[str, Any]) -> None:
    """The one operation with a query parameter documents the query's size limit."""
    responses = schema["paths"]["/v1/analyses:batch"]["post"]["responses"]
    assert "414" not in responses
    (documented,) = problem_responses(414, path="/v1/analyses:batch").values()
    content = documented["content"]["application/json"]
    responses["414"] = {
        "description": documented["description"],
        "content": {
            PROBLEM_MEDIA_TYPE: {
                "schema": {"$ref": "#/components/schemas/Problem"},
                "example": content["example"],
            }
        },
    }


def _shared_examples(schema: dict[str, Any]) -> None:
    """A request example that several operations offer (the tasks of ``/v1/analyses`` and
    ``/v1/figures/posture``, the motions of ``/v1/motions`` and ``/v1/figures/motion``) is
    written once, in ``components/examples`` as ``BODY.NAME`` (the body's schema and the
    example's name), and each operation's picker refers to it by ``$ref``."""
    users: dict[tuple[str, str], list[tuple[dict[str, Any], str]]] = {}
    for item in schema["paths"].values():
        for operation in item.values():
            for content in operation.get("requestBody", {}).get("content", {}).values():
                ref = content.get("schema", {}).get("$ref", "")
                body = ref.rpartition("/")[2] or operation["operationId"]
                for name, example in content.get("examples", {}).items():
                    key = (f"{body}.{name}", json.dumps(example, sort_keys=True))
                    users.setdefault(key, []).append((content["examples"], name))
    shared = schema["components"].setdefault("examples", {})
    for (ident, _), places in users.items():
        if len(places) < 2:
            continue
        assert ident not in shared, f"two different shared examples are named {ident}"
        shared[ident] = places[0][0][places[0][1]]
        for examples, name in places:
            examples[name] = {"$ref": f"#/components/examples/{ident}"}
    if not shared:
        del schema["components"]["examples"]


def refine(schema: dict[str, Any], keyed: bool = False) -> None:
    _security(schema, keyed)
    _problem_types(schema)
    _subject_forms(schema)
    _fields_parameter(schema)
    _query_limit(schema)
    _shared_examples(schema)
    _shared_problems(schema)


def _shared_problems(schema: dict[str, Any]) -> None:
    """An error response that several operations document alike (the same description,
    headers and example problem but for its ``instance``, the request's path) is written
    once, in ``components/responses`` as ``Problem<code>`` (``Problem<code>_<n>`` where one
    code has several forms), and each operation refers to it by ``$ref``; its example's
    ``instance`` is the first such operation's path."""
    users: dict[tuple[str, str], list[tuple[dict[str, Any], str]]] = {}
    for item in schema["paths"].values():
        for operation in item.values():
            responses = operation.get("responses", {})
            for code, response in responses.items():
                if code[:1] not in ("4", "5") or "$ref" in response:
                    continue
                generic = json.loads(json.dumps(response))
                for content in generic.get("content", {}).values():
                    content.get("example", {}).pop("instance", None)
                key = (code, json.dumps(generic, sort_keys=True))
                users.setdefault(key, []).append((responses, code))
    forms: dict[str, int] = {}
    for code, _ in users:
        forms[code] = forms.get(code, 0) + 1
    shared = schema["components"].setdefault("responses", {})
    seen: dict[str, int] = {}
    for (code, _), places in users.items():
        if len(places) < 2:
            continue
        seen[code] = seen.get(code, 0) + 1
        ident = f"Problem{code}" if forms[code] == 1 else f"Problem{code}_{seen[code]}"
        first_responses, first_code = places[0]
        shared[ident] = first_responses[first_code]
        for responses, c in places:
            responses[c] = {"$ref": f"#/components/responses/{ident}"}
    if not shared:
        del schema["components"]["responses"]


def render(schema: dict[str, Any]) -> str:
    """The committed form: two-space indents, sorted keys, UTF-8, a final newline; an
    array of scalars (a vector, a point, a polygon's corner, an enum) on one line."""
    return _render(schema, "") + "\n"


def _is_scalar(value: Any) -> bool:
    return value is None or isinstance(value, int | float | str)


def _render(value: Any, indent: str) -> str:
    inner = indent + "  "
    if isinstance(value, dict) and value:
        items = (f"{inner}{json.dumps(k, ensure_ascii=False)}: {_render(value[k], inner)}"
                 for k in sorted(value))  # fmt: skip
        return "{\n" + ",\n".join(items) + f"\n{indent}}}"
    if isinstance(value, list) and value and not all(_is_scalar(v) for v in value):
        return "[\n" + ",\n".join(inner + _render(v, inner) for v in value) + f"\n{indent}]"
    return json.dumps(value, ensure_ascii=False)
