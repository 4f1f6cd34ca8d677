"""Property tests through HTTP: any valid task is answered by the schema, anything else is
a client error naming a field; nothing a client sends gets a 500."""

from __future__ import annotations

import copy
import json
from typing import Any

import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app import examples
from app.main import create_app
from app.settings import Settings
from tests import support

FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
ENDPOINTS = ("/v1/analyses", "/v1/analyses:batch", "/v1/lowback/l4l5")

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)


@FUZZ
@given(task=support.tasks)
def test_any_valid_task_is_analysed_or_lifts_off(client, conforms, task):
    r = client.post("/v1/analyses", json=task)
    if r.status_code == 422:  # the one rejection a valid-looking task can get
        assert [e["pointer"] for e in r.json()["errors"]] == ["/hand_loads"]
    else:
        assert r.status_code == 200, r.text[:300]
        conforms("Analysis", r.json())


def _paths(value: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(value, dict):
        for k, v in value.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            out += _paths(v, (*prefix, i))
    return out


@st.composite
def mutated(draw: st.DrawFn) -> tuple[dict[str, Any], tuple]:
    """The API example with one place replaced by an arbitrary JSON value, or removed."""
    task = copy.deepcopy(examples.API_EXAMPLE)
    path = draw(st.sampled_from(_paths(task)[1:]))
    parent = task
    for key in path[:-1]:
        parent = parent[key]
    if draw(st.booleans()) and isinstance(parent, dict):
        del parent[path[-1]]
    else:
        parent[path[-1]] = draw(json_values)
    return task, path


@FUZZ
@given(case=mutated())
def test_a_mutated_task_is_a_200_or_names_what_is_wrong(client, problem, case):
    task, path = case
    r = client.post("/v1/analyses", json=task)
    if r.status_code != 200:
        body = problem(r, 422)
        assert body["errors"], body
        for error in body["errors"]:
            assert error["pointer"].startswith("/") and error["accepted"], error
        # the field changed, something inside it, or an object holding it is named
        changed = "".join(f"/{p}" for p in path)
        assert any(
            changed.startswith(e["pointer"]) or e["pointer"].startswith(changed)
            for e in body["errors"]
        ), (changed, body["errors"])


@FUZZ
@given(body=json_values, path=st.sampled_from(ENDPOINTS))
def test_any_json_body_is_answered_without_a_500(client, problem, body, path):
    r = client.post(
        path, content=json.dumps(body).encode(), headers={"content-type": "application/json"}
    )
    if r.status_code != 200:
        problem(r, r.status_code)
        assert 400 <= r.status_code < 500


@FUZZ
@given(raw=st.binary(max_size=64), path=st.sampled_from(ENDPOINTS))
def test_any_bytes_are_answered_without_a_500(client, problem, raw, path):
    r = client.post(path, content=raw, headers={"content-type": "application/json"})
    if r.status_code != 200:
        problem(r, r.status_code)
        assert 400 <= r.status_code < 500


# Schemathesis: requests generated from the served schema, every operation, and the
# service never answers them with a server error.
st_schema = schemathesis.openapi.from_asgi("/openapi.json", create_app(Settings.model_construct()))


@st_schema.parametrize()
@settings(max_examples=20, deadline=None, suppress_health_check=list(HealthCheck))
def test_schema_generated_requests_get_no_server_error(case):
    response = case.call()
    not_ready = case.path == "/readyz" and response.status_code == 503  # no lifespan here
    assert response.status_code < 500 or not_ready, response.text[:300]
