"""POST /v1/motions:predict and ssp_core.predict (docs/model.md §18): the worked examples
WE9–WE11, the model's properties and the operation's 422s.

The solves are costly (a second each, more for WE10 and WE11 on a loaded machine): the
optima are posted once per module, and the property tests draw few examples; most of
them evaluate given trajectories (``prediction.coefficients_rad``), which needs no solve.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import ssp_core
from ssp_core import predict as P

from .worked_examples import PREDICTIONS

URL = "/v1/motions:predict"
ROWS = ("lower_leg", "upper_leg", "trunk", "upper_arm", "forearm")
FEW = settings(max_examples=4, deadline=None)
G = 9.81


def _zeros(k: int = 4) -> dict[str, list[float]]:
    return {r: [0.0] * k for r in ROWS}


def _at(body: dict[str, Any], key: str) -> Any:
    x: Any = body
    for part in key.split("."):
        x = x[part]
    return x


def _close(got: Any, want: Any, rel: float, at: str) -> None:
    if isinstance(want, dict):
        assert set(got) == set(want), at
        for k in want:
            _close(got[k], want[k], rel, f"{at}.{k}")
    elif isinstance(want, list):
        assert len(got) == len(want), at
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            _close(g, w, rel, f"{at}[{i}]")
    elif isinstance(want, bool | str) or want is None:
        assert got == want, at
    else:
        tol = rel * abs(want) if abs(want) >= 1e-5 else 1e-5
        assert abs(got - want) <= tol, f"{at}: {got} vs {want}"


def _post(client: TestClient, body: dict[str, Any]) -> dict[str, Any]:
    r = client.post(URL, json=body)
    assert r.status_code == 200, r.text
    out: dict[str, Any] = r.json()
    return out


def _codes(answer: dict[str, Any]) -> list[str]:
    return sorted(w["code"] for w in answer["warnings"])


# --- the worked examples ---------------------------------------------------------------------

DETERMINISTIC = [
    (name, kind) for name, ex in PREDICTIONS.items() for kind in ("baseline", "fixed") if kind in ex
]


@pytest.mark.parametrize(("name", "kind"), DETERMINISTIC)
def test_baseline_and_fixed_trajectories(client: TestClient, name: str, kind: str) -> None:
    ex = PREDICTIONS[name][kind]
    answer = _post(client, ex["request"])
    assert answer["prediction"]["solver"]["status"] == "not_run"
    for key, want in ex["values"].items():
        if key == "warnings":
            assert _codes(answer) == sorted(want)
        else:
            _close(_at(answer, key), want, 1e-5, key)


@pytest.fixture(scope="module")
def optima(client: TestClient) -> dict[str, dict[str, Any]]:
    return {name: _post(client, ex["request"]) for name, ex in PREDICTIONS.items()}


def _feasible(pred: dict[str, Any]) -> None:
    for name, margin in pred["constraint_margins"].items():
        assert margin is None or margin >= -1e-4, name
    assert pred["balance_shortfall_m"] <= 1e-4
    assert pred["ground_reaction_shortfall_bw"] <= 1e-4


def _j_plus_r(values: dict[str, Any]) -> float:
    return float(values["prediction.objective"] + values["prediction.smoothness"])


def test_we9_optimum(optima: dict[str, dict[str, Any]]) -> None:
    pred, want = optima["WE9"]["prediction"], PREDICTIONS["WE9"]["optimum"]["values"]
    _feasible(pred)
    assert pred["objective"] + pred["smoothness"] <= 1.005 * _j_plus_r(want)
    assert pred["solver"]["status"] == "converged"
    assert "balance_not_kept" not in _codes(optima["WE9"])


def test_we10_optimum(optima: dict[str, dict[str, Any]]) -> None:
    pred, want = optima["WE10"]["prediction"], PREDICTIONS["WE10"]["optimum"]["values"]
    start = pred["boundaries"]["start"]
    assert start["source"] == "predicted"
    assert start["static_criterion"] <= 1.01 * want["prediction.boundaries.start.static_criterion"]
    _close(start["grip_m"], [0.39, 0.1525], 1e-6, "grip")
    _feasible(pred)
    assert pred["objective"] <= 1.02 * want["prediction.objective"]


def test_we11_optimum(optima: dict[str, dict[str, Any]]) -> None:
    pred, want = optima["WE11"]["prediction"], PREDICTIONS["WE11"]["optimum"]["values"]
    assert "balance_not_kept" in _codes(optima["WE11"])
    oracle = want["prediction.balance_shortfall_m"]
    assert pred["balance_shortfall_m"] <= oracle + 0.002
    if abs(pred["balance_shortfall_m"] - oracle) <= 0.001:
        assert pred["objective"] + pred["smoothness"] <= 1.05 * _j_plus_r(want)


# --- properties ------------------------------------------------------------------------------


def _boundary_frames_hold(answer: dict[str, Any]) -> None:
    pred, frames = answer["prediction"], answer["motion"]["frames"]
    first, last = pred["lift_frames"]
    for which, span in (("start", range(first + 1)), ("end", range(last, len(frames)))):
        want = pred["boundaries"][which]["posture"]
        for k in span:
            _close(frames[k]["posture"], want, 0.0, f"frame {k}")  # 1e-5 abs only where 0
            for side in ("right", "left"):
                for seg in ("upper_arm", "forearm"):
                    for key in ("vertical_deg", "horizontal_deg"):
                        got = frames[k]["posture"][side][seg][key]
                        assert abs(got - want[side][seg][key]) <= 1e-9
    codes = {w["code"] for w in answer["analysis"]["warnings"]}
    assert "motion_not_still_at_ends" not in codes


def _reposted(client: TestClient, answer: dict[str, Any]) -> None:
    r = client.post("/v1/motions", json=answer["motion"])
    assert r.status_code == 200, r.text
    assert r.json() == answer["analysis"]


def test_optima_properties(client: TestClient, optima: dict[str, dict[str, Any]]) -> None:
    for answer in optima.values():
        _boundary_frames_hold(answer)
        _reposted(client, answer)
        for frame in answer["motion"]["frames"]:
            assert frame["posture"]["right"] == frame["posture"]["left"]


def _leaves(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        out.update(_leaves(v, f"{prefix}/{k}") if isinstance(v, dict) else {f"{prefix}/{k}": v})
    return out


def test_given_boundary_postures_come_back_as_given(optima: dict[str, dict[str, Any]]) -> None:
    """A given boundary posture comes back exactly as it was given, in the answer's
    boundaries and in every still frame at its end: not through a round trip of sin and cos
    (which turned WE9's forearm at -60 deg into -59.99999999999999)."""
    answer, req = optima["WE9"], PREDICTIONS["WE9"]["request"]
    first, last = answer["prediction"]["lift_frames"]
    frames = answer["motion"]["frames"]
    for which, span in (("start", range(first + 1)), ("end", range(last, len(frames)))):
        given_p = _leaves(req["lift"][which]["posture"])
        for k, posture in [
            ("boundaries", answer["prediction"]["boundaries"][which]["posture"]),
            *((f"frame {k}", frames[k]["posture"]) for k in span),
        ]:
            got = _leaves(posture)
            assert {key: got[key] for key in given_p} == given_p, k


def test_a_sagittal_segment_keeps_its_angle_exactly() -> None:
    """posture_of(q) gives a forward segment's angle back bit for bit, and a backward one
    as its reflection at horizontal -90 (the same direction)."""
    for phi in (-90.0, -60.0, -0.1, 0.0, 12.3456789, 75.0, 90.0):
        seg = P.posture_of(np.array([90.0, 90.0, 90.0, phi, phi]))["right"]["upper_arm"]
        assert seg == {"vertical_deg": phi, "horizontal_deg": 90.0}
    for phi, vertical in ((120.0, 60.0), (-120.0, -60.0), (180.0, 0.0), (-150.0, -30.0)):
        seg = P.posture_of(np.array([90.0, 90.0, 90.0, phi, phi]))["right"]["forearm"]
        assert seg == {"vertical_deg": vertical, "horizontal_deg": -90.0}
        r = math.radians(phi)
        back = math.degrees(math.atan2(math.sin(r), -math.cos(r)))  # the same direction
        assert abs(back - vertical) <= 1e-12


coefficient = st.floats(-0.15, 0.15, allow_nan=False)


@FEW
@given(
    c=st.lists(st.lists(coefficient, min_size=4, max_size=4), min_size=5, max_size=5),
)
def test_given_trajectories(client: TestClient, c: list[list[float]]) -> None:
    """Boundary frames, reposting and left = right hold for any trajectory, not only optima."""
    body = copy.deepcopy(PREDICTIONS["WE9"]["request"])
    body["prediction"] = {"coefficients_rad": dict(zip(ROWS, c, strict=True))}
    answer = _post(client, body)
    _boundary_frames_hold(answer)
    _reposted(client, answer)
    _close(answer["prediction"]["coefficients_rad"], body["prediction"]["coefficients_rad"], 0, "c")


def test_identical_requests_give_identical_bytes(client: TestClient) -> None:
    body = PREDICTIONS["WE9"]["request"]
    a, b = client.post(URL, json=body), client.post(URL, json=body)
    assert a.status_code == b.status_code == 200
    assert a.content == b.content


@pytest.mark.parametrize("mass_kg", [16.0, 6.0])
def test_never_worse_than_a_feasible_baseline(client: TestClient, mass_kg: float) -> None:
    body = copy.deepcopy(PREDICTIONS["WE9"]["request"])
    body["lift"]["load"]["mass_kg"] = mass_kg
    body["prediction"] = {"balance": "none"}
    answer = _post(client, body)
    base_body = copy.deepcopy(body)
    base_body["prediction"]["coefficients_rad"] = _zeros()
    base = _post(client, base_body)["prediction"]
    assert base["solver"]["max_violation"] <= 1e-6  # the baseline is feasible here
    _feasible(base)
    pred = answer["prediction"]
    assert pred["objective"] + pred["smoothness"] <= base["objective"] + base["smoothness"]
    assert pred["constraint_margins"]["balance_m"] is None


@FEW
@given(m1=st.floats(0.0, 20.0), extra=st.floats(0.5, 10.0))
def test_heavier_load_never_lowers_static_peak_compression(m1: float, extra: float) -> None:
    body = copy.deepcopy(PREDICTIONS["WE9"]["fixed"]["request"])
    peaks = []
    for m in (m1, m1 + extra):
        body["lift"]["load"]["mass_kg"] = m
        peaks.append(P.predict_lift(body)["prediction"]["peak_l5s1_compression_n"]["static"])
    assert peaks[1] >= peaks[0] - 1e-9


def test_box_size_enters_only_the_constraints() -> None:
    body = copy.deepcopy(PREDICTIONS["WE9"]["baseline"]["request"])
    j = []
    for size in (0.305, 0.2):
        body["lift"]["load"]["box"] = {"depth_m": size, "height_m": size}
        j.append(P.predict(body).prediction["objective"])
    assert j[0] == j[1]


def test_equal_ends_give_a_still_baseline() -> None:
    body = copy.deepcopy(PREDICTIONS["WE9"]["baseline"]["request"])
    body["lift"]["start"] = copy.deepcopy(body["lift"]["end"])
    pred = P.predict(body).prediction
    want = body["lift"]["duration_s"] * pred["boundaries"]["start"]["static_criterion"]
    assert math.isclose(pred["objective"], want, rel_tol=1e-12)
    assert pred["smoothness"] == 0.0


sagittal = st.fixed_dictionaries(
    {
        "lower_leg": st.floats(50, 110),
        "upper_leg": st.floats(60, 150),
        "trunk": st.floats(10, 110),
        "upper_arm": st.floats(-90, 60),
        "forearm": st.floats(-90, 80),
        "mass_kg": st.floats(0, 30),
    }
)


@settings(max_examples=25, deadline=None)
@given(p=sagittal)
def test_static_demands_are_the_strength_model_demands(p: dict[str, float]) -> None:
    """The static form of step 3 gives §15's demands of the same posture and load, over
    the elbow flexion a prediction allows (0..150 deg, step 6): §15's hinge axis turns with
    the bend, so a hyperextended elbow's flexion axis is -X where the sagittal model's is +X."""
    assume(0.0 <= p["forearm"] - p["upper_arm"] <= 150.0)
    side = {
        "upper_arm": {"vertical_deg": p["upper_arm"], "horizontal_deg": 90.0},
        "forearm": {"vertical_deg": p["forearm"], "horizontal_deg": 90.0},
        "upper_leg_deg": p["upper_leg"],
        "lower_leg_deg": p["lower_leg"],
    }
    posture = {
        "trunk": {"flexion_deg": p["trunk"], "lateral_bend_deg": 0.0, "axial_rotation_deg": 0.0},
        "right": side,
        "left": copy.deepcopy(side),
    }
    hand = {"magnitude_n": p["mass_kg"] * G / 2, "vertical_deg": -90.0, "horizontal_deg": 90.0}
    task = {
        "subject": {"sex": "female", "percentile": 30},
        "posture": posture,
        "hand_loads": {"right": hand, "left": hand},
    }
    try:
        analysis = ssp_core.encode.analysis(ssp_core.analyze(task))
    except ssp_core.InvalidInput:
        return  # a posture the static model rejects has no demands to compare
    req = P.PredictRequest.from_dict(
        {
            "subject": task["subject"],
            "lift": {
                "duration_s": 1.0,
                "start": {"posture": posture},
                "end": {"posture": posture},
                "load": {"mass_kg": p["mass_kg"], "box": {"depth_m": 0.3, "height_m": 0.3}},
            },
        }
    )
    body = P.body_of(req)
    q = np.radians(P.segment_angles(req.lift.start.posture))[None]  # type: ignore[union-attr]
    zero = np.zeros_like(q)
    demand = P.pointwise(body, q, zero, zero).demand_nm[0]
    s = analysis["strength"]
    entries = ("right_ankle", "right_knee", "right_hip", "right_shoulder_sagittal", "right_elbow")
    for got, entry in zip(demand, entries, strict=True):
        assert abs(got - s[entry]["demand_nm"]) <= 1e-6, entry


def test_the_source_of_every_strength_is_named(client: TestClient) -> None:
    body = copy.deepcopy(PREDICTIONS["WE9"]["baseline"]["request"])
    body["options"] = {"strength": {"tables": {"elbow_flexion": {"mean_nm": 70.0, "sd_nm": 15.0}}}}
    answer = _post(client, body)
    src = answer["prediction"]["strength_sources"]
    assert src["elbow_flexion"] == "caller_table"
    assert src["elbow_extension"] == "provisional"
    assert src["hip_extension"] == "anderson_2007"
    prov = [w for w in answer["warnings"] if w["code"] == "upper_body_strength_provisional"]
    assert len(prov) == 1 and "elbow_flexion" not in prov[0]["message"]
    # a stronger elbow flexion lowers the elbow's part of J
    plain = _post(client, PREDICTIONS["WE9"]["baseline"]["request"])["prediction"]
    assert (
        answer["prediction"]["objective_by_joint"]["elbow"] != plain["objective_by_joint"]["elbow"]
    )


# --- the 422s --------------------------------------------------------------------------------


def _we9() -> dict[str, Any]:
    body = copy.deepcopy(PREDICTIONS["WE9"]["request"])
    body["prediction"] = {"coefficients_rad": _zeros()}
    return body


def _start(body: dict[str, Any]) -> dict[str, Any]:
    posture: dict[str, Any] = body["lift"]["start"]["posture"]
    return posture


def _bend(b: dict[str, Any]) -> None:
    _start(b)["trunk"]["lateral_bend_deg"] = 5.0


def _asymmetric(b: dict[str, Any]) -> None:
    _start(b)["left"]["upper_leg_deg"] = 120.0


def _out_of_plane(b: dict[str, Any]) -> None:
    for s in ("right", "left"):
        _start(b)[s]["forearm"]["horizontal_deg"] = 80.0


def _out_of_range(b: dict[str, Any]) -> None:
    _start(b)["trunk"]["flexion_deg"] = 125.0


def _off_balance(b: dict[str, Any]) -> None:
    p = _start(b)
    p["trunk"]["flexion_deg"] = 0.0
    for s in ("right", "left"):
        p[s].update(upper_leg_deg=90.0, lower_leg_deg=90.0)
        p[s]["upper_arm"]["vertical_deg"] = 0.0
        p[s]["forearm"]["vertical_deg"] = 0.0


def _knees(b: dict[str, Any]) -> None:
    b["prediction"]["clearance_m"] = 0.2


def _floor(b: dict[str, Any]) -> None:
    b["lift"]["load"]["box"]["height_m"] = 1.0


def _shelf(b: dict[str, Any]) -> None:
    b["lift"]["shelf"] = {"height_m": 1.5, "front_edge_m": 0.0}


def _unreachable(b: dict[str, Any]) -> None:
    b["lift"]["start"] = {"grip_m": [2.0, 2.0]}


def _low_grip(b: dict[str, Any]) -> None:
    b["lift"]["start"] = {"grip_m": [0.4, 0.1]}


def _both(b: dict[str, Any]) -> None:
    b["lift"]["start"]["grip_m"] = [0.4, 0.2]


def _neither(b: dict[str, Any]) -> None:
    b["lift"]["start"] = {}


def _support(b: dict[str, Any]) -> None:
    b["options"] = {"support": "right"}


def _fatigue(b: dict[str, Any]) -> None:
    b["options"] = {
        "fatigue": {"cycle_time_s": 10.0, "exertions_per_cycle": 1, "exertion_duration_s": 1.0}
    }


def _row(b: dict[str, Any]) -> None:
    b["prediction"]["coefficients_rad"]["trunk"] = [0.0, 0.0, 0.0]


def _few_frames(b: dict[str, Any]) -> None:
    b.update(rate_hz=10, hold_s=0)
    b["lift"]["duration_s"] = 0.3


def _lift_off(b: dict[str, Any]) -> None:
    b["rate_hz"] = 200
    b["lift"]["duration_s"] = 0.3


def _lift_off_given(b: dict[str, Any]) -> None:
    b["lift"]["duration_s"] = 1.5
    b["prediction"]["coefficients_rad"]["trunk"] = [3.0, 0.0, 0.0, 0.0]


def _duration(b: dict[str, Any]) -> None:
    b["lift"]["duration_s"] = 20.0


def _terms(b: dict[str, Any]) -> None:
    b["prediction"]["terms"] = 9


def _end_posture(b: dict[str, Any]) -> None:
    b["lift"]["end"]["posture"]["trunk"]["flexion_deg"] = 125.0


def _zero_strength(b: dict[str, Any]) -> None:
    b["options"] = {"strength": {"tables": {"hip_extension": {"mean_nm": 0.0, "sd_nm": 1.0}}}}


def _tiny_strength(b: dict[str, Any]) -> None:
    least = P.LEAST_CALLER_STRENGTH_NM
    b["options"] = {
        "strength": {"tables": {"elbow_flexion": {"mean_nm": least * 0.999, "sd_nm": 1.0}}}
    }


REJECTED = {
    "lateral bend": (_bend, "/lift/start/posture/trunk/lateral_bend_deg"),
    "asymmetric": (_asymmetric, "/lift/start/posture/left/upper_leg_deg"),
    "arm out of the plane": (_out_of_plane, "/lift/start/posture/right/forearm/horizontal_deg"),
    "joint range": (_out_of_range, "/lift/start/posture"),
    "end posture's range": (_end_posture, "/lift/end/posture"),
    "centre of pressure": (_off_balance, "/lift/start/posture"),
    "knee clearance": (_knees, "/lift/start/posture"),
    "box below the floor": (_floor, "/lift/start/posture"),
    "box in the shelf": (_shelf, "/lift/shelf"),
    "unreachable grip": (_unreachable, "/lift/start/grip_m"),
    "grip below half the box": (_low_grip, "/lift/start/grip_m"),
    "posture and grip": (_both, "/lift/start/posture"),
    "neither posture nor grip": (_neither, "/lift/start/posture"),
    "support": (_support, "/options/support"),
    "fatigue": (_fatigue, "/options/fatigue"),
    "coefficient row": (_row, "/prediction/coefficients_rad/trunk"),
    "too few frames": (_few_frames, "/rate_hz"),
    "lift-off": (_lift_off, "/lift/duration_s"),
    "lift-off by the given trajectory": (_lift_off_given, "/prediction/coefficients_rad"),
    "duration range": (_duration, "/lift/duration_s"),
    "terms range": (_terms, "/prediction/terms"),
    "a strength of 0": (_zero_strength, "/options/strength/tables/hip_extension/mean_nm"),
    "a strength under the least": (
        _tiny_strength,
        "/options/strength/tables/elbow_flexion/mean_nm",
    ),
}


def test_a_grip_target_with_no_balance_constraint_gets_a_balanced_boundary(
    client: TestClient,
) -> None:
    """With ``balance: none`` the motion has no balance constraint, but a boundary posture
    must still have its static COP in the support polygon (§18.8): the posture found for a
    grip target is searched there, not picked outside it and then refused."""
    body = _we9()
    body["lift"]["start"] = {"grip_m": [0.39, 0.1525]}
    body["prediction"]["balance"] = "none"
    answer = _post(client, body)
    start = answer["prediction"]["boundaries"]["start"]
    assert start["source"] == "predicted"
    req = P.PredictRequest.from_dict(body)
    b = P.body_of(req)
    q = P.segment_angles(ssp_core.Posture.model_validate(start["posture"]))
    cop = float(P._static(b, np.radians(q)[None]).cop_y_m[0])
    lo, hi = (f * b.stature_m for f in P.SUPPORT_PER_H)
    assert lo - 1e-6 <= cop <= hi + 1e-6


def test_the_least_caller_strength_is_taken(client: TestClient) -> None:
    """At the least caller strength a prediction runs (the objective is finite), where an
    analysis of the same table takes 0 as well."""
    body = _we9()
    least = P.LEAST_CALLER_STRENGTH_NM
    body["options"] = {"strength": {"tables": {"elbow_flexion": {"mean_nm": least, "sd_nm": 1.0}}}}
    answer = _post(client, body)
    assert math.isfinite(answer["prediction"]["objective"])
    assert answer["prediction"]["strength_sources"]["elbow_flexion"] == "caller_table"


@pytest.mark.parametrize("case", list(REJECTED))
def test_rejected(client: TestClient, case: str) -> None:
    mutate, pointer = REJECTED[case]
    body = _we9()
    mutate(body)
    r = client.post(URL, json=body)
    assert r.status_code == 422, r.text
    assert r.headers["content-type"].startswith("application/problem+json")
    pointers = [e["pointer"] for e in r.json()["errors"]]
    assert pointer in pointers


# --- the command line --------------------------------------------------------------------------


def test_ssp_predict(tmp_path: Any, capsys: Any) -> None:
    import orjson

    from app import cli

    body = PREDICTIONS["WE9"]["baseline"]["request"]
    f = tmp_path / "lift.json"
    f.write_bytes(orjson.dumps(body))
    assert cli.main(["predict", str(f)]) == 0
    out = capsys.readouterr()
    answer = orjson.loads(out.out)
    assert answer == P.predict_lift(body)
    assert "balance_not_kept" in out.err
    assert cli.main(["predict", str(f), "--motion-only"]) == 0
    motion = orjson.loads(capsys.readouterr().out)
    assert motion == answer["motion"]
    bad = copy.deepcopy(body)
    bad["lift"]["duration_s"] = 0.1
    f.write_bytes(orjson.dumps(bad))
    assert cli.main(["predict", str(f)]) == 1
    assert "/lift/duration_s" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["WE9", "WE10"])
def test_analytic_dynamics_agree_with_the_analysis(
    optima: dict[str, dict[str, Any]], name: str
) -> None:
    """Step 3's analytic COP against the §14 analysis's finite differences of the motion:
    within 3 mm away from the pelvic blend (±3 frames of 60° < f < 66°)."""
    answer = optima[name]
    req = P.PredictRequest.from_dict(PREDICTIONS[name]["request"])
    body = P.body_of(req)
    st = P._setting(req, body)
    q0 = np.radians(answer["prediction"]["boundaries"]["start"]["q_deg"])
    q1 = np.radians(answer["prediction"]["boundaries"]["end"]["q_deg"])
    prob = P.Problem(body, q0, q1, st)
    c = np.array([answer["prediction"]["coefficients_rad"][r] for r in ROWS])
    _, _, s = P.frame_points(req)
    q, qd, qdd, _ = prob.trajectory(c[None], P.Basis.at(s, st.terms))
    cop = P.pointwise(body, q[0], qd[0], qdd[0]).cop_y_m
    f = np.degrees(q[0, :, 2])
    in_blend = np.flatnonzero((f > 60.0) & (f < 66.0))
    near = np.zeros(s.size, dtype=bool)
    for k in in_blend:
        near[max(0, k - 3) : k + 4] = True
    series = answer["analysis"]["dynamic"]["series"]["center_of_pressure_m"]
    checked = 0
    for k in np.flatnonzero(~near):
        assert abs(series[k][1] - cop[k]) <= 3e-3, (k, series[k][1], cop[k])
        checked += 1
    assert checked > s.size // 2


def test_a_body_over_64_kib_is_refused(client: TestClient) -> None:
    body = copy.deepcopy(PREDICTIONS["WE9"]["request"])
    body["padding"] = "x" * (64 * 1024)
    r = client.post(URL, json=body)
    assert r.status_code == 413, r.text
    assert r.headers["content-type"].startswith("application/problem+json")


@pytest.mark.parametrize("name", ["WE9", "WE10", "WE11"])
def test_exact_derivatives_agree_with_central_differences(name: str) -> None:
    """Step 7's exact gradient and Jacobians (forward mode) against central differences
    (1e-6 rad, one batch) at random coefficient sets, to 1e-6 of each field's largest
    entry; the values beside them are :meth:`Problem.evaluate`'s, bit for bit."""
    req = P.PredictRequest.from_dict(PREDICTIONS[name]["request"])
    body = P.body_of(req)
    setting = P._setting(req, body)
    q0 = P._boundary(req, body, setting, "start").q_deg
    q1 = P._boundary(req, body, setting, "end").q_deg
    prob = P.Problem(body, np.radians(q0), np.radians(q1), setting)
    rng = np.random.default_rng(18)
    fields = ("objective", "smooth_unit", "ranges", "balance", "ground", "box", "residuals")
    for c in (np.zeros(prob.n_var), *rng.normal(0.0, 0.3, (3, prob.n_var))):
        ev, exact = prob.linearise(c)
        direct = prob.evaluate(c.reshape(1, 5, setting.terms))
        for f in (*fields, "by_joint"):
            assert np.array_equal(getattr(ev, f), getattr(direct, f)), f
        fd = P._Differenced(prob)
        batch = fd.at(c)
        for f in fields:
            want, got = fd.grad(getattr(batch, f)), getattr(exact, f)
            assert got.shape == want.shape, f
            scale = float(np.max(np.abs(want)))
            assert scale > 0.0, f
            assert float(np.max(np.abs(got - want))) <= 1e-6 * scale, f
        flat = fd.grad(np.stack([P._flat(batch, i) for i in range(batch.objective.shape[0])]))
        assert float(np.max(np.abs(exact.flat() - flat))) <= 1e-6 * float(np.max(np.abs(flat)))


def test_broken_constraints_are_named_by_how_much() -> None:
    tol = P.VIOLATION_TOL
    margins = {
        "joint_ranges_deg": -2.5,
        "balance_m": -1.0,  # (the balance has its own warning)
        "ground_reaction_bw": -1.0,
        "knee_clearance_m": -0.5 * tol,  # within the tolerance: kept
        "floor_m": -0.01,
        "shelf_m": None,  # no shelf
    }
    assert P._broken_constraints(margins) == [
        "the joint ranges by 2.5 deg",
        "the floor (the box below it) by 0.01 m",
    ]
    assert P._broken_constraints({k: 0.0 for k in margins}) == []


def test_an_integer_field_takes_an_integral_number_and_says_integer(client: TestClient) -> None:
    """terms is an integer, as JSON Schema reads one: 4.0 is 4 (as exertions_per_cycle
    takes 2.0); 4.5 is not; the range says "an integer"."""
    body = _we9()
    body["prediction"]["terms"] = 4.0
    assert client.post(URL, json=body).status_code == 200
    body["prediction"]["terms"] = 4.5
    r = client.post(URL, json=body)
    assert r.status_code == 422
    (err,) = r.json()["errors"]
    assert err["pointer"] == "/prediction/terms" and err["accepted"] == "an integer from 1 to 8"
