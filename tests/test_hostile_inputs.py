"""A catalogue of bad input, one test each: every one gets its 4xx problem+json, naming the
field by JSON pointer where there is one, and none gets a 500 or a hang.

tests/test_api_errors.py has the first cases of several kinds (one NaN, one string for a
number, one out-of-range angle, one unknown and one missing field, the size limits through
the ASGI client); this file fills in the rest: every angle field, every required field,
every object, every endpoint, and the raw-socket cases (a Content-Length over the limit
with no body sent, a chunked body) against a real uvicorn server.

The field lists are derived from the committed schema, so a field added to the API is
covered here without editing this file.
"""

from __future__ import annotations

import copy
import json
import socket
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from app import examples
from app.errors import MAX_FIELD_ERRORS
from app.middleware import (
    MOTION_PATHS,
    QUERY_MAX_BYTES,
    SINGLE_TASK_PATHS,
    TASK_MAX_BODY_BYTES,
)
from app.routes import ui

from .conftest import serving

JSON = {"content-type": "application/json"}
SCHEMA = json.loads(
    (Path(__file__).resolve().parents[1] / "openapi" / "openapi.json").read_text("utf-8")
)
COMPONENTS = SCHEMA["components"]["schemas"]

# A task with every field present (both hands, every option), and an L4/L5 load.
FULL_TASK: dict[str, Any] = {
    **copy.deepcopy(examples.API_EXAMPLE),
    "options": {
        "limits": "niosh",
        "support": "both",
        "trunk": {"depth_m": 0.22, "width_m": 0.32},
        "intensity_cap_n_per_cm2": 100,
    },
}
LOAD: dict[str, Any] = copy.deepcopy(examples.L4L5_EXAMPLES["api"]["value"])
ENDPOINTS = {  # path -> (a valid body, the body's schema component)
    "/v1/analyses": (FULL_TASK, "Task"),
    "/v1/lowback/l4l5": (LOAD, "L4L5Load"),
    "/v1/analyses:batch": ({"items": [FULL_TASK]}, "Batch"),
    "/v1/figures/posture": (FULL_TASK, "Task"),
}


# --- walking a body along its schema -------------------------------------------------------


def _component(prop: dict[str, Any]) -> str | None:
    for branch in [prop, *prop.get("anyOf", []), prop.get("items", {})]:
        if "$ref" in branch:
            return str(branch["$ref"].rsplit("/", 1)[1])
    return None


def _number(prop: dict[str, Any]) -> dict[str, Any] | None:
    for branch in [prop, *prop.get("anyOf", [])]:
        if branch.get("type") == "number":
            return branch
    return None


def fields(value: Any, component: str, at: tuple = ()) -> Iterator[tuple[tuple, str, dict]]:
    """(path, parent component, property schema) of every field present in ``value``."""
    schema = COMPONENTS[component]
    for name, sub in value.items():
        prop = schema["properties"][name]
        yield (*at, name), component, prop
        child = _component(prop)
        if isinstance(sub, dict) and child:
            yield from fields(sub, child, (*at, name))
        elif isinstance(sub, list) and child:
            for i, item in enumerate(sub):
                yield from fields(item, child, (*at, name, i))


def objects(value: Any, component: str, at: tuple = ()) -> Iterator[tuple[tuple, str]]:
    """(path, component) of ``value`` and every object in it."""
    yield at, component
    for path, _, prop in fields(value, component, at):
        child = _component(prop)
        node = get(value, path[len(at) :])
        if child and isinstance(node, dict):
            yield path, child


def get(value: Any, path: tuple) -> Any:
    for key in path:
        value = value[key]
    return value


def changed(body: Any, path: tuple, new: Any = None, *, delete: bool = False) -> Any:
    body = copy.deepcopy(body)
    parent = get(body, path[:-1])
    if delete:
        del parent[path[-1]]
    else:
        parent[path[-1]] = new
    return body


def pointer(path: tuple) -> str:
    return "".join(f"/{p}" for p in path)


ANGLES = [
    (path, _number(prop)["minimum"], _number(prop)["maximum"])  # type: ignore[index]
    for path, _, prop in fields(FULL_TASK, "Task")
    if path[-1].endswith("_deg")
]
REQUIRED = [
    (path, component)
    for path, component, _ in fields(FULL_TASK, "Task")
    if path[-1] in COMPONENTS[component].get("required", [])
]


def only_error(body: dict[str, Any]) -> dict[str, Any]:
    assert len(body["errors"]) == 1, body["errors"]
    return body["errors"][0]


def post_text(client, path: str, text: str | bytes):
    return client.post(
        path, content=text if isinstance(text, bytes) else text.encode(), headers=JSON
    )


def test_the_catalogue_covers_the_whole_task():
    assert len(ANGLES) == 19  # trunk 3, each side's arm 4 and legs 2, each hand load 2
    assert {p[1] for p, _, _ in ANGLES if p[0] == "posture"} == {"trunk", "right", "left"}
    assert {p[1] for p, _, _ in ANGLES if p[0] == "hand_loads"} == {"right", "left"}
    assert len(REQUIRED) >= 30


# --- NaN and infinity --------------------------------------------------------------------


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999", "-1e999"])
@pytest.mark.parametrize(
    ("path", "body_path", "expected_pointer"),
    [
        ("/v1/analyses", ("hand_loads", "left", "magnitude_n"), "/hand_loads/left/magnitude_n"),
        ("/v1/analyses", ("subject", "percentile"), "/subject/percentile"),
        ("/v1/lowback/l4l5", ("moment_nm", 1), "/moment_nm/1"),
        ("/v1/lowback/l4l5", ("trunk", "width_m"), "/trunk/width_m"),
    ],
)
def test_nan_and_infinity_literals_name_the_field(
    client, problem, literal, path, body_path, expected_pointer
):
    """NaN and Infinity are not JSON but common in clients' output; 1e999 overflows to
    infinity: each is a 422 at its field, not a 400 for the whole body and never a 500."""
    body, _ = ENDPOINTS[path]
    marker = 123456.25
    text = json.dumps(changed(body, body_path, marker)).replace(str(marker), literal)
    assert literal in text
    error = only_error(problem(post_text(client, path, text), 422, "validation-error"))
    assert error["pointer"] == expected_pointer
    assert "finite" in error["message"]


@pytest.mark.parametrize("literal", ["NaN", "Infinity"])
def test_nan_in_a_batch_item_is_that_items_error(client, conforms, literal):
    text = json.dumps({"items": [examples.WE1, examples.WE1]})
    text = text.replace('"flexion_deg": 90', f'"flexion_deg": {literal}', 1)
    r = post_text(client, "/v1/analyses:batch", text)
    assert r.status_code == 200
    first, second = r.json()["items"]
    assert first["error"]["errors"][0]["pointer"] == "/items/0/posture/trunk/flexion_deg"
    assert "finite" in first["error"]["errors"][0]["message"]
    assert "result" in second
    conforms("BatchResponse", r.json())


@pytest.mark.parametrize("text", ['"NaN"', '"Infinity"', '"nan"'])
def test_nan_as_a_string_is_not_a_number(client, problem, text):
    body = json.dumps(FULL_TASK).replace('"percentile": 50', f'"percentile": {text}')
    error = only_error(problem(post_text(client, "/v1/analyses", body), 422))
    assert (error["pointer"], error["message"]) == ("/subject/percentile", "must be a number")


# --- types ------------------------------------------------------------------------------------


NUMBERS = [
    ("/v1/analyses", ("subject", "percentile")),
    ("/v1/analyses", ("posture", "left", "forearm", "horizontal_deg")),
    ("/v1/analyses", ("hand_loads", "right", "magnitude_n")),
    ("/v1/analyses", ("options", "intensity_cap_n_per_cm2")),
    ("/v1/analyses", ("options", "trunk", "depth_m")),
    ("/v1/lowback/l4l5", ("force_n", 2)),
    ("/v1/lowback/l4l5", ("trunk", "depth_m")),
]


@pytest.mark.parametrize(("path", "body_path"), NUMBERS)
@pytest.mark.parametrize("value", ["50", "0", ""])
def test_a_string_for_a_number_is_422(client, problem, path, body_path, value):
    body, _ = ENDPOINTS[path]
    r = client.post(path, json=changed(body, body_path, value))
    error = only_error(problem(r, 422, "validation-error"))
    assert (error["pointer"], error["message"]) == (pointer(body_path), "must be a number")
    assert error["accepted"].startswith("a number")


@pytest.mark.parametrize(("path", "body_path"), NUMBERS)
@pytest.mark.parametrize("value", [True, False])
def test_a_boolean_for_a_number_is_422(client, problem, path, body_path, value):
    """JSON true is not 1: strict validation refuses it."""
    body, _ = ENDPOINTS[path]
    r = client.post(path, json=changed(body, body_path, value))
    error = only_error(problem(r, 422, "validation-error"))
    assert (error["pointer"], error["message"]) == (pointer(body_path), "must be a number")


@pytest.mark.parametrize("value", [None, [], {}, 0, True])
def test_a_wrong_type_for_a_string_field_is_422(client, problem, value):
    r = client.post("/v1/analyses", json=changed(FULL_TASK, ("subject", "sex"), value))
    error = only_error(problem(r, 422))
    assert error["pointer"] == "/subject/sex"
    assert error["accepted"] == '"male" | "female"'


@pytest.mark.parametrize(
    ("body_path", "value"),
    [(("posture", "trunk"), []), (("posture",), "erect"), (("hand_loads", "left"), 5)],
)
def test_a_wrong_type_for_an_object_is_422(client, problem, body_path, value):
    r = client.post("/v1/analyses", json=changed(FULL_TASK, body_path, value))
    error = only_error(problem(r, 422))
    assert error["pointer"] == pointer(body_path)
    assert error["message"] == "must be an object"


# --- ranges -----------------------------------------------------------------------------------


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("magnitude", [-1, -0.001, -1e300])
def test_a_negative_magnitude_is_422(client, problem, side, magnitude):
    body = changed(FULL_TASK, ("hand_loads", side, "magnitude_n"), magnitude)
    error = only_error(problem(client.post("/v1/analyses", json=body), 422, "validation-error"))
    assert error == {
        "pointer": f"/hand_loads/{side}/magnitude_n",
        "message": f"{magnitude:g} is out of range",
        "accepted": "a number from 0 to 4448 N",
    }


@pytest.mark.parametrize(
    ("path", "body_path"),
    [
        ("/v1/analyses", ("options", "trunk", "depth_m")),
        ("/v1/analyses", ("options", "intensity_cap_n_per_cm2")),
        ("/v1/lowback/l4l5", ("trunk", "width_m")),
        ("/v1/lowback/l4l5", ("intensity_cap_n_per_cm2",)),
    ],
)
def test_a_negative_size_is_422(client, problem, path, body_path):
    body, _ = ENDPOINTS[path]
    error = only_error(problem(client.post(path, json=changed(body, body_path, -0.2)), 422))
    assert (error["pointer"], error["message"]) == (pointer(body_path), "-0.2 is out of range")


@pytest.mark.parametrize(
    ("body_path", "value", "said"),
    [
        (("posture", "trunk", "flexion_deg"), 180.0000001, "180.0000001"),
        (("subject", "percentile"), 99.0000004, "99.0000004"),
        (("posture", "trunk", "flexion_deg"), 200.0, "200"),  # a round value stays short
    ],
)
def test_a_value_just_past_its_bound_is_said_as_sent(client, problem, body_path, value, said):
    """The message does not round the value onto its bound ("180 is out of range" beside
    "a number from 0 to 180")."""
    r = client.post("/v1/analyses", json=changed(FULL_TASK, body_path, value))
    error = only_error(problem(r, 422, "validation-error"))
    assert error["message"] == f"{said} is out of range"


def _angle_id(case: tuple) -> str:
    return pointer(case[0])


@pytest.mark.parametrize("beyond", ["below", "above"])
@pytest.mark.parametrize("angle", ANGLES, ids=_angle_id)
def test_each_angle_out_of_range_is_422_naming_it(client, problem, angle, beyond):
    path, lo, hi = angle
    value = lo - 0.5 if beyond == "below" else hi + 0.5
    r = client.post("/v1/analyses", json=changed(FULL_TASK, path, value))
    assert only_error(problem(r, 422, "validation-error")) == {
        "pointer": pointer(path),
        "message": f"{value:g} is out of range",
        "accepted": f"a number from {lo:g} to {hi:g} deg",
    }


@pytest.mark.parametrize("end", ["min", "max"])
@pytest.mark.parametrize("angle", ANGLES, ids=_angle_id)
def test_each_angle_at_its_limit_is_accepted(client, angle, end):
    """The documented ranges are closed: the limits themselves are analysed."""
    path, lo, hi = angle
    body = changed(FULL_TASK, path, lo if end == "min" else hi)
    r = client.post("/v1/analyses", json=body)
    assert r.status_code == 200, r.text[:300]


# --- missing and unknown fields -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "component"), REQUIRED, ids=lambda c: pointer(c) if isinstance(c, tuple) else ""
)
def test_each_required_field_missing_is_422_naming_it(client, problem, path, component):
    r = client.post("/v1/analyses", json=changed(FULL_TASK, path, delete=True))
    error = only_error(problem(r, 422, "validation-error"))
    assert (error["pointer"], error["message"]) == (pointer(path), "is required")
    assert error["accepted"]


@pytest.mark.parametrize(
    ("endpoint", "path"),
    [
        ("/v1/lowback/l4l5", ("force_n",)),
        ("/v1/lowback/l4l5", ("moment_nm",)),
        ("/v1/lowback/l4l5", ("trunk", "depth_m")),
        ("/v1/analyses:batch", ("items",)),
    ],
)
def test_a_required_field_missing_elsewhere_is_422(client, problem, endpoint, path):
    body, _ = ENDPOINTS[endpoint]
    error = only_error(problem(client.post(endpoint, json=changed(body, path, delete=True)), 422))
    assert (error["pointer"], error["message"]) == (pointer(path), "is required")


def test_a_required_field_missing_in_a_batch_item_is_that_items_error(client):
    body = {"items": [changed(FULL_TASK, ("posture", "trunk"), delete=True), FULL_TASK]}
    first, second = client.post("/v1/analyses:batch", json=body).json()["items"]
    assert [e["pointer"] for e in first["error"]["errors"]] == ["/items/0/posture/trunk"]
    assert "result" in second


OBJECTS = [
    (endpoint, path, component)
    for endpoint, (body, root) in ENDPOINTS.items()
    for path, component in objects(body, root)
]


@pytest.mark.parametrize(
    ("endpoint", "path", "component"), OBJECTS, ids=[f"{e}{pointer(p)}" for e, p, _ in OBJECTS]
)
def test_an_unknown_field_in_each_object_is_named(client, problem, endpoint, path, component):
    body, _ = ENDPOINTS[endpoint]
    r = client.post(endpoint, json=changed(body, (*path, "zz~top/x"), 1))
    if endpoint.endswith(":batch") and path[:1] == ("items",):  # inside an item: its own error
        assert r.status_code == 200
        (item,) = r.json()["items"]
        error = only_error(item["error"])
    else:
        error = only_error(problem(r, 422, "validation-error"))
    assert error["pointer"] == pointer(path) + "/zz~0top~1x"  # RFC 6901 escapes
    assert error["message"] == "is not a known field"
    assert error["accepted"] == "one of " + ", ".join(p for p in _python_order(component))


def _python_order(component: str) -> list[str]:
    """The fields of a component in the order the models declare them (the schema sorts them)."""
    from app import schemas

    model = getattr(schemas, component)
    return list(model.model_fields)


# --- empty, wrongly typed and malformed bodies ----------------------------------------------------


@pytest.mark.parametrize("endpoint", ENDPOINTS)
def test_an_empty_body_is_422_on_every_endpoint(client, problem, endpoint):
    error = only_error(problem(client.post(endpoint, headers=JSON), 422, "validation-error"))
    assert (error["pointer"], error["message"]) == ("", "a request body is required")


@pytest.mark.parametrize("endpoint", ENDPOINTS)
@pytest.mark.parametrize("text", [b" ", b"\n\t ", b"{", b"{}}", b"[1,]", b"{'a': 1}", b"nul"])
def test_a_body_that_is_not_json_is_400(client, problem, endpoint, text):
    error = only_error(problem(post_text(client, endpoint, text), 400, "invalid-json"))
    assert error["pointer"] == ""


@pytest.mark.parametrize("endpoint", ENDPOINTS)
@pytest.mark.parametrize(
    "content_type",
    ["application/xml", "multipart/form-data; boundary=x", "text/json", "application/jsonx"],
)
def test_a_wrong_content_type_is_415_on_every_endpoint(client, problem, endpoint, content_type):
    body, _ = ENDPOINTS[endpoint]
    r = client.post(
        endpoint, content=json.dumps(body).encode(), headers={"content-type": content_type}
    )
    error = only_error(problem(r, 415, "unsupported-media-type"))
    assert error["pointer"] == ""


@pytest.mark.parametrize("endpoint", ENDPOINTS)
@pytest.mark.parametrize(
    "bad",
    [
        b"\x80",  # a continuation byte alone
        b"\xc0\xaf",  # an overlong encoding of /
        b"\xed\xa0\x80",  # a UTF-16 surrogate, encoded
        b"\xf5\x80\x80\x80",  # beyond U+10FFFF
        b"\xe2\x82",  # a sequence cut short
    ],
)
def test_invalid_utf8_is_400_on_every_endpoint(client, problem, endpoint, bad):
    body, _ = ENDPOINTS[endpoint]
    text = json.dumps(body).encode().replace(b'"', b'"' + bad, 1)
    error = only_error(problem(post_text(client, endpoint, text), 400, "invalid-encoding"))
    assert error["pointer"] == ""
    assert "UTF-8" in error["accepted"]


# --- deep and long bodies ---------------------------------------------------------------------


@pytest.mark.parametrize("endpoint", ENDPOINTS)
@pytest.mark.parametrize("opener,closer", [(b"[", b"]"), (b'{"a":', b"}")])
def test_deep_nesting_within_the_size_limit_is_a_quick_400(
    client, problem, endpoint, opener, closer
):
    """As deep as the endpoint's size limit allows (100 000 levels for the batch): the
    parser refuses it, no RecursionError reaches anyone, and the answer comes at once (a
    recursive validator would take seconds, or crash the worker)."""
    depth = (
        100_000
        if endpoint.endswith(":batch")
        else (TASK_MAX_BODY_BYTES - 1) // (len(opener) + len(closer))
    )
    text = opener * depth + b"1" + closer * depth
    body = problem(post_text(client, endpoint, text), 400, "invalid-json")
    assert only_error(body)["pointer"] == ""
    assert "deep" in body["detail"]


def test_deep_nesting_inside_a_field_names_the_field(client, problem):
    text = json.dumps(FULL_TASK).replace('"sex": "male"', '"sex": ' + "[" * 500 + "]" * 500)
    error = only_error(problem(post_text(client, "/v1/analyses", text), 422))
    assert error["pointer"] == "/subject/sex"


def test_a_long_string_is_named_not_echoed(client, problem):
    long = "m" * (TASK_MAX_BODY_BYTES - 2000)
    r = client.post("/v1/analyses", json=changed(FULL_TASK, ("subject", "sex"), long))
    error = only_error(problem(r, 422))
    assert error["pointer"] == "/subject/sex"
    assert len(r.content) < 2000  # the answer does not carry the input back


def test_a_long_array_for_a_vector_is_422(client, problem):
    body = changed(LOAD, ("force_n",), [0.0] * 10_000)
    error = only_error(problem(client.post("/v1/lowback/l4l5", json=body), 422))
    assert error["pointer"] == "/force_n"
    assert len(error["message"]) < 200


def test_a_long_number_literal_is_read_as_its_value(client):
    text = json.dumps(FULL_TASK).replace('"flexion_deg": 48', '"flexion_deg": 48.' + "0" * 30_000)
    assert len(text) < TASK_MAX_BODY_BYTES
    r = post_text(client, "/v1/analyses", text)
    assert r.status_code == 200, r.text[:300]


def test_an_integer_beyond_pythons_digit_limit_is_an_invalid_json_problem(client, problem):
    """Python refuses to convert integers of more than 4300 digits (a ValueError, not a
    JSONDecodeError): still the invalid-json 400, not FastAPI's generic one or a 500."""
    text = json.dumps(FULL_TASK).replace('"flexion_deg": 48', '"flexion_deg": 1' + "0" * 5000)
    body = problem(post_text(client, "/v1/analyses", text), 400, "invalid-json")
    assert only_error(body)["pointer"] == ""


def test_a_long_batch_of_bad_items_answers_each(client, conforms):
    r = client.post("/v1/analyses:batch", json={"items": [None] * 2000})
    assert r.status_code == 200
    items = r.json()["items"]
    assert [it["index"] for it in items] == list(range(2000))
    assert {it["error"]["errors"][0]["pointer"] for it in items[:3]} == {
        "/items/0",
        "/items/1",
        "/items/2",
    }
    conforms("BatchResponse", {"items": items[:50]})


def test_a_single_task_body_over_its_limit_is_413(client, problem):
    """A task is a few hundred bytes; its endpoints take 64 KiB, the batch the full limit."""
    text = json.dumps({**FULL_TASK, "padding": "x" * TASK_MAX_BODY_BYTES})
    assert ui.VIEW_PATH in SINGLE_TASK_PATHS  # the page's own endpoint, not in the schema
    for endpoint in SINGLE_TASK_PATHS:
        body = problem(post_text(client, endpoint, text), 413, "content-too-large")
        assert str(TASK_MAX_BODY_BYTES) in only_error(body)["accepted"]
    # every operation that takes a body has its limit chosen: a task's, or a larger one
    larger = {"/v1/analyses:batch", "/v1/imports/3dsspp", *MOTION_PATHS}
    posts = {p for p, ops in client.app.openapi()["paths"].items() if "post" in ops}
    assert posts <= set(SINGLE_TASK_PATHS) | larger, posts - set(SINGLE_TASK_PATHS) - larger
    r = post_text(
        client,
        "/v1/analyses:batch",
        json.dumps({"items": [FULL_TASK], "pad": "x" * TASK_MAX_BODY_BYTES}),
    )
    assert r.status_code == 422  # read and validated: only the unknown field is wrong


# --- many errors at once ------------------------------------------------------------------------


def test_many_bad_fields_list_the_first_ones(client, problem):
    body = {**FULL_TASK, **{f"unknown_{i}": i for i in range(2000)}}
    assert len(json.dumps(body)) < TASK_MAX_BODY_BYTES
    problem_body = problem(client.post("/v1/analyses", json=body), 422, "validation-error")
    assert len(problem_body["errors"]) == MAX_FIELD_ERRORS
    assert problem_body["errors"][0]["pointer"] == "/unknown_0"
    assert problem_body["detail"].startswith(f"more than {MAX_FIELD_ERRORS} fields")


def test_a_batch_envelope_with_a_great_many_unknown_fields_is_refused_at_once(client, problem):
    """A million unknown keys fit in the batch's 16 MiB; each would be its own validation
    error. The envelope's keys are screened first: the same 422, listing the first ones."""
    body = {"items": [FULL_TASK], **{f"k{i}": 0 for i in range(200_000)}}
    problem_body = problem(client.post("/v1/analyses:batch", json=body), 422, "validation-error")
    assert [e["pointer"] for e in problem_body["errors"][:2]] == ["/k0", "/k1"]
    assert len(problem_body["errors"]) == MAX_FIELD_ERRORS
    assert {e["accepted"] for e in problem_body["errors"]} == {"one of items"}
    assert problem_body["detail"].startswith("more than")


def test_a_few_unknown_envelope_fields_are_named_with_the_other_errors(client, problem):
    body = {"items": "not a list", "a": 1, "b": 2}
    errors = problem(client.post("/v1/analyses:batch", json=body), 422)["errors"]
    assert sorted(e["pointer"] for e in errors) == ["/a", "/b", "/items"]


def test_a_query_string_over_its_limit_is_414(client, problem):
    fields = ",".join(["balance.status"] * (QUERY_MAX_BYTES // 15 + 1))
    r = client.post(f"/v1/analyses:batch?fields={fields}", json={"items": [FULL_TASK]})
    body = problem(r, 414, "query-too-long")
    assert only_error(body)["accepted"] == f"at most {QUERY_MAX_BYTES} bytes"


def test_a_long_list_of_bad_fields_paths_lists_the_first_ones(client, problem):
    fields = ",".join(f"no.such.path{i}" for i in range(500))
    body = problem(client.post(f"/v1/analyses:batch?fields={fields}", json={"items": []}), 422)
    assert len(body["errors"]) == MAX_FIELD_ERRORS
    assert "of 500 errors" in body["detail"]


def test_every_fields_path_at_once_is_within_the_query_limit(client):
    from urllib.parse import quote

    from app.selection import known_paths

    fields = quote(",".join(sorted(known_paths())))
    assert len(f"fields={fields}") < QUERY_MAX_BYTES
    r = client.post(f"/v1/analyses:batch?fields={fields}", json={"items": [FULL_TASK]})
    assert r.status_code == 200
    assert "result" in r.json()["items"][0]


# --- the same limits over a real socket -----------------------------------------------------------

SOCKET_TIMEOUT_S = 10  # a guard against a hung exchange, not a measurement
SMALL_LIMIT = 8192


@pytest.fixture(scope="module")
def server() -> Iterator[int]:
    """uvicorn on a free loopback port, in a thread, with an 8 KiB body limit."""
    from app.main import create_app
    from app.settings import Settings

    app = create_app(Settings(max_body_bytes=SMALL_LIMIT, batch_processes=1))
    with serving(app) as port:
        yield port


def _read_response(s: socket.socket) -> tuple[int, dict[str, str], bytes]:
    data = b""
    while b"\r\n\r\n" not in data:
        more = s.recv(65536)
        assert more, data
        data += more
    raw_head, _, body = data.partition(b"\r\n\r\n")
    lines = raw_head.decode("latin-1").split("\r\n")
    headers = {k.lower(): v.strip() for k, _, v in (line.partition(":") for line in lines[1:])}
    while len(body) < int(headers["content-length"]):
        more = s.recv(65536)
        assert more, body
        body += more
    return int(lines[0].split()[1]), headers, body


def exchange(
    port: int, head: bytes, chunks: list[bytes] = (), then: bytes | None = None
) -> tuple[int, dict[str, str], bytes, int | None]:
    """Send ``head`` and ``chunks`` (stopping if the server stops reading); the status,
    headers and body of the answer, and the status of ``then`` sent next on the same
    connection (keep-alive)."""
    with socket.create_connection(("127.0.0.1", port), timeout=SOCKET_TIMEOUT_S) as s:
        s.sendall(head)
        for chunk in chunks:
            try:
                s.sendall(chunk)
            except OSError:  # refused midway: the server answered and closed
                break
        status, headers, body = _read_response(s)
        next_status = None
        if then is not None:
            s.sendall(then)
            next_status = _read_response(s)[0]
    return status, headers, body, next_status


LIVEZ = b"GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"


def _head(path: str, extra: str) -> bytes:
    return (
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n{extra}\r\n"
    ).encode()


def test_a_declared_length_over_the_limit_is_refused_before_the_body_is_sent(server, conforms):
    """Only the headers are sent: the 413 comes without waiting for a single body byte."""
    status, headers, body, _ = exchange(
        server, _head("/v1/analyses:batch", "Content-Length: 1000000000\r\n")
    )
    assert status == 413
    assert headers["content-type"] == "application/problem+json"
    assert headers["connection"] == "close"  # the unread body cannot be skipped
    problem_body = json.loads(body)
    assert problem_body["type"] == "urn:ssp:problem:content-too-large"
    conforms("Problem", problem_body)


def test_a_chunked_body_over_the_limit_is_cut_off(server):
    """No Content-Length: the bytes are counted as they arrive, and the connection closes."""
    chunk = b"%x\r\n%s\r\n" % (1024, b" " * 1024)
    status, headers, body, _ = exchange(
        server, _head("/v1/analyses:batch", "Transfer-Encoding: chunked\r\n"), [chunk] * 64
    )
    assert status == 413
    assert json.loads(body)["detail"] == (
        f"the body is over {SMALL_LIMIT} bytes; the limit is {SMALL_LIMIT} bytes"
    )
    assert headers["connection"] == "close"


def test_a_chunked_body_within_the_limit_is_analysed(server):
    text = json.dumps({"items": [FULL_TASK]}).encode()
    chunks = [
        b"%x\r\n%s\r\n" % (len(text[i : i + 100]), text[i : i + 100])
        for i in range(0, len(text), 100)
    ]
    status, _, body, then = exchange(
        server,
        _head("/v1/analyses:batch", "Transfer-Encoding: chunked\r\n"),
        [*chunks, b"0\r\n\r\n"],
        then=LIVEZ,
    )
    assert status == 200, body[:300]
    assert "result" in json.loads(body)["items"][0]
    assert then == 200  # the connection carries the next request as usual


def test_a_length_that_lies_short_is_a_client_error(server):
    """Content-Length says less than is sent: the body read is the declared part (not JSON)."""
    text = json.dumps(FULL_TASK).encode()
    status, headers, _, _ = exchange(
        server, _head("/v1/analyses", f"Content-Length: {len(text) // 2}\r\n") + text
    )
    assert 400 <= status < 500
    # With h11 the app answers the declared half (a problem: not JSON); httptools (the
    # production stack, uvicorn[standard]) rejects the stream at the HTTP layer first,
    # with its own plain-text 400, before any application code runs.
    assert headers["content-type"] in ("application/problem+json", "text/plain; charset=utf-8")
