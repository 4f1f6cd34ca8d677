"""Every class of bad request gets its RFC 9457 problem, naming the field; never a 500."""

from __future__ import annotations

import copy
import json
import logging
import threading

import pytest

import ssp_core
from app import examples

JSON = {"content-type": "application/json"}


def task(**changes: object) -> dict:
    """WE1 with ``changes`` applied at dotted paths."""
    t = copy.deepcopy(examples.WE1)
    for path, value in changes.items():
        *parents, leaf = path.split("__")
        node = t
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return t


def only_error(body: dict) -> dict:
    assert len(body["errors"]) == 1, body["errors"]
    return body["errors"][0]


def test_malformed_json_is_400(client, problem, conforms):
    r = client.post("/v1/analyses", content=b'{"subject": {"sex": "male",}', headers=JSON)
    body = problem(r, 400, "invalid-json")
    assert only_error(body)["pointer"] == ""
    assert "line 1" in body["detail"]
    conforms("Problem", body)


def test_invalid_utf8_is_400(client, problem):
    r = client.post("/v1/analyses", content=b'{"subject": "\xff\xfe"}', headers=JSON)
    body = problem(r, 400, "invalid-encoding")
    assert "UTF-8" in only_error(body)["accepted"]


def test_wrong_type_is_422_naming_the_field(client, problem, conforms):
    r = client.post("/v1/analyses", json=task(posture__trunk__flexion_deg="90"))
    body = problem(r, 422, "validation-error")
    assert only_error(body) == {
        "pointer": "/posture/trunk/flexion_deg",
        "message": "must be a number",
        "accepted": "a number from 0 to 180 deg",
    }
    conforms("Problem", body)


def test_out_of_range_is_422_with_the_accepted_range(client, problem):
    r = client.post(
        "/v1/analyses",
        json=task(posture__right__upper_arm={"vertical_deg": -91, "horizontal_deg": 90}),
    )
    assert only_error(problem(r, 422)) == {
        "pointer": "/posture/right/upper_arm/vertical_deg",
        "message": "-91 is out of range",
        "accepted": "a number from -90 to 90 deg",
    }


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_nan_and_infinity_are_422_naming_the_field(client, problem, literal):
    text = json.dumps(task()).replace('"flexion_deg": 90', f'"flexion_deg": {literal}')
    assert literal in text
    r = client.post("/v1/analyses", content=text.encode(), headers=JSON)
    error = only_error(problem(r, 422, "validation-error"))
    assert error["pointer"] == "/posture/trunk/flexion_deg"
    assert "finite" in error["message"]


def test_unknown_field_is_422(client, problem):
    t = task()
    t["posture"]["trunk"]["flexion"] = 90
    error = only_error(problem(client.post("/v1/analyses", json=t), 422))
    assert error["pointer"] == "/posture/trunk/flexion"
    assert error["message"] == "is not a known field"
    assert "flexion_deg" in error["accepted"]


def test_missing_field_is_422(client, problem):
    t = task()
    del t["posture"]["left"]["lower_leg_deg"]
    error = only_error(problem(client.post("/v1/analyses", json=t), 422))
    assert error["pointer"] == "/posture/left/lower_leg_deg"
    assert error["message"] == "is required"
    assert error["accepted"] == "a number from 0 to 180 deg"


def test_every_bad_field_is_named(client, problem):
    t = task(posture__trunk__flexion_deg=-1, posture__trunk__axial_rotation_deg=100)
    del t["posture"]["right"]
    body = problem(client.post("/v1/analyses", json=t), 422)
    assert sorted(e["pointer"] for e in body["errors"]) == [
        "/posture/right",
        "/posture/trunk/axial_rotation_deg",
        "/posture/trunk/flexion_deg",
    ]
    assert body["detail"].startswith("3 fields")


def test_percentile_and_stature_together_is_422(client, problem):
    t = task(subject={"sex": "male", "percentile": 50, "stature_m": 1.8, "mass_kg": 80})
    error = only_error(problem(client.post("/v1/analyses", json=t), 422))
    assert error["pointer"] == "/subject/percentile"
    assert "not both" in error["message"]
    assert error["accepted"] == "percentile alone, or stature_m with mass_kg"


@pytest.mark.parametrize(
    ("subject", "pointer"),
    [
        ({"sex": "male"}, "/subject/percentile"),
        ({"sex": "male", "stature_m": 1.8}, "/subject/mass_kg"),
        ({"sex": "other", "percentile": 50}, "/subject/sex"),
    ],
)
def test_incomplete_subject_is_422(client, problem, subject, pointer):
    error = only_error(problem(client.post("/v1/analyses", json=task(subject=subject)), 422))
    assert error["pointer"] == pointer


@pytest.mark.parametrize(
    ("limits", "pointer", "accepted"),
    [
        ("osha", "/options/limits", '"niosh" | "3dsspp"'),
        (5, "/options/limits", '"niosh" | "3dsspp" | {"action_n", "maximum_n"}'),
        ({"action_n": 6000, "maximum_n": 3000}, "/options/limits/action_n", None),
        ({"action_n": 3000}, "/options/limits/maximum_n", "a number above 0 and at most 20000 N"),
    ],
)
def test_bad_limits_are_422(client, problem, limits, pointer, accepted):
    t = task(options={"limits": limits})
    error = only_error(problem(client.post("/v1/analyses", json=t), 422))
    assert error["pointer"] == pointer
    if accepted is not None:
        assert error["accepted"] == accepted


@pytest.mark.parametrize(
    "content_type",
    ["text/plain", "application/x-www-form-urlencoded", "application/json; charset=latin-1"],
)
def test_wrong_content_type_is_415(client, problem, content_type):
    r = client.post(
        "/v1/analyses", content=json.dumps(task()).encode(), headers={"content-type": content_type}
    )
    problem(r, 415, "unsupported-media-type")


def test_missing_content_type_with_a_body_is_415(client, problem):
    r = client.post("/v1/analyses", content=json.dumps(task()).encode())
    problem(r, 415, "unsupported-media-type")


def test_json_suffix_content_type_is_accepted(client):
    r = client.post(
        "/v1/analyses",
        content=json.dumps(task()).encode(),
        headers={"content-type": "application/merge-patch+json; charset=UTF-8"},
    )
    assert r.status_code == 200


def test_empty_body_is_422(client, problem):
    error = only_error(problem(client.post("/v1/analyses", headers=JSON), 422))
    assert error["pointer"] == ""
    assert error["message"] == "a request body is required"


def test_body_over_the_limit_by_content_length_is_413(make_client, problem):
    c = make_client(max_body_bytes=2048)
    big = json.dumps({"items": [task()] * 10}).encode()
    assert len(big) > 2048
    body = problem(
        c.post("/v1/analyses:batch", content=big, headers=JSON), 413, "content-too-large"
    )
    assert "2048" in body["errors"][0]["accepted"]
    # a small body still goes through
    assert c.post("/v1/analyses", json=task()).status_code == 200


def test_streamed_body_over_the_limit_is_413(make_client, problem):
    """No Content-Length (chunked): the bytes are counted as they arrive."""
    c = make_client(max_body_bytes=2048)
    chunk = json.dumps(task()).encode()
    sent = []

    def chunks():
        for _ in range(100):
            sent.append(len(chunk))
            yield chunk

    r = c.post("/v1/analyses", content=chunks(), headers=JSON)
    problem(r, 413, "content-too-large")


def test_batch_over_its_item_limit_is_413(make_client, problem):
    c = make_client(batch_max_items=3)
    body = problem(
        c.post("/v1/analyses:batch", json={"items": [task()] * 4}), 413, "batch-too-large"
    )
    assert body["errors"] == [
        {"pointer": "/items", "message": "has 4 items", "accepted": "at most 3 items"}
    ]
    assert c.post("/v1/analyses:batch", json={"items": [task()] * 3}).status_code == 200


def test_hand_loads_lifting_the_subject_is_422(client, problem, conforms):
    r = client.post("/v1/analyses", json=examples.LIFTED_OFF)
    body = problem(r, 422, "invalid-task")
    error = only_error(body)
    assert error["pointer"] == "/hand_loads"
    assert "lift" in error["message"]
    conforms("Problem", body)


def test_l4l5_vectors_are_checked(client, problem):
    load = copy.deepcopy(examples.L4L5_EXAMPLES["api"]["value"])
    load["force_n"] = [0, -450]
    error = only_error(problem(client.post("/v1/lowback/l4l5", json=load), 422))
    assert error["pointer"] == "/force_n"
    text = json.dumps({**load, "force_n": [0, 0, -450]}).replace("-450", "NaN")
    error = only_error(problem(client.post("/v1/lowback/l4l5", content=text, headers=JSON), 422))
    assert error["pointer"] == "/force_n/2"


def test_l4l5_load_out_of_range_is_422(client, problem):
    load = copy.deepcopy(examples.L4L5_EXAMPLES["api"]["value"])
    load["force_n"] = [2e6, 0, -450]
    error = only_error(problem(client.post("/v1/lowback/l4l5", json=load), 422))
    assert error["pointer"] == "/force_n/0"
    assert "20000" in error["accepted"]


def test_l4l5_requires_the_trunk(client, problem):
    load = copy.deepcopy(examples.L4L5_EXAMPLES["api"]["value"])
    del load["trunk"]
    assert (
        only_error(problem(client.post("/v1/lowback/l4l5", json=load), 422))["pointer"] == "/trunk"
    )


def test_not_found_is_a_problem(client, problem):
    body = problem(client.get("/v1/nothing"), 404)
    assert body["type"] == "about:blank"
    assert body["title"] == "Not Found"


def test_method_not_allowed_is_a_problem(client, problem):
    r = client.get("/v1/analyses")
    body = problem(r, 405)
    assert r.headers["allow"] == "POST"
    assert "POST" in body["detail"]


def test_unexpected_error_is_a_500_problem_without_the_trace(
    make_client, problem, monkeypatch, caplog
):
    def broken(_task):
        raise RuntimeError("secret internals")

    c = make_client(raise_server_exceptions=False)
    monkeypatch.setattr(ssp_core, "analyze", broken)
    with caplog.at_level(logging.ERROR, logger="app"):
        r = c.post("/v1/analyses", json=task())
    body = problem(r, 500, "internal-error")
    assert "secret" not in r.text
    assert any("secret internals" in str(rec.exc_info[1]) for rec in caplog.records if rec.exc_info)
    assert body["instance"] == "/v1/analyses"


def test_computation_over_the_time_limit_is_503(make_client, problem, monkeypatch):
    release = threading.Event()

    def stuck(_task):
        release.wait(30)
        raise RuntimeError("released")

    c = make_client(request_timeout_s=0.05)
    monkeypatch.setattr(ssp_core, "analyze", stuck)
    try:
        r = c.post("/v1/analyses", json=task())
    finally:
        release.set()
    body = problem(r, 503, "computation-timeout")
    assert r.headers["retry-after"] == "1"
    # one task: no advice to send fewer items, as a batch gets
    assert "try again shortly" in body["detail"] and "fewer items" not in body["detail"]


@pytest.mark.parametrize(
    "raw",
    [
        b"[" * 100_000 + b"]" * 100_000,  # nesting beyond any parser's depth
        b'{"subject": {"sex": "male", "percentile": 1' + b"0" * 400 + b"}}",  # a huge integer
        b'{"subject": {"\\ud800": 1}}',  # a lone surrogate in a key
        b"null",
        b'"a string"',
        b"[]",
        b"\xef\xbb\xbf{}",  # a UTF-8 byte-order mark
    ],
)
def test_odd_bodies_are_client_errors(client, problem, raw):
    for path in ("/v1/analyses", "/v1/analyses:batch", "/v1/lowback/l4l5"):
        r = client.post(path, content=raw, headers=JSON)
        assert 400 <= r.status_code < 500, (path, r.status_code, r.text[:200])
        problem(r, r.status_code)


def test_a_json_body_that_begins_with_a_byte_order_mark_is_read_as_without_it(client):
    """A task file saved by Notepad and sent as it is (curl --data-binary @task.json)."""
    raw = json.dumps(task()).encode()
    want = client.post("/v1/analyses", content=raw, headers=JSON)
    got = client.post("/v1/analyses", content=b"\xef\xbb\xbf" + raw, headers=JSON)
    assert got.status_code == want.status_code == 200, got.text
    assert got.json() == want.json()


# --- how a body is sent ---------------------------------------------------------------------


@pytest.mark.parametrize("coding", ["gzip", "br", "deflate"])
def test_a_compressed_body_is_415_not_misread(client, problem, coding):
    """A content coding is refused by name, whether the body is compressed or not: read
    as it is, a gzip body was a 400 'not UTF-8' and a plain one labelled gzip was taken."""
    import gzip

    plain = json.dumps(examples.WE1).encode()
    for body in (gzip.compress(plain), plain):
        r = client.post("/v1/analyses", content=body, headers={**JSON, "content-encoding": coding})
        err = only_error(problem(r, 415, "unsupported-media-type"))
        assert coding in err["message"] and err["accepted"].startswith("no Content-Encoding")
    ok = client.post(
        "/v1/analyses", content=plain, headers={**JSON, "content-encoding": "identity"}
    )
    assert ok.status_code == 200


@pytest.mark.parametrize(
    ("path", "media_type", "params"),
    [
        ("/v1/motions", "text/csv", {"rate_hz": "30"}),
        ("/v1/imports/3dsspp", "text/plain", {}),
    ],
)
def test_a_text_body_in_another_charset_is_415(client, problem, path, media_type, params):
    """Text bodies are read as UTF-8: one that declares another charset is refused (a
    Latin-1 file's accents would be misread), as a JSON body's is."""
    headers = {"content-type": f"{media_type}; charset=iso-8859-1"}
    r = client.post(path, params=params, content=b"x", headers=headers)
    err = only_error(problem(r, 415, "unsupported-media-type"))
    assert "iso-8859-1" in err["message"] and "UTF-8" in err["accepted"]


def test_a_csv_body_that_is_not_utf8_is_400_as_json_is(client, problem):
    r = client.post(
        "/v1/motions",
        params={"rate_hz": "30"},
        content=b"a,b\n\xff,1\n",
        headers={"content-type": "text/csv"},
    )
    body = problem(r, 400, "invalid-encoding")
    assert "byte 4" in body["detail"] and only_error(body)["pointer"] == ""


def test_the_415_of_an_operation_that_takes_csv_names_both_media_types(client, problem):
    r = client.post("/v1/motions", content=b"x", headers={"content-type": "text/plain"})
    err = only_error(problem(r, 415, "unsupported-media-type"))
    assert "application/json" in err["accepted"] and "text/csv" in err["accepted"]


def test_a_query_parameter_given_twice_is_a_422_naming_it(client, problem):
    """Which of two values would count is a guess (the last won, silently)."""
    r = client.post(
        "/v1/analyses:batch?fields=summary&fields=joints", json={"items": [examples.WE1]}
    )
    err = only_error(problem(r, 422, "validation-error"))
    assert err == {"pointer": None, "message": "is given 2 times", "accepted": "once",
                   "parameter": "fields"}  # fmt: skip
    single = client.post("/v1/analyses:batch?fields=summary", json={"items": [examples.WE1]})
    assert single.status_code == 200


@pytest.mark.parametrize(
    "path", ["/livez", "/readyz", "/metrics", "/v1/populations", "/ui", "/docs"]
)
def test_head_is_answered_wherever_get_is(server_url, path):
    """HEAD gets GET's status and headers and no body (it was a 405 but for /openapi.json),
    through the real server, which must send no body for it."""
    import httpx

    with httpx.Client(base_url=server_url, timeout=30) as c:
        got = c.get(path)
        head = c.head(path)
    assert head.status_code == got.status_code == 200
    assert head.content == b""
    assert head.headers["content-type"] == got.headers["content-type"]
    if path != "/metrics":  # (its counters move between the two requests)
        assert head.headers["content-length"] == str(len(got.content))


def test_head_of_an_operation_without_get_is_405(client, problem):
    r = client.head("/v1/analyses")
    assert r.status_code == 405 and "POST" in r.headers["allow"]


@pytest.mark.parametrize(
    ("accept", "answer"),
    [
        (None, "application/json"),
        ("*/*", "application/json"),
        ("text/csv", "text/csv"),
        ("text/*", "text/csv"),
        ("text/csv, application/json", "text/csv"),  # a tie: the range named first
        ("application/json, text/csv", "application/json"),
        ("text/csv;q=0, application/json", "application/json"),  # q=0: not acceptable
        ("application/json;q=0.1, text/csv", "text/csv"),
        ("text/csv;q=0.5, */*;q=0.9", "application/json"),
        ("application/json;q=bad, text/csv", "text/csv"),  # a malformed weight: left out
    ],
)
def test_the_batch_answers_the_media_type_accept_weighs_highest(client, accept, answer):
    headers = {} if accept is None else {"accept": accept}
    r = client.post("/v1/analyses:batch", json={"items": [examples.WE1]}, headers=headers)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].split(";")[0] == answer


@pytest.mark.parametrize("accept", ["image/png", "application/json;q=0, text/csv;q=0"])
def test_an_accept_that_admits_neither_is_406(client, problem, accept):
    for path, kwargs in (
        ("/v1/analyses:batch", {"json": {"items": [examples.WE1]}}),
        ("/v1/imports/3dsspp", {"content": b"3DSSPPBATCHFILE #\n"}),
    ):
        headers = {"accept": accept}
        if path.endswith("3dsspp"):
            headers["content-type"] = "text/plain"
        body = problem(client.post(path, headers=headers, **kwargs), 406, "not-acceptable")
        assert accept in body["detail"] and "application/json, text/csv" in body["detail"]


def test_a_parameter_of_the_other_answer_is_a_422_not_ignored(client, problem):
    csv = {"accept": "text/csv"}
    batch = {"items": [examples.WE1]}
    cases = [
        (client.post("/v1/analyses:batch?fields=bogus", json=batch, headers=csv), "fields"),
        (client.post("/v1/analyses:batch?units=english", json=batch), "units"),
        (
            client.post(
                "/v1/imports/3dsspp?units=english",
                content=b"3DSSPPBATCHFILE #\n",
                headers={"content-type": "text/plain"},
            ),
            "units",
        ),
    ]
    for r, name in cases:
        err = only_error(problem(r, 422, "validation-error"))
        assert err["parameter"] == name and err["message"] == "does not apply to this answer"
    both = client.post("/v1/analyses:batch?units=english", json=batch, headers=csv)
    assert both.status_code == 200 and both.headers["content-type"].startswith("text/csv")


def test_a_name_too_long_says_its_limit(client, problem):
    r = client.post("/v1/reports", json={**examples.WE1, "name": "x" * 201})
    assert only_error(problem(r, 422, "validation-error")) == {
        "pointer": "/name",
        "message": "is too long",
        "accepted": "a string of at most 200 characters",
    }


def test_a_query_parameter_error_is_in_the_services_words(client, problem):
    r = client.post(
        "/v1/imports/3dsspp?analyze=maybe",
        content=b"3DSSPPBATCHFILE #\n",
        headers={"content-type": "text/plain"},
    )
    assert only_error(problem(r, 422, "validation-error")) == {
        "pointer": None,
        "message": "is not true or false",
        "accepted": "true or false",
        "parameter": "analyze",
    }


def test_a_body_that_stops_arriving_is_408_and_closed():
    """A client that stops mid-body (Content-Length 200, 20 bytes sent) gets a 408 problem
    and its connection closed after ``body_timeout_s``, instead of holding it for ever."""
    import socket
    import time

    from app.main import create_app
    from app.settings import Settings

    from .conftest import serving

    app = create_app(Settings(body_timeout_s=0.5))
    with serving(app) as port, socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        t0 = time.monotonic()
        s.sendall(
            b"POST /v1/analyses HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n"
            b"content-length: 200\r\n\r\n" + b'{"subject": {"sex": '
        )
        answer = b""
        while chunk := s.recv(65536):  # until the server closes the connection
            answer += chunk
        waited = time.monotonic() - t0
    head, _, body = answer.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 408"), answer[:200]
    assert b"application/problem+json" in head.lower()
    assert json.loads(body)["type"] == "urn:ssp:problem:body-timeout"
    assert 0.4 < waited < 8  # (an upper bound only against a hang: not a timing test)
