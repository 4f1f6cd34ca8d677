"""Motions (docs/model.md §14): the worked examples, the properties of §14, and the HTTP
contract of POST /v1/motions."""

from __future__ import annotations

import copy
import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ssp_core
from app import examples
from ssp_core import linkage
from ssp_core.anthropometry import Bodies
from ssp_core.data import constants as K
from ssp_core.landmarks import ANGLES, LANDMARKS, landmarks_of_posture, posture_dict, posture_row
from ssp_core.statics import WEIGHT_FRACTION
from tests.worked_examples import MOTIONS

# --- the worked examples --------------------------------------------------------------------


# the one copy of the worked examples (tests/worked_examples.py): (motion, values)
WORKED = {name: (example["motion"], example["values"]) for name, example in MOTIONS.items()}


def _lookup(body: dict[str, Any], key: str) -> Any:
    """A worked-example key (``static.peaks.l5s1_compression_n.value``,
    ``dynamic.series.center_of_pressure_m[13]``, ``postures[30].trunk.flexion_deg``,
    ``static.min.ground_vertical_n``) in the JSON answer."""
    node: Any = body
    for part in key.split("."):
        index = None
        if part.endswith("]"):
            part, index = part[:-1].split("[")
        node = node[part]
        if index is not None:
            node = node[int(index)]
    return node


def _close(got: Any, want: Any) -> bool:
    g, w = np.atleast_1d(np.asarray(got, dtype=float)), np.atleast_1d(np.asarray(want, dtype=float))
    return g.shape == w.shape and bool(
        np.all(np.abs(g - w) <= np.where(w == 0, 1e-5, 1e-5 * np.abs(w)))
    )


@pytest.mark.parametrize("name", list(WORKED))
def test_worked_example(name: str) -> None:
    """Every value of the worked example within 1e-5 relative (1e-5 absolute for zeros),
    frames exactly."""
    body, values = WORKED[name]
    got = ssp_core.encode.motion(ssp_core.analyze_motion(body))
    bad = {}
    for key, want in values.items():
        value = got["frames"] if key == "frames" else _lookup(got, key)
        exact = key == "frames" or key.endswith(".frame")
        ok = value == want if exact else _close(value, want)
        if not ok:
            bad[key] = (value, want)
    assert not bad, bad


def test_worked_example_over_http(client, conforms) -> None:
    body, values = WORKED["WE7"]
    r = client.post("/v1/motions", json=body)
    assert r.status_code == 200, r.text[:500]
    conforms("MotionResponse", r.json())
    got = r.json()
    assert got["frames"] == values["frames"]
    for key in ("dynamic.peaks.l5s1_compression_n.value", "static.cumulative_l5s1_compression_ns"):
        assert _close(_lookup(got, key), values[key]), key
    assert got["smoothing"] == {"method": "butterworth", "cutoff_hz": 6.0}
    assert got["time_s"][:3] == [0.0, 0.02, 0.04]


def test_the_example_lift_is_the_worked_one() -> None:
    """The Swagger example WE7 is the worked example's motion (the same frames)."""
    body, _ = WORKED["WE7"]
    assert len(examples.WE7_MOTION["frames"]) == len(body["frames"])
    for a, b in zip(examples.WE7_MOTION["frames"], body["frames"], strict=True):
        fa, fb = a["posture"]["trunk"]["flexion_deg"], b["posture"]["trunk"]["flexion_deg"]
        assert abs(fa - fb) <= 1e-12
        assert a["held_mass_kg"] == b["held_mass_kg"]


# --- random motions -------------------------------------------------------------------------


def _random_motion(
    seed: int, n: int, rate_hz: float, smoothing: dict[str, Any], sex: str = "male"
) -> dict[str, Any]:
    """A smooth random lift-like motion (a few slow sines around a mid posture), with hand
    loads and held masses, well inside every range."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    mid = np.array([60, 5, 10, -50, -40, -60, -30, 80, 95, 70, 100, 110, 80, 100, 85], dtype=float)
    amp = np.array([25, 10, 20, 25, 30, 25, 30, 20, 20, 20, 20, 15, 10, 15, 10], dtype=float)
    freq = rng.uniform(0.2, 1.0, len(ANGLES))
    phase = rng.uniform(0, 2 * np.pi, len(ANGLES))
    angles = mid + amp * rng.uniform(0.3, 1.0, len(ANGLES)) * np.sin(
        2 * np.pi * freq * t[:, None] + phase
    )
    frames = []
    held = rng.uniform(0, 8, 2)
    load = rng.uniform(0, 60)
    for k in range(n):
        frames.append(
            {
                "posture": posture_dict(angles[k]),
                "hand_loads": {
                    "right": {
                        "magnitude_n": load,
                        "vertical_deg": -60.0 + 10 * math.sin(t[k]),
                        "horizontal_deg": 100.0,
                    }
                },
                "held_mass_kg": {"right": float(held[0]), "left": float(held[1])},
            }
        )
    return {
        "subject": {"sex": sex, "percentile": float(rng.uniform(5, 95))},
        "rate_hz": rate_hz,
        "smoothing": smoothing,
        "frames": frames,
    }


SMOOTHINGS = st.sampled_from(
    [{"method": "none"}, {"method": "butterworth"}, {"method": "butterworth", "cutoff_hz": 3}]
)
PROPERTY = settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _rel(a: np.ndarray, b: np.ndarray, scale: float) -> float:
    return float(np.max(np.abs(a - b)) / scale)


@PROPERTY
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(10, 40),
    rate=st.sampled_from([20.0, 50.0, 240.0]),
    smoothing=SMOOTHINGS,
)
def test_constant_posture_dynamic_is_static(seed, n, rate, smoothing) -> None:
    """Every frame the same posture: nothing accelerates, the dynamic analysis is the
    static one (1e-9 relative to each quantity's size: smoothing a constant leaves
    rounding, ~1e-14°, that the second differences turn into ~1e-10 N at 240 Hz, so a
    small component of a vector is compared against the vector)."""
    m = _random_motion(seed, n, rate, smoothing)
    m["frames"] = [copy.deepcopy(m["frames"][0]) for _ in range(n)]
    r = ssp_core.analyze_motion(m)
    s, d = r.static, r.dynamic
    scale = float(np.max(np.abs(s.joint_force_n)))
    assert _rel(d.joint_force_n, s.joint_force_n, scale) < 1e-9
    assert (
        _rel(d.joint_moment_nm, s.joint_moment_nm, float(np.max(np.abs(s.joint_moment_nm)))) < 1e-9
    )
    assert np.allclose(d.l5s1.compression_n, s.l5s1.compression_n, rtol=1e-9, atol=0)
    R = s.ground.reaction_n
    assert np.all(
        np.linalg.norm(d.ground.reaction_n - R, axis=1) <= 1e-9 * np.linalg.norm(R, axis=1)
    )
    assert np.allclose(
        r.dynamic_summary.peak_value[[0, 3]], r.static_summary.peak_value[[0, 3]], rtol=1e-9
    )
    assert not any(r.not_still)


@PROPERTY
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(10, 60),
    rate=st.sampled_from([25.0, 50.0, 120.0]),
    smoothing=SMOOTHINGS,
    sex=st.sampled_from(["male", "female"]),
)
def test_dynamic_ground_reaction_is_static_plus_mass_times_acceleration(
    seed, n, rate, smoothing, sex
) -> None:
    """R_z dynamic = R_z static + Σ m_i a_iz over the segments and the held objects
    (1e-9 BW), the accelerations taken here from the reported postures."""
    m = _random_motion(seed, n, rate, smoothing, sex)
    r = ssp_core.analyze_motion(m)
    H, mass = float(r.static.stature_m[0]), float(r.static.mass_kg[0])
    bodies = Bodies(np.full(n, H), np.full(n, mass))
    from ssp_core.landmarks import posture_arrays

    link = linkage.build(bodies, posture_arrays(r.angles_deg))
    dt = 1.0 / rate

    def acc(x: np.ndarray) -> np.ndarray:
        return np.gradient(np.gradient(x, dt, axis=0, edge_order=2), dt, axis=0, edge_order=2)

    held = np.array([[f["held_mass_kg"]["right"], f["held_mass_kg"]["left"]] for f in m["frames"]])
    extra = (mass * WEIGHT_FRACTION * acc(link.coms)[..., 2]).sum(axis=1)
    extra += (held * acc(link.points[:, linkage.HANDS])[..., 2]).sum(axis=1)
    bw = mass * K.G_M_PER_S2
    gap = r.dynamic.ground.reaction_n[:, 2] - (r.static.ground.reaction_n[:, 2] + extra)
    assert np.max(np.abs(gap)) < 1e-9 * bw
    # the audit holds with the inertial loads (d'Alembert)
    assert np.max(r.dynamic.max_force_residual_n) < 1e-9 * bw
    assert np.max(r.dynamic.max_moment_residual_nm) < 1e-9 * bw


def _mirror_frame(f: dict[str, Any]) -> dict[str, Any]:
    p = f["posture"]
    trunk = dict(p["trunk"])
    trunk["lateral_bend_deg"] = -trunk["lateral_bend_deg"]
    trunk["axial_rotation_deg"] = -trunk["axial_rotation_deg"]

    def load(h: dict[str, float] | None) -> dict[str, float] | None:
        if h is None:
            return None
        a = h["horizontal_deg"]
        return {**h, "horizontal_deg": 180.0 - a if a >= 0 else -180.0 - a}

    loads = f.get("hand_loads") or {}
    out = {
        "posture": {"trunk": trunk, "right": p["left"], "left": p["right"]},
        "hand_loads": {"right": load(loads.get("left")), "left": load(loads.get("right"))},
        "held_mass_kg": {"right": f["held_mass_kg"]["left"], "left": f["held_mass_kg"]["right"]},
    }
    return out


def _mirror_name(name: str) -> str:
    for a, b in (("right_", "left_"), ("left_", "right_")):
        if name.startswith(a):
            return b + name[len(a) :]
    return name


_MIRROR_JOINT = np.array([linkage.JOINTS.index(_mirror_name(j)) for j in linkage.JOINTS])


@PROPERTY
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(10, 40), smoothing=SMOOTHINGS)
def test_mirror_symmetry_frame_by_frame(seed, n, smoothing) -> None:
    """The mirrored motion's every frame is the mirror of the motion's (§12), static and
    dynamic: joint loads, L5/S1 and L4/L5 compression, the ground reaction and the COP."""
    m = _random_motion(seed, n, 50.0, smoothing)
    mm = {**m, "frames": [_mirror_frame(f) for f in m["frames"]]}
    a, b = ssp_core.analyze_motion(m), ssp_core.analyze_motion(mm)
    flip_f = np.array([-1.0, 1.0, 1.0])
    flip_m = np.array([1.0, -1.0, -1.0])
    for x, y in ((a.static, b.static), (a.dynamic, b.dynamic)):
        fs = float(np.max(np.abs(x.joint_force_n)))
        ms = float(np.max(np.abs(x.joint_moment_nm)))
        assert _rel(y.joint_force_n[:, _MIRROR_JOINT], x.joint_force_n * flip_f, fs) < 1e-9
        assert _rel(y.joint_moment_nm[:, _MIRROR_JOINT], x.joint_moment_nm * flip_m, ms) < 1e-9
        assert np.allclose(y.l5s1.compression_n, x.l5s1.compression_n, rtol=1e-9)
        assert np.allclose(
            y.l4l5.min_intensity.compression_n, x.l4l5.min_intensity.compression_n, rtol=1e-6
        )
        assert np.allclose(y.ground.reaction_n, x.ground.reaction_n * flip_f, rtol=1e-9, atol=1e-9)
        cop = x.balance.center_of_pressure_m * np.array([-1.0, 1.0])
        assert np.allclose(y.balance.center_of_pressure_m, cop, rtol=1e-9, atol=1e-12)


def _frame_task(m: dict[str, Any], k: int) -> dict[str, Any]:
    """Frame k as a task: each held mass a hand load m g straight down, added as a vector."""
    f = m["frames"][k]
    loads = {}
    for s in ("right", "left"):
        h = (f.get("hand_loads") or {}).get(s)
        v = np.zeros(3)
        if h is not None:
            e, a = math.radians(h["vertical_deg"]), math.radians(h["horizontal_deg"])
            v += h["magnitude_n"] * np.array(
                [math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)]
            )
        v[2] -= f["held_mass_kg"][s] * K.G_M_PER_S2
        mag = float(np.linalg.norm(v))
        if mag > 0:
            loads[s] = {
                "magnitude_n": mag,
                "vertical_deg": math.degrees(math.asin(v[2] / mag)),
                "horizontal_deg": math.degrees(math.atan2(v[1], v[0])),
            }
    return {"subject": m["subject"], "posture": f["posture"], "hand_loads": loads}


def _numbers(x: Any, path: str = "") -> dict[str, float]:
    """Every number of a JSON answer, by path."""
    out: dict[str, float] = {}
    if isinstance(x, dict):
        for k, v in x.items():
            out.update(_numbers(v, f"{path}/{k}"))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            out.update(_numbers(v, f"{path}/{i}"))
    elif isinstance(x, int | float) and not isinstance(x, bool):
        out[path] = float(x)
    return out


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(0, 11))
def test_unsmoothed_frame_is_the_task_of_that_frame(seed, k) -> None:
    """With smoothing none, frame k's static analysis is the analysis of frame k as a task
    (a held mass a hand load m g down added to that hand's load), 1e-12 relative."""
    m = _random_motion(seed, 12, 50.0, {"method": "none"})
    r = ssp_core.analyze_motion(m)
    got = _numbers(ssp_core.encode.analysis(r.static, k))
    want = _numbers(ssp_core.encode.analysis(ssp_core.analyze(_frame_task(m, k))))
    assert got.keys() == want.keys()
    assert not _differences(got, want)


HAND_LOAD_SCALE_N = 1000.0  # the hand loads' magnitudes in these motions are below this


def _differences(got: dict[str, float], want: dict[str, float]) -> dict[str, Any]:
    """The numbers that differ by more than 1e-12 of max(|value|, 1). The task's hand load
    is the motion's load plus the held weight written as (magnitude, e, a), which rounds
    in the last bit; the L4/L5 programs' muscle forces move with that bit up to the
    solver's tolerance (seen: 1e-12 N on a 0.006 N muscle), so they get 1e-9. That last
    bit is one of the hand load's magnitude (up to some hundred N), so a small component
    is compared at that scale (seen: 1.8e-12 N on a 0.012 N component of a 160 N load)."""
    bad = {}
    for p, v in want.items():
        tol = 1e-9 if "/muscles_n/" in p else 1e-12
        if abs(got[p] - v) > tol * max(abs(v), HAND_LOAD_SCALE_N):
            bad[p] = (got[p], v)
    return bad


def test_unsmoothed_frame_is_post_analyses_of_that_frame(client) -> None:
    m = _random_motion(7, 12, 50.0, {"method": "none"})
    r = client.post("/v1/motions?include=frames", json=m)
    assert r.status_code == 200, r.text[:300]
    for k in (0, 5, 11):
        single = client.post("/v1/analyses", json=_frame_task(m, k)).json()
        got, want = _numbers(r.json()["frames_detail"][k]["static"]), _numbers(single)
        assert got.keys() == want.keys()
        assert not _differences(got, want)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    up=st.sampled_from(["+z", "+y"]),
    units=st.sampled_from(["m", "mm"]),
)
def test_a_motion_by_landmarks_is_the_motion_of_its_postures(seed, up, units) -> None:
    """Frames given by landmarks analyse as the frames given by the postures they derive."""
    m = _random_motion(seed, 20, 50.0, {"method": "butterworth"})
    rows = np.array([posture_row(f["posture"]) for f in m["frames"]])
    first = ssp_core.analyze(_frame_task(m, 0))
    H, mass = float(first.stature_m[0]), float(first.mass_kg[0])
    pts = landmarks_of_posture(Bodies(np.full(20, H), np.full(20, mass)), rows, up, units)
    by_landmarks = copy.deepcopy(m)
    by_landmarks["landmark_frame"] = {"up": up, "units": units}
    for k, f in enumerate(by_landmarks["frames"]):
        del f["posture"]
        f["landmarks"] = {name: pts[k, j].tolist() for j, name in enumerate(LANDMARKS)}
    derived = ssp_core.landmarks.derive_posture(pts, up, units)
    by_postures = copy.deepcopy(m)
    for k, f in enumerate(by_postures["frames"]):
        f["posture"] = posture_dict(derived.angles_deg[k])
    a = ssp_core.encode.motion(ssp_core.analyze_motion(by_landmarks))
    b = ssp_core.encode.motion(ssp_core.analyze_motion(by_postures))
    fit_codes = {code for code, _, _ in ssp_core.landmarks.FIT_WARNINGS}
    assert [w for w in a.pop("warnings") if w["code"] not in fit_codes] == b.pop("warnings")
    assert a == b


# --- HTTP: the bad motions --------------------------------------------------------------------


def _we7() -> dict[str, Any]:
    return copy.deepcopy(WORKED["WE7"][0])


def _only(body: dict[str, Any]) -> dict[str, Any]:
    return body["errors"][0]


def test_fewer_than_10_frames(client, problem) -> None:
    m = _we7()
    m["frames"] = m["frames"][:9]
    e = _only(problem(client.post("/v1/motions", json=m), 422, "validation-error"))
    assert e["pointer"] == "/frames"
    assert "10" in e["accepted"]


def test_cutoff_at_or_above_half_the_rate(client, problem) -> None:
    m = _we7()
    m["smoothing"] = {"method": "butterworth", "cutoff_hz": 25}
    e = _only(problem(client.post("/v1/motions", json=m), 422, "validation-error"))
    assert e["pointer"] == "/smoothing/cutoff_hz"
    assert "25 Hz" in e["accepted"]


def test_nan_coordinates(client, problem) -> None:
    m = copy.deepcopy(examples.LANDMARK_MOTION)
    m["frames"][4]["landmarks"]["left_knee"][1] = float("nan")
    r = client.post(
        "/v1/motions", content=json.dumps(m), headers={"content-type": "application/json"}
    )
    e = _only(problem(r, 422))
    assert e["pointer"] == "/frames/4/landmarks/left_knee/1"


def test_coincident_hips(client, problem) -> None:
    m = copy.deepcopy(examples.LANDMARK_MOTION)
    lm = m["frames"][6]["landmarks"]
    lm["left_hip"] = list(lm["right_hip"])
    e = _only(problem(client.post("/v1/motions", json=m), 422))
    assert e["pointer"] == "/frames/6/landmarks/right_hip"


def test_both_posture_and_landmarks(client, problem) -> None:
    m = copy.deepcopy(examples.LANDMARK_MOTION)
    m["frames"][2]["posture"] = _we7()["frames"][0]["posture"]
    e = _only(problem(client.post("/v1/motions", json=m), 422))
    assert e["pointer"] == "/frames/2/posture"


def test_a_frame_that_lifts_off(client, problem) -> None:
    m = _we7()
    up = {"magnitude_n": 1500, "vertical_deg": 90, "horizontal_deg": 90}
    m["frames"][17]["hand_loads"] = {"right": up}
    body = problem(client.post("/v1/motions", json=m), 422, "invalid-task")
    assert [e["pointer"] for e in body["errors"]] == ["/frames/17/hand_loads"]


def test_a_frame_that_its_inertia_lifts_off(client, problem) -> None:
    """Frame 30 of WE7 (unsmoothed) leaning back to 180°: the trunk swings 136° in 20 ms and
    back, and the frames beside it (whose second differences see the swing) lift off."""
    m = _we7()
    m["smoothing"] = {"method": "none"}
    m["frames"][30]["posture"]["trunk"]["flexion_deg"] = 180
    body = problem(client.post("/v1/motions", json=m), 422, "invalid-task")
    pointers = {e["pointer"] for e in body["errors"]}
    # the frames beside the jump accelerate upward: those lift off
    assert pointers == {"/frames/28", "/frames/32"}
    assert all("inertial loads lift" in e["message"] for e in body["errors"])


def test_more_frames_than_the_limit_is_413(make_client, problem) -> None:
    c = make_client(motion_max_frames=50)
    body = problem(c.post("/v1/motions", json=_we7()), 413, "motion-too-large")
    assert _only(body)["pointer"] == "/frames"
    assert "50" in _only(body)["accepted"]


def test_the_frame_limit_is_checked_before_the_frames_are_validated(make_client, problem) -> None:
    """Too many frames is a 413 before any frame is validated (20 000 of them held the
    event loop about 2 s to be refused), on both operations that take a motion."""
    c = make_client(motion_max_frames=50)
    m = {**_we7(), "frames": [{"junk": k} for k in range(51)]}  # none of them valid
    for path in ("/v1/motions", "/v1/figures/motion"):
        body = problem(c.post(path, json=m), 413, "motion-too-large")
        assert _only(body)["pointer"] == "/frames"


def test_the_body_limit_fits_the_frame_limit(make_client, problem) -> None:
    from app.middleware import motion_max_body_bytes

    c = make_client(motion_max_frames=100)
    m = _we7()
    m["frames"] += [copy.deepcopy(m["frames"][-1]) for _ in range(29)]  # still at the end
    assert len(json.dumps(m)) < motion_max_body_bytes(100)
    assert c.post("/v1/motions", json=m).status_code == 200
    huge = json.dumps({**m, "pad": "x" * motion_max_body_bytes(100)})
    r = c.post("/v1/motions", content=huge, headers={"content-type": "application/json"})
    problem(r, 413, "content-too-large")


def test_include_frames(client, conforms) -> None:
    m = _we7()
    m["frames"] = m["frames"][:12]
    r = client.post("/v1/motions?include=frames", json=m)
    assert r.status_code == 200
    body = r.json()
    conforms("MotionResponse", body)
    assert len(body["frames_detail"]) == 12
    assert "frames_detail" not in client.post("/v1/motions", json=m).json()


def test_warnings_are_grouped_with_their_frames(client) -> None:
    """A motion that starts moving: motion_not_still_at_ends on the first frames; a
    posture warning over a run of frames, once, with its first and last frame."""
    m = _we7()
    bends = [35 * math.sin(math.pi * (k - 10) / 40) if 10 <= k <= 50 else 0 for k in range(71)]
    for k, f in enumerate(m["frames"]):
        f["posture"]["trunk"]["lateral_bend_deg"] = bends[k]
        f["posture"]["trunk"]["flexion_deg"] = 20 + k
    m["smoothing"] = {"method": "none"}
    r = client.post("/v1/motions", json=m)
    assert r.status_code == 200, r.text[:300]
    w = r.json()["warnings"]
    bend = [x for x in w if x["code"] == "lateral_bend_large"]
    large = [k for k, b in enumerate(bends) if b > 30]
    assert bend == [{**bend[0], "frames": [large[0], large[-1]]}]
    assert bend[0]["field"] == "/posture/trunk/lateral_bend_deg"
    ends = {x["field"]: x["frames"] for x in w if x["code"] == "motion_not_still_at_ends"}
    assert ends == {"/frames/0": [0, 2], "/frames/68": [68, 70]}


def test_a_long_motion_in_the_worker_processes_answers_as_in_process(make_client) -> None:
    """From 800 frames the frames' analyses go to the batch processes in blocks; the answer
    is the in-process one (1e-12)."""
    m = _we7()
    m["frames"] += [copy.deepcopy(m["frames"][-1]) for _ in range(830 - len(m["frames"]))]
    c = make_client(batch_processes=2)
    assert not c.app.state.analyzer.runs_here(2 * -(-830 // ssp_core.parallel.PIECE_ROWS))
    r = c.post("/v1/motions", json=m)
    assert r.status_code == 200, r.text[:300]
    got = _numbers(r.json())
    want = _numbers(ssp_core.encode.motion(ssp_core.analyze_motion(m)))
    assert got.keys() == want.keys()
    assert not _differences(got, want)


def test_frames_detail_is_offered_up_to_its_limit(client, problem, monkeypatch) -> None:
    from app.routes import motions as route

    monkeypatch.setattr(route, "DETAIL_MAX_FRAMES", 11)
    m = _we7()
    m["frames"] = m["frames"][:12]
    body = problem(client.post("/v1/motions?include=frames", json=m), 413, "motion-too-large")
    assert _only(body)["parameter"] == "include"
    assert client.post("/v1/motions", json=m).status_code == 200
