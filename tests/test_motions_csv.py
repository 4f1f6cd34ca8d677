"""POST /v1/motions with a text/csv body: one row per frame, the rest from the query."""

from __future__ import annotations

import csv
import io

from app.routes.motions import CSV_EXAMPLE
from ssp_core import landmarks as L
from ssp_core import task as T

CSV = {"content-type": "text/csv"}


def _json_of_csv(text: str) -> dict:
    """The JSON motion a client would send for the example CSV (same frames)."""
    rows = list(csv.DictReader(io.StringIO(text)))
    frames = []
    for r in rows:
        row = [float(r[p.strip("/").replace("/", "_")]) for p in L.ANGLES]
        frames.append(
            {
                "posture": L.posture_dict(row),
                "held_mass_kg": {
                    "right": float(r["held_mass_kg.right"]),
                    "left": float(r["held_mass_kg.left"]),
                },
            }
        )
    return {"subject": {"sex": "female", "percentile": 25.0}, "rate_hz": 30.0, "frames": frames}


def test_a_csv_motion_is_the_json_motion_of_its_rows(client) -> None:
    r = client.post(
        "/v1/motions?rate_hz=30&sex=female&percentile=25",
        content=CSV_EXAMPLE,
        headers={"content-type": "text/csv"},
    )
    assert r.status_code == 200, r.text
    want = client.post("/v1/motions", json=_json_of_csv(CSV_EXAMPLE)).json()
    assert r.json() == want
    assert r.json()["frames"] == 12


def test_a_csv_motion_by_landmark_columns(client) -> None:
    header = ",".join(f"{n}_{c}" for n in L.LANDMARKS for c in "xyz")
    points = T.EXAMPLE
    row = ",".join(str(v) for n in L.LANDMARKS for v in points[n])
    text = header + "\n" + "\n".join([row] * 10) + "\n"
    r = client.post("/v1/motions?rate_hz=50", content=text, headers={"content-type": "text/csv"})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["frames"] == 10
    # a motion that stands still: the dynamic analysis is the static one
    assert (
        body["peak_ratio"]["l5s1_compression"] == 1.0
        or abs(body["peak_ratio"]["l5s1_compression"] - 1.0) < 1e-9
    )


def test_bad_csv_motions_are_422_not_500(client, problem) -> None:
    cases = [
        ("/v1/motions", CSV_EXAMPLE, "rate_hz"),  # no rate
        ("/v1/motions?rate_hz=30", "a,b\n1,2\n", "right_hand_x"),  # no known columns
        ("/v1/motions?rate_hz=30", "", "no frames"),  # empty
    ]
    for url, text, word in cases:
        body = problem(client.post(url, content=text, headers={"content-type": "text/csv"}), 422)
        assert word in body["detail"], body
    # a row too few: the motion's own rule (at least 10 frames), named as JSON would be
    short = "\n".join(CSV_EXAMPLE.splitlines()[:5]) + "\n"
    body = problem(
        client.post("/v1/motions?rate_hz=30", content=short, headers={"content-type": "text/csv"}),
        422,
    )
    assert body["errors"][0]["pointer"] == "/frames"


def test_a_bad_csv_query_names_the_parameter_as_for_a_json_body(client, problem) -> None:
    """The CSV's query is read with the operation's own declaration: a bad value is a
    422 naming the parameter, once (not again as a body field)."""
    body = problem(client.post("/v1/motions", content=CSV_EXAMPLE, headers=CSV), 422)
    assert "rate_hz" in body["detail"]
    assert [(e["pointer"], e["parameter"]) for e in body["errors"]] == [(None, "rate_hz")]
    assert body["errors"][0]["accepted"] == "a number from 1 to 1000 (Hz)"
    for query, accepted in [
        ("rate_hz=abc", "a number"),
        ("rate_hz=2000", "a number at most 1000"),
        ("rate_hz=30&percentile=x", "a number"),
        ("rate_hz=30&percentile=0", "a number at least 1"),
        ("rate_hz=30&sex=x", "one of 'male' or 'female'"),
        ("rate_hz=30&units=cm", "one of 'm' or 'mm'"),
    ]:
        url = f"/v1/motions?{query}"
        errors = problem(client.post(url, content=CSV_EXAMPLE, headers=CSV), 422)["errors"]
        name = query.split("&")[-1].split("=")[0]
        assert [(e["pointer"], e["parameter"], e["accepted"]) for e in errors] == [
            (None, name, accepted)
        ], query
        # with a JSON body the CSV's parameters are refused, each named once (the body
        # gives its own rate, subject and lab frame)
        errors = problem(client.post(url, json=_json_of_csv(CSV_EXAMPLE)), 422)["errors"]
        assert [e["parameter"] for e in errors] == [n.split("=")[0] for n in query.split("&")]
        assert all("is for a text/csv body" in e["message"] for e in errors)


def test_only_a_format_error_of_the_reader_is_the_clients_422(client, problem, monkeypatch) -> None:
    """A reader's FormatError is a 422; any other exception of it (a bug, even a bare
    ValueError) is a 500, not the client's fault."""
    from ssp_core.errors import FormatError
    from ssp_core.interop import frames

    def bug(*args: object, **kw: object) -> None:
        raise ValueError("a bug in the reader")

    monkeypatch.setattr(frames, "csv_request", bug)
    r = client.post(
        "/v1/motions?rate_hz=30", content=CSV_EXAMPLE, headers={"content-type": "text/csv"}
    )
    assert r.status_code == 500, r.text
    assert "a bug in the reader" not in r.text

    def unreadable(*args: object, **kw: object) -> None:
        raise FormatError("line 3: every angle column needs a number")

    monkeypatch.setattr(frames, "csv_request", unreadable)
    r = client.post(
        "/v1/motions?rate_hz=30", content=CSV_EXAMPLE, headers={"content-type": "text/csv"}
    )
    assert "line 3" in problem(r, 422)["detail"]
    assert issubclass(FormatError, ValueError) and issubclass(FormatError, ssp_core_error())


def ssp_core_error() -> type:
    from ssp_core import SspError

    return SspError


def test_the_motion_figure_takes_the_same_csv(client, problem) -> None:
    """POST /v1/figures/motion takes the text/csv body of POST /v1/motions: the figure of
    the CSV is the figure of the JSON motion of its rows; a bad query, the same 422."""
    url = "/v1/figures/motion?rate_hz=30&sex=female&percentile=25"
    r = client.post(url, content=CSV_EXAMPLE, headers=CSV)
    assert r.status_code == 200, r.text
    assert r.content == client.post("/v1/figures/motion", json=_json_of_csv(CSV_EXAMPLE)).content
    for query in ("", "?rate_hz=abc", "?rate_hz=30&up=%2Bx"):
        a = problem(
            client.post(f"/v1/figures/motion{query}", content=CSV_EXAMPLE, headers=CSV), 422
        )
        b = problem(client.post(f"/v1/motions{query}", content=CSV_EXAMPLE, headers=CSV), 422)
        assert a["errors"] == b["errors"] and a["errors"][0]["parameter"] in ("rate_hz", "up")


def test_a_csv_body_that_begins_with_a_byte_order_mark_is_read_as_without_it(client) -> None:
    """Excel's "CSV UTF-8" begins with the mark (and ends lines with CRLF): the motion is
    the same."""
    url = "/v1/motions?rate_hz=30&sex=female&percentile=25"
    want = client.post(url, content=CSV_EXAMPLE, headers=CSV)
    assert want.status_code == 200, want.text
    marked = b"\xef\xbb\xbf" + CSV_EXAMPLE.replace("\n", "\r\n").encode()
    got = client.post(url, content=marked, headers=CSV)
    assert got.status_code == 200, got.text
    assert got.json() == want.json()
