"""docs/model.md §15: joint strength — demands, percent capable, options, the API shape.

The worked examples are computed from today's pipeline (tests/strength_pipeline.py) and
compared with the reference values copied below, within 1e-5 relative.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from ssp_core import encode, strength
from ssp_core.data import table
from ssp_core.encode import strength_json as task_json
from ssp_core.strength import (
    DIRECTIONS,
    ENTRIES,
    ENTRY,
    TABLE_KEYS,
    Demands,
    assess,
    elbow_axes,
)
from ssp_core.task import StrengthOptions

from . import strength_pipeline as pipe
from .support import WORKED_EXAMPLES, mirror_task, tasks

FIELDS = ("direction", "angle_deg", "demand_nm", "mean_nm", "sd_nm", "percent_capable")
# docs/model.md §11's worked examples: strength of the lower limbs (values copied from
# the reference computation; the other entries have no default table).
EXPECTED_STRENGTH = {
    "WE1": {
        "right_hip": ("extension", 0.0, 0.0, 150.8713698, 45.91737341, 99.94913793),
        "right_knee": ("extension", 0.0, 0.0, 35.30583686, 8.664009047, 99.99769928),
        "right_ankle": ("plantarflexion", 0.0, 0.0, 119.6885505, 27.71734853, 99.9992134),
        "left_hip": ("extension", 0.0, 0.0, 150.8713698, 45.91737341, 99.94913793),
        "left_knee": ("extension", 0.0, 0.0, 35.30583686, 8.664009047, 99.99769928),
        "left_ankle": ("plantarflexion", 0.0, 0.0, 119.6885505, 27.71734853, 99.9992134),
    },
    "WE2": {
        "right_hip": ("extension", 60.0, 107.9541261, 206.3420409, 53.58052996, 96.68405742),
        "right_knee": ("flexion", 0.0, -107.9541261, 78.26296788, 14.67430648, 2.151888788),
        "right_ankle": ("plantarflexion", 0.0, 107.9541261, 99.22049126, 32.4374683, 39.38704734),
        "left_hip": ("extension", 60.0, 107.9541261, 206.3420409, 53.58052996, 96.68405742),
        "left_knee": ("flexion", 0.0, -107.9541261, 78.26296788, 14.67430648, 2.151888788),
        "left_ankle": ("plantarflexion", 0.0, 107.9541261, 99.22049126, 32.4374683, 39.38704734),
    },
    "WE3": {
        "right_hip": ("extension", 30.0, 134.7066883, 343.7895913, 104.6316148, 97.71566573),
        "right_knee": ("flexion", 20.0, -63.577634, 198.6953457, 34.25781822, 99.9959957),
        "right_ankle": ("plantarflexion", 10.0, 134.2270009, 207.9692601, 48.16130234, 93.71340457),
        "left_hip": ("extension", 30.0, 33.14942494, 343.7895913, 104.6316148, 99.85056313),
        "left_knee": ("flexion", 20.0, -19.98750221, 198.6953457, 34.25781822, 99.99999089),
        "left_ankle": ("plantarflexion", 10.0, 38.9852227, 207.9692601, 48.16130234, 99.97748571),
    },
    "WE4": {
        "right_hip": ("flexion", 0.0, -40.84177055, 93.45054514, 24.28242512, 98.48649155),
        "right_knee": ("extension", 0.0, 79.76185055, 7.028338991, 1.237694917, 0.0),
        "right_ankle": ("dorsiflexion", 0.0, -114.4416106, 19.31974906, 4.293277569, 0.0),
        "left_hip": ("flexion", 0.0, -40.84177055, 93.45054514, 24.28242512, 98.48649155),
        "left_knee": ("extension", 0.0, 79.76185055, 7.028338991, 1.237694917, 0.0),
        "left_ankle": ("dorsiflexion", 0.0, -114.4416106, 19.31974906, 4.293277569, 0.0),
    },
    "WE5": {
        "right_hip": ("extension", 0.0, 56.5717834, 150.8713698, 45.91737341, 97.99966579),
        "right_knee": ("flexion", 0.0, -101.8963034, 116.8413767, 20.14506494, 77.09177592),
        "right_ankle": ("plantarflexion", 0.0, 142.2827434, 119.6885505, 27.71734853, 20.74891357),
        "left_hip": ("flexion", 0.0, -1.018383403, 166.7329021, 36.88781021, 99.99964786),
        "left_knee": ("extension", 0.0, 1.018383403, 35.30583686, 8.664009047, 99.99621242),
        "left_ankle": ("dorsiflexion", 0.0, -1.018383403, 47.35292572, 7.174685715, 99.99999999),
    },
}

UPPER_BODY_KEYS = strength.UPPER_BODY_TABLE_KEYS
#: a request giving every upper-body table, so that every entry has a percent capable
ALL_TABLES = StrengthOptions.model_validate(
    {
        "tables": {
            k: {"mean_nm": 40.0 + 5 * i, "sd_nm": 10.0 + i} for i, k in enumerate(UPPER_BODY_KEYS)
        }
    }
)
settings_ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def close(got: float | None, want: float | str | None, rel: float = 1e-5) -> bool:
    if isinstance(want, str) or want is None or got is None:
        return got == want
    if want == 0.0:
        return abs(got) <= 1e-5
    return abs(got - want) <= rel * abs(want)


# -- the worked examples --------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(EXPECTED_STRENGTH))
def test_worked_example_strength(name: str) -> None:
    e = pipe.evaluate([WORKED_EXAMPLES[name]])
    got = task_json(e.strength, 0)
    for entry, values in EXPECTED_STRENGTH[name].items():
        for field, want in zip(FIELDS, values, strict=True):
            assert close(got[entry][field], want), (name, entry, field, got[entry][field], want)
        assert got[entry]["source"] == "anderson_2007"
    # without a table the upper body reports its demand and nulls
    for entry in ENTRIES[6:]:
        row = got[entry]
        assert row["percent_capable"] is None and row["source"] is None and row["mean_nm"] is None
        assert row["angle_deg"] is None and math.isfinite(row["demand_nm"])


def test_worked_example_verdicts_follow_the_sex_limits() -> None:
    # WE2 (female): 2.15 % is between 75 and 1 %; WE5 (male): 20.7 % is under 25 %.
    we2 = task_json(pipe.evaluate([WORKED_EXAMPLES["WE2"]]).strength, 0)
    we5 = task_json(pipe.evaluate([WORKED_EXAMPLES["WE5"]]).strength, 0)
    assert we2["right_knee"]["verdict"] == "between_limits"
    assert we2["right_hip"]["verdict"] == "above_design_limit"  # 96.7 % >= 75 %
    assert we5["right_ankle"]["verdict"] == "below_upper_limit"
    assert we5["right_hip"]["verdict"] == "between_limits"  # 98.0 % < 99 %


def test_upper_body_demands_of_a_forward_reach() -> None:
    # WE4: arms straight forward, hands pushed back: the forearm and arm weights flex
    # the elbow and shoulder; the push extends the trunk, which the flexors resist.
    d = task_json(pipe.evaluate([WORKED_EXAMPLES["WE4"]]).strength, 0)
    for side in ("right", "left"):
        assert d[f"{side}_elbow"]["direction"] == "flexion" and d[f"{side}_elbow"]["demand_nm"] > 0
        sag = d[f"{side}_shoulder_sagittal"]
        assert sag["direction"] == "flexion" and sag["demand_nm"] > 0
        assert d[f"{side}_shoulder_frontal"]["demand_nm"] == 0.0
    assert d["torso_sagittal"]["direction"] == "flexion"
    assert close(d["torso_sagittal"]["demand_nm"], -65.32829)  # -(L5/S1 M_x), §11: 65.33
    assert d["torso_lateral"]["demand_nm"] == 0.0 and d["torso_twist"]["demand_nm"] == 0.0


def test_arm_out_to_the_side_is_an_abduction_demand() -> None:
    d = task_json(pipe.evaluate([WORKED_EXAMPLES["WE5"]]).strength, 0)
    assert d["right_shoulder_frontal"]["direction"] == "abduction"
    assert d["right_shoulder_frontal"]["demand_nm"] > 0
    # the arm's weight is the whole of it: the forward pull is about the vertical
    assert d["right_shoulder_sagittal"]["demand_nm"] == 0.0
    mirrored = task_json(pipe.evaluate([mirror_task(WORKED_EXAMPLES["WE5"])]).strength, 0)
    assert mirrored["left_shoulder_frontal"]["direction"] == "abduction"
    assert close(
        mirrored["left_shoulder_frontal"]["demand_nm"],
        d["right_shoulder_frontal"]["demand_nm"],
        1e-12,
    )


# -- the elbow's hinge axis -----------------------------------------------------------------
def unit(*v: float) -> np.ndarray:
    a = np.array(v, dtype=float)
    return a / np.linalg.norm(a)


X, Y, Z = unit(1, 0, 0), unit(0, 1, 0), unit(0, 0, 1)


def axes(u: np.ndarray, f: np.ndarray, side: int = 0, lateral=X, forward=Y) -> np.ndarray:
    """The elbow axis of one arm (side 0 right, 1 left) of an erect trunk (l = X, a = Y)."""
    arms_u, arms_f = np.tile(Z, (1, 2, 1)), np.tile(-Z, (1, 2, 1))
    arms_u[0, side], arms_f[0, side] = u, f
    return elbow_axes(arms_u, arms_f, lateral[None], forward[None])[0, side]


def test_elbow_axis_fallbacks() -> None:
    down, forward, up = -Z, Y, Z
    cases = {
        "hanging straight (180 deg): l": (down, down, 0, X),
        "hanging, forearm forward (hinge): +l": (down, forward, 0, X),
        "left arm hanging, forearm forward: +l too": (down, forward, 1, X),
        "straight forward: l": (forward, forward, 0, X),
        "forward, forearm up (hinge)": (forward, up, 0, X),
        "out to the right, straight: +a": (X, X, 0, Y),
        "left arm out to the left, straight: -a, the mirror image": (-X, -X, 1, -Y),
        "folded back on itself (0 deg): l": (forward, -forward, 0, X),
        "straight back and up at 45 deg: l": (unit(0, -1, 1), unit(0, -1, 1), 0, X),
    }
    for name, (u, f, side, want) in cases.items():
        np.testing.assert_allclose(axes(u, f, side), want, atol=1e-12, err_msg=name)


def test_elbow_fallback_follows_the_trunk() -> None:
    # a trunk turned 30 deg to the left: l and a turn with it; a hanging straight arm's
    # axis is that l
    c, s_ = math.cos(math.radians(30)), math.sin(math.radians(30))
    lateral, forward = unit(c, s_, 0), unit(-s_, c, 0)
    got = axes(-Z, -Z, 0, lateral, forward)
    np.testing.assert_allclose(got, lateral, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    behind_deg=st.floats(-30.0, 30.0),
    side_deg=st.floats(-20.0, 20.0),
    bend_deg=st.floats(0.0, 9.9),
    step_deg=st.floats(1e-6, 0.5),
)
def test_elbow_axis_is_continuous_across_the_vertical(
    behind_deg: float, side_deg: float, bend_deg: float, step_deg: float
) -> None:
    """A near-straight arm swinging through the vertical (where the old fallback u x Z
    flipped sign, 5.7 deg behind it): a small step of the arm turns the axis a little."""

    def arm(pitch_deg: float) -> tuple[np.ndarray, np.ndarray]:
        p, q = math.radians(pitch_deg), math.radians(side_deg)
        u = unit(math.sin(q), -math.sin(p) * math.cos(q), -math.cos(p) * math.cos(q))
        b = math.radians(bend_deg)  # forearm bent forward by less than 10 deg: fallback
        f = unit(*(math.cos(b) * u + math.sin(b) * np.cross(X, u)))
        return u, f

    one = axes(*arm(behind_deg))
    two = axes(*arm(behind_deg + step_deg))
    assert abs(np.linalg.norm(one) - 1.0) < 1e-12
    assert one @ two > math.cos(math.radians(2 * step_deg)) - 1e-12


def test_elbow_hinge_axis_is_the_bend() -> None:
    # every bend is a flexion about unit(u_upper x u_fore), whichever way it bends
    for f in (unit(0, 1, 1), unit(0, 1, -1), unit(-1, 1, 0)):
        np.testing.assert_allclose(axes(Y, f), unit(*np.cross(Y, f)), atol=1e-12)


# -- percent capable ------------------------------------------------------------------------
def synthetic(demand_nm: np.ndarray, angle_deg: np.ndarray) -> Demands:
    demand = np.where(np.abs(demand_nm) < 1e-6, 0.0, demand_nm)
    return Demands(demand, angle_deg, demand < 0)


def legs_angles(hip: float, knee: float, ankle: float, n: int = 1) -> np.ndarray:
    a = np.full((n, len(ENTRIES)), np.nan)
    for side in ("right", "left"):
        a[:, ENTRY[f"{side}_hip"]] = hip
        a[:, ENTRY[f"{side}_knee"]] = knee
        a[:, ENTRY[f"{side}_ankle"]] = ankle
    return a


def test_default_curve_by_hand() -> None:
    # male 55-65 knee extension at 30 deg: c1 0.156, c2 1.225, c3 1.173, SD(c1) 0.031
    mass, height = 80.0, 1.75
    d = synthetic(np.full((1, len(ENTRIES)), 50.0), legs_angles(10.0, 30.0, 5.0))
    s = assess(
        d, ["male"], np.array([mass]), np.array([height]), StrengthOptions(age_group="55-65")
    )
    k = ENTRY["right_knee"]
    mean = 0.156 * mass * 9.81 * height * math.cos(1.225 * (math.radians(30.0) - 1.173))
    sd = 0.031 / 0.156 * mean
    assert s.mean_nm[0, k] == pytest.approx(mean, rel=1e-12)
    assert s.sd_nm[0, k] == pytest.approx(sd, rel=1e-12)
    pct = 100 * 0.5 * math.erfc(-((mean - 50.0) / sd) / math.sqrt(2))
    assert s.percent_capable[0, k] == pytest.approx(pct, rel=1e-9)
    assert DIRECTIONS[s.direction[0, k]] == "extension"
    # a negative demand selects knee flexion: c1 0.081, c2 0.986, c3 0.523
    d2 = synthetic(np.full((1, len(ENTRIES)), -50.0), legs_angles(10.0, 30.0, 5.0))
    s2 = assess(
        d2, ["male"], np.array([mass]), np.array([height]), StrengthOptions(age_group="55-65")
    )
    flex = 0.081 * mass * 9.81 * height * math.cos(0.986 * (math.radians(30.0) - 0.523))
    assert s2.mean_nm[0, k] == pytest.approx(flex, rel=1e-12)
    assert DIRECTIONS[s2.direction[0, k]] == "flexion"


def test_past_the_curve_is_zero_with_the_warning() -> None:
    # male 18-25 knee extension: |1.258 (theta - 1.133)| >= pi/2 from 136.5 deg of flexion
    edge_deg = math.degrees(1.133 + 0.5 * math.pi / 1.258)
    angles = legs_angles(0.0, edge_deg + 0.5, 0.0, 2)
    angles[1] = legs_angles(0.0, edge_deg - 0.5, 0.0)[0]
    d = synthetic(np.full((2, len(ENTRIES)), 10.0), angles)
    s = assess(d, ["male", "male"], np.array([80.0, 80.0]), np.array([1.75, 1.75]))
    k = ENTRY["left_knee"]
    assert s.mean_nm[0, k] == 0.0 and s.percent_capable[0, k] == 0.0 and s.out_of_range[0, k]
    assert s.mean_nm[1, k] > 0.0 and not s.out_of_range[1, k]
    assert s.verdict[0, k] == strength.VERDICTS.index("below_upper_limit")
    assert s.out_of_range.any(axis=1).tolist() == [True, False]
    warnings = encode.out_of_range_warnings(s, 0)
    assert {w["field"] for w in warnings} == {
        "/posture/right/lower_leg_deg",
        "/posture/left/lower_leg_deg",
    }
    assert all(w["code"] == "strength_out_of_range" for w in warnings)
    assert encode.out_of_range_warnings(s, 1) == []
    # a request's own table for that direction takes over: no warning, source request
    req = StrengthOptions.model_validate(
        {"tables": {"knee_extension": {"mean_nm": 100.0, "sd_nm": 20.0}}}
    )
    s2 = assess(d, ["male", "male"], np.array([80.0, 80.0]), np.array([1.75, 1.75]), req)
    assert not s2.out_of_range[:, k].any()
    assert s2.percent_capable[0, k] == pytest.approx(100 * 0.5 * math.erfc(-4.5 / math.sqrt(2)))


def test_zero_demand_takes_the_first_direction() -> None:
    tiny = np.full((2, len(ENTRIES)), -5e-7)
    tiny[1] = -2e-6
    inp, link, st_ = pipe.arrays([WORKED_EXAMPLES["WE1"]])
    moment = np.repeat(st_.moment_nm, 2, axis=0) * 0.0
    moment[0, :, 0] = 5e-7  # every joint's M_x just under the threshold
    moment[1, :, 0] = 2e-6
    p = inp.posture
    rep = lambda a: np.repeat(a, 2, axis=0)  # noqa: E731
    d = strength.demands(
        moment, rep(p.leg_deg), rep(p.flexion_deg), rep(p.arm_dir), rep(link.trunk_axis),
        rep(link.shoulder_line), rep(link.disc_compression_axis), rep(link.disc_shear_axis),
    )  # fmt: skip
    first = [DIRECTIONS.index(strength.ENTRY_DIRECTIONS[e][0]) for e in ENTRIES]
    assert d.direction[0].tolist() == first
    assert (d.demand_nm[0] == 0.0).all()
    # 2e-6 counts: the hip sees -M_x (flexion), the knee +M_x (extension)
    assert DIRECTIONS[d.direction[1, ENTRY["right_hip"]]] == "flexion"
    assert DIRECTIONS[d.direction[1, ENTRY["right_knee"]]] == "extension"
    assert DIRECTIONS[d.direction[1, ENTRY["torso_sagittal"]]] == "flexion"


# demands of one sign (0 would select the first direction: another curve)
magnitudes = st.floats(1e-3, 2000.0, allow_nan=False)


@settings_
@given(
    sex=st.sampled_from(["male", "female"]),
    age=st.sampled_from(strength.AGE_GROUPS),
    hip=st.floats(-90, 180),
    knee=st.floats(-10, 180),
    ankle=st.floats(-90, 90),
    a=magnitudes,
    b=magnitudes,
    negative=st.booleans(),
)
def test_percent_capable_falls_as_the_demand_grows(
    sex: str, age: str, hip: float, knee: float, ankle: float, a: float, b: float, negative: bool
) -> None:
    lo, hi = sorted((a, b))
    sign = -1.0 if negative else 1.0
    demand = np.empty((2, len(ENTRIES)))
    demand[0], demand[1] = sign * lo, sign * hi
    angles = legs_angles(hip, knee, ankle, 2)
    opts = ALL_TABLES.model_copy(update={"age_group": age})
    s = assess(synthetic(demand, angles), [sex, sex], np.full(2, 75.0), np.full(2, 1.7), opts)
    assert not np.isnan(s.percent_capable).any()
    assert (s.percent_capable[1] <= s.percent_capable[0]).all()
    assert ((s.percent_capable >= 0) & (s.percent_capable <= 100)).all()
    assert (s.verdict[1] >= s.verdict[0]).all()  # never a better verdict for more demand


def _evaluate_arrays(task_dicts, options=ALL_TABLES):
    inp, link, st_ = pipe.arrays(task_dicts)
    d = pipe.task_demands(inp, link, st_)
    sexes = [t["subject"]["sex"] for t in task_dicts]
    return d, assess(d, sexes, inp.bodies.mass_kg, inp.bodies.stature_m, options), st_.lifted


SWAP = np.array(
    [ENTRY[e.replace("right", "@").replace("left", "right").replace("@", "left")] for e in ENTRIES]
)
NEGATED = np.array([e in ("torso_lateral", "torso_twist") for e in ENTRIES])


@settings_
@given(task=tasks)
def test_mirror_symmetry(task) -> None:
    d, s, lifted = _evaluate_arrays([task, mirror_task(task)])
    assume(not lifted.any())
    scale = max(1.0, float(np.abs(d.demand_nm).max()))
    want = np.where(NEGATED, -d.demand_nm[0], d.demand_nm[0])[SWAP]
    np.testing.assert_allclose(d.demand_nm[1], want, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(s.percent_capable[1], s.percent_capable[0][SWAP], rtol=0, atol=1e-7)
    np.testing.assert_allclose(s.mean_nm[1], s.mean_nm[0][SWAP], rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(s.angle_deg[1], s.angle_deg[0][SWAP])
    clear = np.abs(d.demand_nm[1]) > 1e-6 + 1e-9 * scale  # away from the zero rule
    np.testing.assert_array_equal(s.direction[1][clear], s.direction[0][SWAP][clear])


@settings_
@given(
    task=tasks,
    key=st.sampled_from(TABLE_KEYS),
    mean=st.floats(0.0, 500.0),
    sd=st.floats(0.1, 200.0),
)
def test_a_request_table_changes_only_its_joint(task, key: str, mean: float, sd: float) -> None:
    base_opts = StrengthOptions()
    with_opts = StrengthOptions.model_validate({"tables": {key: {"mean_nm": mean, "sd_nm": sd}}})
    d, base, lifted = _evaluate_arrays([task], base_opts)
    assume(not lifted.any())
    _, changed, _ = _evaluate_arrays([task], with_opts)
    names = [
        f"{e.split('_')[1] if e.startswith(('right', 'left')) else 'torso'}_{DIRECTIONS[c]}"
        for e, c in zip(ENTRIES, d.direction[0].tolist(), strict=True)
    ]
    hit = np.array([n == key for n in names])
    assert (changed.source[0][hit] == strength.SOURCES.index("request")).all()
    np.testing.assert_array_equal(changed.mean_nm[0][hit], mean)
    np.testing.assert_array_equal(changed.sd_nm[0][hit], sd)
    for f in ("mean_nm", "sd_nm", "percent_capable", "source", "verdict"):
        np.testing.assert_array_equal(getattr(changed, f)[0][~hit], getattr(base, f)[0][~hit])


# -- options --------------------------------------------------------------------------------
def test_invalid_tables_name_the_key() -> None:
    with pytest.raises(ValidationError) as bad_sd:
        StrengthOptions.model_validate(
            {"tables": {"hip_extension": {"mean_nm": 10.0, "sd_nm": -1.0}}}
        )
    (err,) = bad_sd.value.errors()
    assert err["loc"] == ("tables", "hip_extension", "sd_nm")
    with pytest.raises(ValidationError) as unknown:
        StrengthOptions.model_validate(
            {"tables": {"wrist_flexion": {"mean_nm": 10.0, "sd_nm": 1.0}}}
        )
    (err,) = unknown.value.errors()
    assert "wrist_flexion" in err["loc"] and "elbow_flexion" in err["msg"]


@pytest.mark.parametrize(
    "body, where",
    [
        (
            {"tables": {"elbow_flexion": {"mean_nm": -1.0, "sd_nm": 1.0}}},
            ("tables", "elbow_flexion", "mean_nm"),
        ),
        (
            {"tables": {"elbow_flexion": {"mean_nm": 1.0, "sd_nm": 0.0}}},
            ("tables", "elbow_flexion", "sd_nm"),
        ),
        (
            {"tables": {"elbow_flexion": {"mean_nm": float("nan"), "sd_nm": 1.0}}},
            ("tables", "elbow_flexion", "mean_nm"),
        ),
        (
            {"tables": {"elbow_flexion": {"mean_nm": "10", "sd_nm": 1.0}}},
            ("tables", "elbow_flexion", "mean_nm"),
        ),
        ({"tables": {"elbow_flexion": {"mean_nm": 1.0}}}, ("tables", "elbow_flexion", "sd_nm")),
        (
            {"tables": {"elbow_flexion": {"mean_nm": 1.0, "sd_nm": 1.0, "cv": 1}}},
            ("tables", "elbow_flexion", "cv"),
        ),
        ({"age_group": "30-40"}, ("age_group",)),
        ({"limits": {"design_pct": 25.0, "upper_pct": 99.0}}, ("limits",)),
        ({"limits": {"design_pct": 100.0, "upper_pct": 1.0}}, ("limits", "design_pct")),
        ({"limits": {"design_pct": 90.0, "upper_pct": 0.0}}, ("limits", "upper_pct")),
        ({"colour": "red"}, ("colour",)),
    ],
)
def test_invalid_options(body, where) -> None:
    with pytest.raises(ValidationError) as e:
        StrengthOptions.model_validate(body)
    assert where in [err["loc"] for err in e.value.errors()]


def test_options_are_frozen_and_accept_integers() -> None:
    o = StrengthOptions.model_validate({"tables": {"torso_twisting": {"mean_nm": 60, "sd_nm": 15}}})
    assert o.tables["torso_twisting"].mean_nm == 60.0
    with pytest.raises(ValidationError):
        o.age_group = "55-65"  # type: ignore[misc]
    assert StrengthOptions().limits is None and StrengthOptions().age_group == "18-25"


def test_request_limits_change_the_verdicts() -> None:
    d = synthetic(np.full((1, len(ENTRIES)), 100.0), legs_angles(30.0, 20.0, 10.0))
    args = (["male"], np.array([86.36]), np.array([1.7636]))
    default = assess(d, *args)
    assert default.design_pct.tolist() == [99.0] and default.upper_pct.tolist() == [25.0]
    lenient = assess(
        d, *args, StrengthOptions.model_validate({"limits": {"design_pct": 10.0, "upper_pct": 5.0}})
    )
    pct = default.percent_capable[0, :6]
    assert (lenient.verdict[0, :6] == np.where(pct >= 10, 0, np.where(pct >= 5, 1, 2))).all()
    female = assess(d, ["female"], np.array([72.08]), np.array([1.6272]))
    assert female.design_pct.tolist() == [75.0] and female.upper_pct.tolist() == [1.0]


def test_schema_lists_the_constants() -> None:
    schema = StrengthOptions.model_json_schema()
    assert schema["properties"]["tables"]["propertyNames"]["enum"] == list(TABLE_KEYS)
    assert schema["properties"]["age_group"]["enum"] == list(strength.AGE_GROUPS)
    assert schema["additionalProperties"] is False
    assert ENTRIES == strength.STRENGTH_ENTRIES and len(ENTRIES) == 15
    # demands() writes the entries by position: the layout it relies on
    assert ENTRIES[:6] == tuple(
        f"{s}_{j}" for s in ("right", "left") for j in ("hip", "knee", "ankle")
    )
    assert ENTRIES[6:12] == (
        "right_elbow", "left_elbow", "right_shoulder_sagittal", "right_shoulder_frontal",
        "left_shoulder_sagittal", "left_shoulder_frontal",
    )  # fmt: skip
    assert ENTRIES[12:] == ("torso_sagittal", "torso_lateral", "torso_twist")


def test_batch_json_equals_task_json() -> None:
    names = ["WE1", "WE2", "WE3", "WE4", "WE5"]
    e = pipe.evaluate([WORKED_EXAMPLES[n] for n in names], ALL_TABLES)
    assert encode.strengths_json(e.strength) == [
        task_json(e.strength, i) for i in range(len(names))
    ]
    lone = task_json(pipe.evaluate([WORKED_EXAMPLES["WE3"]], ALL_TABLES).strength, 0)
    assert lone == task_json(e.strength, 2)


def test_the_data_file_has_every_curve() -> None:
    data = table("strength")
    assert "Anderson" in data["source"] and "40:3105" in data["source"]
    assert "NIOSH" in data["limits"]["source"]
    legs = {k for k in TABLE_KEYS if k.startswith(("hip_", "knee_", "ankle_"))}
    assert set(data["coefficients"]) == legs
    for by_sex in data["coefficients"].values():
        for sex in ("male", "female"):
            assert set(by_sex[sex]) == set(strength.AGE_GROUPS)
            for c in by_sex[sex].values():
                assert c["c1"] > 0 and c["c2"] > 0 and c["sd_c1"] > 0


def test_json_shape() -> None:
    e = pipe.evaluate([WORKED_EXAMPLES["WE3"]], ALL_TABLES)
    out = task_json(e.strength, 0)
    assert list(out) == list(ENTRIES)
    for row in out.values():
        assert list(row) == ["direction", "angle_deg", "demand_nm", "mean_nm", "sd_nm",
                             "percent_capable", "verdict", "source"]  # fmt: skip
        assert row["source"] in strength.SOURCES and row["verdict"] in strength.VERDICTS
    assert (
        out["right_elbow"]["source"] == "request" and out["right_hip"]["source"] == "anderson_2007"
    )


# -- honest strength: the entries without a population (docs/model.md §15.3) ----------------
UPPER_ENTRIES = [e for e in ENTRIES if not e.endswith(("hip", "knee", "ankle"))]


def _unchecked(answer: dict) -> list[dict]:
    return [w for w in answer["warnings"] if w["code"] == "upper_body_strength_unchecked"]


def _reach(magnitude_n: float) -> dict:
    """WE1 (erect, arms hanging) holding a load forward in both hands."""
    task = copy.deepcopy(WORKED_EXAMPLES["WE1"])
    load = {"magnitude_n": magnitude_n, "vertical_deg": 0, "horizontal_deg": 90}
    task["hand_loads"] = {"right": load, "left": load}
    return task


def test_a_default_answer_says_which_upper_body_entries_were_not_checked(client) -> None:
    r = client.post("/v1/analyses", json=_reach(40.0))
    assert r.status_code == 200, r.text
    answer = r.json()
    heavy = [e for e in UPPER_ENTRIES if abs(answer["strength"][e]["demand_nm"]) >= 1.0]
    assert {"right_elbow", "left_elbow", "torso_sagittal"} <= set(heavy)
    (warning,) = _unchecked(answer)
    assert warning["field"] == "/options/strength/tables"
    named = [e for e in UPPER_ENTRIES if e in warning["message"].replace(",", " ").split()]
    assert named == heavy  # every such entry, and only those
    assert answer["summary"]["strength_verdict"] is not None  # the legs still count


def test_no_warning_under_one_newton_metre(client) -> None:
    answer = client.post("/v1/analyses", json=_reach(0.3)).json()
    demands = [abs(answer["strength"][e]["demand_nm"]) for e in UPPER_ENTRIES]
    assert 0.0 < max(demands) < 1.0
    assert _unchecked(answer) == []


def test_a_table_for_those_entries_removes_the_warning(client) -> None:
    task = _reach(40.0)
    first = client.post("/v1/analyses", json=task).json()
    heavy = [e for e in UPPER_ENTRIES if abs(first["strength"][e]["demand_nm"]) >= 1.0]
    key_of = {}
    for e in heavy:
        joint = e.split("_")[1] if e.startswith(("right_", "left_")) else "torso"
        direction = first["strength"][e]["direction"]
        key_of[e] = f"{joint}_{direction}"
    tables = {key: {"mean_nm": 200.0, "sd_nm": 30.0} for key in key_of.values()}
    task["options"] = {"strength": {"tables": tables}}
    answer = client.post("/v1/analyses", json=task).json()
    assert _unchecked(answer) == []
    assert all(answer["strength"][e]["source"] == "request" for e in heavy)
    # a table for one direction only: the entries it covers are no longer named
    key = key_of["torso_sagittal"]
    task["options"] = {"strength": {"tables": {key: tables[key]}}}
    (warning,) = _unchecked(client.post("/v1/analyses", json=task).json())
    named = [e for e in UPPER_ENTRIES if e in warning["message"].replace(",", " ").split()]
    assert named == [e for e in heavy if key_of[e] != key]


def test_batch_items_carry_it_too(client) -> None:
    r = client.post("/v1/analyses:batch", json={"items": [_reach(40.0), _reach(0.3)]})
    assert r.status_code == 200, r.text
    first, second = (item["result"] for item in r.json()["items"])
    assert len(_unchecked(first)) == 1 and _unchecked(second) == []
