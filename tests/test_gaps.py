"""Gaps in captured landmarks (ssp_core.gaps): short ones filled and reported, the others
named in one short problem; the same through JSON nulls, CSV empty cells and C3D."""

from __future__ import annotations

import copy
import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ssp_core
from app import cli, examples
from ssp_core import gaps
from ssp_core.interop import frames
from ssp_core.landmarks import LANDMARKS

RATE_HZ = examples.LANDMARK_MOTION["rate_hz"]  # 30 Hz: 0.1 s is 3 frames


def _motion() -> dict[str, Any]:
    return copy.deepcopy(examples.LANDMARK_MOTION)


def _lose(m: dict[str, Any], name: str, frames_k: range) -> list[list[float]]:
    """Null ``name`` in ``frames_k``; its true values there."""
    truth = []
    for k in frames_k:
        truth.append(m["frames"][k]["landmarks"][name])
        m["frames"][k]["landmarks"][name] = None
    return truth


def test_a_short_gap_is_filled_smoothly_and_reported() -> None:
    assert RATE_HZ == 30
    m = _motion()
    truth = _lose(m, "right_hand", range(10, 13))  # 3 frames, 0.1 s
    m["frames"][20]["landmarks"]["left_knee"] = [None, None, None]
    filled = gaps.fill(m)
    assert [g.as_dict() for g in filled.filled] == [
        {"landmark": "right_hand", "first_frame": 10, "last_frame": 12, "frames": 3,
         "duration_s": pytest.approx(0.1)},
        {"landmark": "left_knee", "first_frame": 20, "last_frame": 20, "frames": 1,
         "duration_s": pytest.approx(1 / 30)},
    ]  # fmt: skip
    got = [filled.data["frames"][k]["landmarks"]["right_hand"] for k in range(10, 13)]
    # a cubic spline through a smooth lift: within 5 mm of what the capture lost
    mm = {"m": 1e-3, "mm": 1.0}[m["landmark_frame"]["units"]]
    assert np.abs(np.array(got) - np.array(truth)).max() < 5 * mm
    # nothing that was there is changed, and the caller's motion is left as it was
    orig = _motion()
    for k, f in enumerate(filled.data["frames"]):
        for name in LANDMARKS:
            if not (name == "right_hand" and 10 <= k <= 12) and not (
                k == 20 and name == "left_knee"
            ):
                assert f["landmarks"][name] == orig["frames"][k]["landmarks"][name]
    assert m["frames"][10]["landmarks"]["right_hand"] is None


def test_the_answer_reports_what_was_filled(client) -> None:  # type: ignore[no-untyped-def]
    m = _motion()
    _lose(m, "left_elbow", range(5, 7))
    r = client.post("/v1/motions", json=m)
    assert r.status_code == 200, r.text
    assert r.json()["gaps_filled"] == [
        {"landmark": "left_elbow", "first_frame": 5, "last_frame": 6, "frames": 2,
         "duration_s": pytest.approx(2 / 30)},
    ]  # fmt: skip
    # and the same from Python
    a = ssp_core.encode.motion(ssp_core.analyze_motion(m))
    assert a["gaps_filled"] == r.json()["gaps_filled"]
    # a motion without gaps says so
    assert client.post("/v1/motions", json=_motion()).json()["gaps_filled"] == []


def test_a_long_gap_or_one_at_an_end_is_one_short_problem(client, problem) -> None:  # type: ignore[no-untyped-def]
    m = _motion()
    _lose(m, "right_hand", range(10, 20))  # 10 frames: 0.33 s
    _lose(m, "left_ankle", range(0, 2))  # the first two frames: nothing before them
    body = problem(client.post("/v1/motions", json=m), 422, "validation-error")
    assert len(body["errors"]) == 1
    e = body["errors"][0]
    assert e["pointer"] == "/frames/0/landmarks/left_ankle"
    assert e["message"] == (
        "left_ankle is missing in frames 0-1 (at the start of the motion); right_hand is "
        "missing in frames 10-19 (0.333 s, over max_gap_s 0.1 s)"
    )
    assert "max_gap_s" in e["accepted"]
    assert len(json.dumps(body)) < 800  # not a list of every coordinate
    m = _motion()
    _lose(m, "right_hip", range(len(m["frames"]) - 1, len(m["frames"])))
    e = problem(client.post("/v1/motions", json=m), 422)["errors"][0]
    assert "at the end of the motion" in e["message"]


def test_max_gap_s_is_settable(client, problem) -> None:  # type: ignore[no-untyped-def]
    m = _motion()
    _lose(m, "right_hand", range(10, 20))
    m["max_gap_s"] = 0.4
    r = client.post("/v1/motions", json=m)
    assert r.status_code == 200, r.text
    assert r.json()["gaps_filled"][0]["frames"] == 10
    m = _motion()
    _lose(m, "right_hand", range(10, 11))
    m["max_gap_s"] = 0  # nothing filled
    e = problem(client.post("/v1/motions", json=m), 422)["errors"][0]
    assert e["pointer"] == "/frames/10/landmarks/right_hand"
    m["max_gap_s"] = 5
    errors = problem(client.post("/v1/motions", json=m), 422)["errors"]
    assert "/max_gap_s" in [e["pointer"] for e in errors]


def _csv_text(m: dict[str, Any]) -> str:
    out = io.StringIO()
    w = csv.writer(out)
    w.writerow(frames.LANDMARK_COLUMNS)
    for f in m["frames"]:
        w.writerow(
            [("" if f["landmarks"][n] is None else repr(c)) for n in LANDMARKS
             for c in (f["landmarks"][n] or [None] * 3)]
        )  # fmt: skip
    return out.getvalue()


def test_empty_csv_cells_are_gaps(client, problem) -> None:  # type: ignore[no-untyped-def]
    m = _motion()
    _lose(m, "right_knee", range(8, 10))
    unit = m["landmark_frame"]
    query = f"rate_hz={RATE_HZ}&up=%2B{unit['up'][1:]}&units={unit['units']}"
    r = client.post(
        f"/v1/motions?{query}", content=_csv_text(m), headers={"content-type": "text/csv"}
    )
    assert r.status_code == 200, r.text
    assert [
        (g["landmark"], g["first_frame"], g["last_frame"]) for g in r.json()["gaps_filled"]
    ] == [("right_knee", 8, 9)]
    _lose(m, "right_knee", range(10, 14))
    r = client.post(
        f"/v1/motions?{query}", content=_csv_text(m), headers={"content-type": "text/csv"}
    )
    e = problem(r, 422)["errors"][0]
    assert e["message"].startswith("right_knee is missing in frames 8-13")


def test_a_c3d_marker_without_data_is_a_gap(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    ezc3d = pytest.importorskip("ezc3d")
    m = _motion()
    scale = {"m": 1000.0, "mm": 1.0}[m["landmark_frame"]["units"]]
    xyz = np.array([[f["landmarks"][n] for n in LANDMARKS] for f in m["frames"]]) * scale
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [float(RATE_HZ)]
    c["parameters"]["POINT"]["LABELS"]["value"] = list(LANDMARKS)
    points = np.ones((4, len(LANDMARKS), len(m["frames"])))
    points[:3] = xyz.transpose(2, 1, 0)
    points[:3, LANDMARKS.index("left_hand"), 30:32] = np.nan  # the camera lost it
    c["data"]["points"] = points
    c.add_parameter("POINT", "UNITS", ["mm"])
    path = tmp_path / "lift.c3d"
    c.write(str(path))
    markers = tmp_path / "markers.json"
    markers.write_text(json.dumps({n: n for n in LANDMARKS}))
    up = m["landmark_frame"]["up"]
    assert cli.main(["motion", str(path), "--markers", str(markers), "--up", up]) == 0
    body = json.loads(capsys.readouterr().out)
    assert [(g["landmark"], g["first_frame"], g["last_frame"]) for g in body["gaps_filled"]] == [
        ("left_hand", 30, 31)
    ]
    # --max-gap-s 0: the gap is named instead
    code = cli.main(
        ["motion", str(path), "--markers", str(markers), "--up", up, "--max-gap-s", "0"]
    )
    assert code == 1
    assert "left_hand is missing in frames 30-31" in capsys.readouterr().err


# --- properties -------------------------------------------------------------------------------


_COEF = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(
    coef=st.lists(_COEF, min_size=4, max_size=4),
    n=st.integers(12, 60),
    start=st.integers(1, 50),
    length=st.integers(1, 6),
    rate=st.sampled_from([30.0, 60.0, 100.0]),
)
def test_a_cubic_path_is_filled_exactly_and_nothing_else_moves(
    coef, n, start, length, rate
) -> None:
    """A not-a-knot cubic spline reproduces a cubic: a landmark on a cubic path is filled
    with its own values; every value that was there comes back unchanged."""
    start = min(start, n - 2)
    last = min(start + length - 1, n - 2)
    t = np.arange(n) / rate
    path = sum(c * t**k for k, c in enumerate(coef))
    frames_ = [
        {
            "landmarks": {
                name: [float(path[k]) + j, 0.1 * j, 1.0] for j, name in enumerate(LANDMARKS)
            }
        }
        for k in range(n)
    ]
    m = {"rate_hz": rate, "frames": frames_}
    lost = copy.deepcopy(m)
    for k in range(start, last + 1):
        lost["frames"][k]["landmarks"]["right_hand"] = None
    filled = gaps.fill(lost, max_gap_s=1.0)
    assert [(g.first_frame, g.last_frame) for g in filled.filled] == [(start, last)]
    assert filled.gaps == ()
    for k in range(n):
        for name in LANDMARKS:
            got = filled.data["frames"][k]["landmarks"][name]
            want = m["frames"][k]["landmarks"][name]
            if name == "right_hand" and start <= k <= last:
                np.testing.assert_allclose(got, want, atol=1e-9)
            else:
                assert got == want


@settings(max_examples=40, deadline=None)
@given(
    coef=st.lists(st.lists(_COEF, min_size=4, max_size=4), min_size=3, max_size=3),
    lost=st.lists(st.lists(st.booleans(), min_size=3, max_size=3), min_size=1, max_size=5),
    start=st.integers(2, 20),
)
def test_a_point_missing_some_coordinates_keeps_the_others(coef, lost, start) -> None:
    """A point with ``null`` coordinates is filled coordinate by coordinate: each missing
    one from the frames that have that coordinate (a cubic path comes back exactly), and
    a coordinate that is there is kept bit for bit."""
    n, rate = 30, 50.0
    t = np.arange(n) / rate
    paths = [sum(c * t**k for k, c in enumerate(cs)) for cs in coef]  # per coordinate
    frames_ = [
        {
            "landmarks": {
                name: [float(paths[c][k]) + j for c in range(3)] if name == "right_hand"
                else [0.1 * j, 0.2, 1.0]
                for j, name in enumerate(LANDMARKS)
            }
        }
        for k in range(n)
    ]  # fmt: skip
    m = {"rate_hz": rate, "frames": frames_}
    given_ = copy.deepcopy(m)
    for r, mask in enumerate(lost):
        point = given_["frames"][start + r]["landmarks"]["right_hand"]
        for c, gone in enumerate(mask):
            if gone:
                point[c] = None
    filled = gaps.fill(given_, max_gap_s=1.0)
    assert filled.gaps == ()
    for k in range(n):
        got = filled.data["frames"][k]["landmarks"]["right_hand"]
        there = given_["frames"][k]["landmarks"]["right_hand"]
        want = m["frames"][k]["landmarks"]["right_hand"]
        for c in range(3):
            if there[c] is None:
                assert got[c] == pytest.approx(want[c], abs=1e-9)
            else:
                assert got[c] == there[c]  # exactly what was given
    rows = [r for r, mask in enumerate(lost) if any(mask)]
    if rows:  # reported: the frames where any coordinate was missing
        reported = {k for g in filled.filled for k in range(g.first_frame, g.last_frame + 1)}
        assert reported == {start + r for r in rows}


@settings(max_examples=40, deadline=None)
@given(
    missing=st.lists(st.booleans(), min_size=10, max_size=40),
    max_frames=st.integers(0, 5),
)
def test_every_missing_frame_is_filled_or_named(missing, max_frames) -> None:
    """Each run of missing frames is filled (inside, short enough) or named (at an end, or
    too long), never both, never neither."""
    rate = 10.0
    m = {"rate_hz": rate, "frames": [
        {"landmarks": {name: (None if (miss and name == "left_hip") else [k * 0.01, 0.0, 1.0])
                       for name in LANDMARKS}} for k, miss in enumerate(missing)]}  # fmt: skip
    filled = gaps.fill(m, max_gap_s=max_frames / rate)
    covered = sorted(
        k for g in (*filled.filled, *filled.gaps) for k in range(g.first_frame, g.last_frame + 1)
    )
    assert covered == [k for k, miss in enumerate(missing) if miss]
    for g in filled.filled:
        assert g.first_frame > 0 and g.last_frame < len(missing) - 1
        assert g.last_frame - g.first_frame + 1 <= max_frames
    for g in filled.gaps:
        n = g.last_frame - g.first_frame + 1
        assert g.at_end or n > max_frames
