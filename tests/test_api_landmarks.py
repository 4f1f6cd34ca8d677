"""Tasks given by joint locations (docs/model.md §13) through the service and the core."""

from __future__ import annotations

import copy
import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from app import examples
from ssp_core import landmarks as L
from ssp_core.anthropometry import Bodies, from_percentile

from . import support as S
from .support import analysis_json

PROPS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def by_landmarks(task: dict[str, Any], up: str = "+z", units: str = "m") -> dict[str, Any]:
    """``task`` with its posture replaced by the joint centres the model builds for it."""
    s = task["subject"]
    if "percentile" in s:
        stature, mass = from_percentile(s["sex"], np.array([float(s["percentile"])]))
    else:
        stature, mass = np.array([s["stature_m"]]), np.array([s["mass_kg"]])
    row = L.posture_row(task["posture"])[None]
    points = L.landmarks_of_posture(Bodies(stature, mass), row, up, units)[0]
    out = {k: v for k, v in task.items() if k != "posture"}
    out["landmarks"] = {n: p.tolist() for n, p in zip(L.LANDMARKS, points, strict=True)}
    out["landmark_frame"] = {"up": up, "units": units}
    return out


def test_the_swagger_example_by_landmarks(client, conforms) -> None:
    r = client.post("/v1/analyses", json=examples.BY_LANDMARKS)
    assert r.status_code == 200, r.text
    body = r.json()
    conforms("Analysis", body)
    want = examples.API_EXAMPLE["posture"]
    # rounded to 0.1 mm, the joint centres give the example's angles back to about 0.01°
    assert math.isclose(
        body["posture"]["trunk"]["flexion_deg"], want["trunk"]["flexion_deg"], abs_tol=0.02
    )
    assert math.isclose(
        body["posture"]["right"]["upper_leg_deg"], want["right"]["upper_leg_deg"], abs_tol=0.02
    )
    assert set(body["landmark_fit"]) == set(L.FIT_LINKS)
    for link in body["landmark_fit"].values():  # the model's own points: lengths fit
        assert math.isclose(link["measured_m"], link["model_m"], rel_tol=1e-3)
    assert not any(w["code"] == "landmark_length_mismatch" for w in body["warnings"])


@PROPS
@given(task=S.tasks)
def test_an_analysis_by_landmarks_is_the_analysis_of_the_derived_posture(task) -> None:
    """The posture derived from the landmarks, given as angles, gives the same analysis."""
    try:
        got = analysis_json(by_landmarks(task, "+y", "mm"))
    except Exception as exc:
        with pytest.raises(type(exc)):
            analysis_json(task)
        return
    again = copy.deepcopy(task)
    again["posture"] = got["posture"]
    want = analysis_json(again)
    for key in ("posture", "landmark_fit"):
        got.pop(key)
    # warnings: the fit's own (none for the model's own points) and the posture's
    S.assert_close(got, want, rel=1e-9)


@pytest.mark.parametrize(
    ("change", "pointer"),
    [
        (lambda t: t.update(posture=examples.WE1["posture"]), "/landmarks"),
        (lambda t: t.pop("landmarks"), "/posture"),
        (
            lambda t: t["landmarks"].update(right_hip=t["landmarks"]["left_hip"]),
            "/landmarks/right_hip",
        ),
        (lambda t: t["landmarks"].pop("left_knee"), "/landmarks/left_knee"),
        (lambda t: t["landmarks"].update(left_ankle=[0, 0]), "/landmarks/left_ankle"),
        (lambda t: t.update(landmark_frame={"up": "+x"}), "/landmark_frame/up"),
    ],
)
def test_a_bad_landmark_task_is_a_422_naming_the_field(client, problem, change, pointer) -> None:
    task = copy.deepcopy(examples.BY_LANDMARKS)
    change(task)
    body = problem(client.post("/v1/analyses", json=task), 422)
    assert pointer in [e["pointer"] for e in body["errors"]], body


def test_a_landmark_frame_without_landmarks_is_refused(client, problem) -> None:
    task = copy.deepcopy(examples.WE1)
    task["landmark_frame"] = {"up": "+y"}
    body = problem(client.post("/v1/analyses", json=task), 422)
    assert [e["pointer"] for e in body["errors"]] == ["/landmark_frame"]


def test_an_out_of_range_angle_names_the_landmark_that_decides_it(client, problem) -> None:
    task = by_landmarks(examples.WE1)
    lm = task["landmarks"]
    # the right knee above the right hip: the thigh points down from the knee (angle < 0)
    lm["right_knee"] = [lm["right_hip"][0], lm["right_hip"][1] + 0.05, lm["right_hip"][2] + 0.3]
    body = problem(client.post("/v1/analyses", json=task), 422)
    pointers = [e["pointer"] for e in body["errors"]]
    assert pointers == ["/landmarks/right_knee"], body


def test_nan_coordinates_are_refused(client, problem) -> None:
    task = by_landmarks(examples.WE1)
    task["landmarks"]["left_knee"][1] = math.nan
    raw = json.dumps(task)  # writes NaN, which JSON does not have: the field is named
    assert "NaN" in raw
    r = client.post("/v1/analyses", content=raw, headers={"content-type": "application/json"})
    body = problem(r, 422)
    assert body["errors"][0]["pointer"] == "/landmarks/left_knee/1", body


def test_batch_items_by_landmarks(client) -> None:
    items = [examples.BY_LANDMARKS, examples.WE1, by_landmarks(examples.WE3, "+z", "m")]
    r = client.post("/v1/analyses:batch", json={"items": items})
    assert r.status_code == 200
    results = [item["result"] for item in r.json()["items"]]
    assert "posture" in results[0] and "posture" not in results[1] and "posture" in results[2]
    assert math.isclose(
        results[2]["low_back"]["l5s1"]["compression_n"],
        analysis_json(examples.WE3)["low_back"]["l5s1"]["compression_n"],
        rel_tol=1e-9,
    )
