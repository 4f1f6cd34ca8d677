"""Property tests through HTTP: any valid task is answered by the schema, anything else is
a client error naming a field; nothing a client sends gets a 500. Then schemathesis over
the committed schema (openapi/openapi.json): every operation, a fixed seed, 300 fuzzed
cases per operation on top of the schema's examples and coverage cases (about 30 s)."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path
from typing import Any

import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from schemathesis import checks
from schemathesis.core.parameters import ParameterLocation

from app import examples
from app.main import create_app
from app.routes.motions import CSV_QUERY_FIELDS
from app.settings import Settings
from tests import support
from tests.conftest import READY_TIMEOUT_S

FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
ENDPOINTS = (
    "/v1/analyses",
    "/v1/analyses:batch",
    "/v1/lowback/l4l5",
    "/v1/figures/posture",
    "/v1/motions",
    "/v1/figures/motion",
)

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


# --- schemathesis: requests generated from the COMMITTED schema --------------------------------
#
# Every operation of openapi/openapi.json, in process (ASGI, the app's lifespan runs), with a
# fixed seed: positive cases (valid by the schema) and negative ones (not), from the schema's
# examples, its coverage scenarios (boundaries, missing and unexpected parts, other methods)
# and fuzzing. Every response is checked by schemathesis' checks: no 5xx, a documented status,
# a documented content type and headers, the response schema, valid data accepted, invalid
# data rejected. Two checks are replaced below, each for one operation and one reason that
# JSON Schema cannot express.

SEED = 20_240_611
EXAMPLES_PER_OPERATION = 300  # the fuzzing phase's budget; examples and coverage come on top

SCHEMA_FILE = Path(__file__).resolve().parents[1] / "openapi" / "openapi.json"
FUZZ_CONFIG = schemathesis.Config.from_dict(
    {
        "seed": SEED,
        "generation": {
            "mode": "all",
            "max-examples": EXAMPLES_PER_OPERATION,
            "database": "none",  # the same cases on every run: no replay of past failures
        },
        "phases": {"stateful": {"enabled": False}},  # no links between the operations
        # a prediction solves an optimisation (about a second, more for a slow lift): its
        # examples and a few fuzzed cases here, so that this test keeps its budget (its
        # 422s are each tested in tests/test_predict.py)
        "operations": [
            {
                "include-path": "/v1/motions:predict",
                "request-timeout": 300,  # a slow lift's two starts, on a loaded machine
                "generation": {"max-examples": 10},
                "phases": {"coverage": {"enabled": False}},
            }
        ],
    }
)
fuzz_schema = schemathesis.openapi.from_path(SCHEMA_FILE, config=FUZZ_CONFIG)
fuzz_schema.app = create_app(Settings(batch_processes=1))  # its batches are small

# Rules of a valid task that involve two fields at once, which JSON Schema cannot state:
# (pointer, problem type) of the 422 each gives. The schema documents both (the 422 of
# POST /v1/analyses, the descriptions of hand_loads and CustomLimits).
CROSS_FIELD_RULES = {
    ("/hand_loads", "urn:ssp:problem:invalid-task"),  # loads that lift the subject off the ground
    ("/options/limits/action_n", "urn:ssp:problem:validation-error"),  # action_n < maximum_n
    # upper_pct < design_pct
    ("/options/strength/limits/upper_pct", "urn:ssp:problem:validation-error"),
    # docs/model.md §19: the exertions fit in the cycle; a motion takes no options.fatigue;
    # the max-load criterion fatigue needs the task's options.fatigue
    ("/options/fatigue/exertion_duration_s", "urn:ssp:problem:validation-error"),
    ("/options/fatigue/cycle_time_s", "urn:ssp:problem:validation-error"),  # within the day
    ("/options/fatigue", "urn:ssp:problem:validation-error"),
    ("/criteria", "urn:ssp:problem:validation-error"),
}


def _problem_pointers(response: schemathesis.Response) -> set[tuple[str, str]]:
    body = response.json()
    return {(e["pointer"], body["type"]) for e in body["errors"]}


def valid_tasks_are_analysed(ctx, response, case) -> bool | None:
    """positive_data_acceptance for POST /v1/analyses (and its figure): a task valid by the
    schema is analysed, unless it breaks one of the CROSS_FIELD_RULES, and then the 422
    names only that rule."""
    if case.meta is None or not case.meta.generation.mode.is_positive:
        return None
    if 200 <= response.status_code < 300:
        return True
    assert response.status_code == 422, (response.status_code, response.text[:500])
    named = {(pointer.removeprefix("/task"), kind) for pointer, kind in _problem_pointers(response)}
    assert named
    # joint centres the schema allows can still be degenerate or give an angle out of its
    # range (docs/model.md §13): then the landmark is named
    named = {(p, k) for p, k in named if not (p.startswith("/landmarks/") and "validation" in k)}
    assert named <= CROSS_FIELD_RULES, named
    return True


# A motion valid by the schema can still break a rule that spans fields (a cut-off at or
# above half the rate, the options' rules above), give landmarks that make no posture
# (§13), or move so that a frame lifts off (random frames at random rates accelerate
# wildly): each a 422 naming it.
# A frame needs exactly one of posture and landmarks (`/frames/k/posture`), which the schema
# says in words only.
MOTION_FRAME_ERROR = re.compile(r"^/frames/\d+(/hand_loads|/posture|/landmarks/.*)?$")


def valid_motions_are_analysed(ctx, response, case) -> bool | None:
    """positive_data_acceptance for POST /v1/motions: a motion valid by the schema is
    analysed, or its 422 names only the cut-off or frames (landmarks, lift-off)."""
    if case.meta is None or not case.meta.generation.mode.is_positive:
        return None
    if 200 <= response.status_code < 300:
        return True
    assert response.status_code == 422, (response.status_code, response.text[:500])
    if case.media_type == "text/csv":
        # a schema-valid CSV body is any string; the rows it needs are in the operation's
        # description, and a string without them is a 422 saying what is missing
        assert response.json()["detail"], response.text[:500]
        return True
    errors = response.json()["errors"]
    if errors and all(e.get("parameter") in CSV_QUERY_FIELDS for e in errors):
        # a text/csv body's query parameters with a JSON body: refused, each by name (the
        # body gives its own; the schema cannot tie a parameter to one media type)
        assert all(e["pointer"] is None for e in errors), response.text[:500]
        assert all("is for a text/csv body" in e["message"] for e in errors), response.text[:500]
        return True
    for pointer, kind in _problem_pointers(response):
        assert (
            pointer == "/smoothing/cutoff_hz"
            or MOTION_FRAME_ERROR.match(pointer)
            or (pointer, kind) in CROSS_FIELD_RULES  # the options' own (a task's)
        ), pointer
    return True


# A prediction valid by the schema can still have boundaries the model cannot use (not
# sagittal, out of the joint ranges or balance, an unreachable grip target, the box in the
# knees, the floor or the shelf), too few frames, coefficient rows of the wrong length, a
# motion that lifts off, or the options' cross-field rules: each a 422 naming it.
PREDICT_ERROR = re.compile(
    r"^(/lift/(start|end)(/posture(/.*)?|/grip_m)|/lift/shelf|/lift/duration_s|/rate_hz"
    r"|/options/support|/prediction/coefficients_rad(/\w+(/\d+)?)?"
    r"|/options/strength/tables/\w+/mean_nm)$"  # §18.4: a caller's strength of 1 N·m at least
)


def valid_predictions_are_answered(ctx, response, case) -> bool | None:
    """positive_data_acceptance for POST /v1/motions:predict (docs/model.md §18)."""
    if case.meta is None or not case.meta.generation.mode.is_positive:
        return None
    if 200 <= response.status_code < 300:
        return True
    assert response.status_code == 422, (response.status_code, response.text[:500])
    for pointer, kind in _problem_pointers(response):
        assert PREDICT_ERROR.match(pointer) or (pointer, kind) in CROSS_FIELD_RULES, pointer
    return True


def valid_batches_are_answered(ctx, response, case) -> bool | None:
    """positive_data_acceptance for the batch and the import: a parameter of the other
    answer (`fields` for the CSV, `units` for the JSON), which the schema cannot tie to
    the Accept header, is the one 422 a valid request can get, naming it."""
    if case.meta is None or not case.meta.generation.mode.is_positive:
        return None
    if response.status_code == 422:
        errors = response.json().get("errors") or []
        if errors and all(
            e.get("parameter") in ("fields", "units")
            and e["message"] == "does not apply to this answer"
            for e in errors
        ):
            return True
    checks.positive_data_acceptance(ctx, response, case)
    return True


def invalid_batches_are_refused_or_answered_item_by_item(ctx, response, case) -> bool | None:
    """negative_data_rejection for POST /v1/analyses:batch. An invalid envelope or `fields`
    is a 4xx for the whole call; an invalid task inside `items` is, by design (API.md), that
    item's own problem in a 200, so there the response must carry an item error."""
    if case.meta is None or not case.meta.generation.mode.is_negative:
        return None
    if 400 <= response.status_code < 500:
        return True
    assert response.status_code == 200, (response.status_code, response.text[:500])
    if case.meta.is_negative_at(ParameterLocation.BODY):
        items = response.json()["items"]
        assert any("error" in item for item in items), (case.body, response.text[:500])
    else:  # the query: the built-in check knows that unknown parameters are ignored
        checks.negative_data_rejection(ctx, response, case)
    return True


@fuzz_schema.parametrize()
def test_schema_generated_requests_conform(case):
    excluded, extra = [], []
    if case.operation.label == "GET /readyz":
        # schemathesis starts the app's lifespan at the test's first request, and /readyz is
        # a documented 503 until the warm-up is done: wait for it, or the check for 5xx
        # fails whenever this is the first test of its process (the programs uncompiled)
        case.call()
        assert fuzz_schema.app.state.readiness.ready.wait(READY_TIMEOUT_S)
    if case.operation.label in (
        "POST /v1/analyses",
        "POST /v1/analyses:max-load",
        "POST /v1/figures/posture",
        "POST /v1/reports",
    ):
        excluded, extra = [checks.positive_data_acceptance], [valid_tasks_are_analysed]
    elif case.operation.label in ("POST /v1/motions", "POST /v1/figures/motion"):
        excluded, extra = [checks.positive_data_acceptance], [valid_motions_are_analysed]
    elif case.operation.label == "POST /v1/motions:predict":
        excluded, extra = [checks.positive_data_acceptance], [valid_predictions_are_answered]
    elif case.operation.label == "POST /v1/analyses:batch":
        excluded = [checks.negative_data_rejection, checks.positive_data_acceptance]
        extra = [invalid_batches_are_refused_or_answered_item_by_item, valid_batches_are_answered]
    elif case.operation.label == "POST /v1/imports/3dsspp":
        excluded, extra = [checks.positive_data_acceptance], [valid_batches_are_answered]
    response = case.call_and_validate(excluded_checks=excluded, additional_checks=extra)
    assert response.status_code < 500, response.text[:300]
