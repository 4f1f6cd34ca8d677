"""The model's constants that the worked examples cannot see, each checked by its effect.

scripts/mutate_constants.py multiplies each constant by 1.0005 and runs the worked
examples; the constants below passed unnoticed there (a warning threshold no example comes
near, a clamp no example reaches, a population value only other percentiles use). Each
test here states the rule of docs/model.md with the constant written out, computes the
expected value from that rule (not from ssp_core), and probes within 0.02 % of the
threshold, so that a 0.05 % change either way fails.
"""

from __future__ import annotations

import math
from statistics import NormalDist
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog

from ssp_core import InvalidInput

from . import support as S
from .support import analysis_json

NEAR = 2e-4  # a probe's distance from a threshold, relative: inside the 5e-4 of a mutation
G = 9.81  # docs/model.md §1


def beside(threshold: float, side: float) -> float:
    """A value 0.02 % beyond (``side`` +1) or short of (-1) ``threshold`` in magnitude."""
    return threshold * (1.0 + side * NEAR)


def codes(task: dict[str, Any]) -> set[tuple[str, str]]:
    return {(w["code"], w["field"]) for w in analysis_json(task)["warnings"]}


# --- §3 warnings: (code, field, threshold, rule, the task with the warned quantity x) ---------
def _elbow(included_deg: float) -> dict[str, Any]:
    # upper arm hanging: elbow -> shoulder is +Z; a forearm at elevation 90 - x deg makes
    # an included angle of x deg with it
    d = S.task()
    d["posture"]["right"]["forearm"] = S.segment(90.0 - included_deg, 90.0)
    return d


def _knee(kappa_deg: float) -> dict[str, Any]:
    # knee flexion = upper_leg_deg - lower_leg_deg; both legs alike, so check one side
    upper = 170.0 if kappa_deg > 0 else 80.0
    return S.task(legs=(upper, upper - kappa_deg))


WARNINGS = [
    # elbow_angle_small: included angle < 30 deg
    ("elbow_angle_small", "/posture/right/forearm", 30.0, "under", _elbow),
    ("knee_flexion_large", "/posture/right/lower_leg_deg", 150.0, "over", _knee),
    ("knee_hyperextended", "/posture/right/lower_leg_deg", -10.0, "under", _knee),
    (
        "lateral_bend_large",
        "/posture/trunk/lateral_bend_deg",
        30.0,
        "over",
        lambda x: S.task(bend=x),
    ),
    (
        "axial_rotation_large",
        "/posture/trunk/axial_rotation_deg",
        60.0,
        "over",
        lambda x: S.task(rotation=x),
    ),
    (
        "trunk_flexion_large",
        "/posture/trunk/flexion_deg",
        120.0,
        "over",
        lambda x: S.task(flexion=x),
    ),
]


@pytest.mark.parametrize(
    ("code", "field", "threshold", "rule", "make"), WARNINGS, ids=[w[0] for w in WARNINGS]
)
@pytest.mark.parametrize("side", [1.0, -1.0], ids=["beyond", "short"])
def test_warning_threshold(code, field, threshold, rule, make, side) -> None:
    """docs/model.md §3: each warning starts exactly at its threshold."""
    x = beside(threshold, side)
    warned = x > threshold if rule == "over" else x < threshold
    assert ((code, field) in codes(make(x))) == warned, (code, x)


# --- §5: the lift-off rule ---------------------------------------------------------------------
WEIGHT_FRACTIONS = 2 * (0.0235 + 0.0287 + 0.127 + 0.0426 + 0.0142) + 0.418 + 0.1105  # §2: 1.0005


@pytest.mark.parametrize("side", [1.0, -1.0], ids=["stays", "lifts"])
def test_lift_off_starts_at_five_percent_of_body_weight(side: float) -> None:
    """docs/model.md §5: R_z < 0.05 BW is rejected, naming hand_loads."""
    bw = 86.36 * G  # male P50 (§2)
    rz = beside(0.05, side) * bw
    lift = (WEIGHT_FRACTIONS * bw - rz) / 2  # straight up, shared by the hands
    task = S.task(right_load=S.load(lift, 90, 0), left_load=S.load(lift, 90, 0))
    if side > 0:
        assert analysis_json(task)["ground"]["reaction_n"][2] == pytest.approx(rz, rel=1e-9)
    else:
        with pytest.raises(InvalidInput) as info:
            analysis_json(task)
        assert info.value.pointer == "/hand_loads"


# --- §6: the abdominal pressure's upper bound --------------------------------------------------
def test_abdominal_pressure_is_capped_at_150_mmhg() -> None:
    """docs/model.md §6: P_A = clamp(0.01333 (43 - 0.36 theta_H) M_hip^1.8, 0, 20 000) Pa."""
    task = S.task(flexion=30, right_load=S.load(400), left_load=S.load(400))
    r = analysis_json(task)
    theta_h = 90.0 - 30.0  # mean(alpha_u) - f
    m_hip = max(0.0, -r["joints"]["hip_center"]["moment_nm"][0])
    unclamped = 0.01333 * (43 - 0.36 * theta_h) * m_hip**1.8
    assert unclamped > 1.2 * 20_000  # the clamp binds, well away from the regression's value
    l5 = r["low_back"]["l5s1"]
    # F_A = P_A 0.0465 m^2, below its limit E / d_A here (else the limit would bind instead)
    arm_a = 0.067 + 0.082 * math.sin(math.radians(theta_h))
    assert l5["extension_moment_nm"] / arm_a > 20_000 * 0.0465
    assert l5["abdominal_pressure_pa"] == pytest.approx(20_000.0, rel=1e-12)
    assert l5["abdominal_force_n"] == pytest.approx(20_000.0 * 0.0465, rel=1e-12)


# --- §8: the limits --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("limits", "expected"),
    [(None, (3400.0, 6400.0)), ("niosh", (3400.0, 6400.0)), ("3dsspp", (3425.0, 6361.0))],
)
def test_limit_pairs(limits: str | None, expected: tuple[float, float]) -> None:
    """docs/model.md §8: NIOSH 1981 by default, or the 3DSSPP program's pair."""
    task = S.task(options=None if limits is None else {"limits": limits})
    assert analysis_json(task)["limits"] == {"action_n": expected[0], "maximum_n": expected[1]}


@pytest.mark.parametrize("side", [1.0, -1.0], ids=["above", "below"])
@pytest.mark.parametrize("which", ["action_n", "maximum_n"])
def test_verdict_starts_at_each_limit(which: str, side: float) -> None:
    """docs/model.md §8: C < AL below; AL <= C <= MPL above the action limit; C > MPL above
    the maximum. Probed with a task's own limits set around its compression."""
    task = S.task(flexion=40, right_load=S.load(150), left_load=S.load(150))
    c = analysis_json(task)["low_back"]["l5s1"]["compression_n"]
    limit = c / beside(1.0, side)  # the compression is 0.02 % above (below) the limit
    if which == "action_n":
        pair = {"action_n": limit, "maximum_n": 2 * c}
    else:
        pair = {"action_n": c / 2, "maximum_n": limit}
    task["options"] = {"limits": pair}
    got = analysis_json(task)["low_back"]["l5s1"]["verdict"]
    if which == "action_n":
        assert got == ("above_action_limit" if side > 0 else "below_action_limit")
    else:
        assert got == ("above_maximum_permissible_limit" if side > 0 else "above_action_limit")


# --- §9: the support polygon and the stability region -----------------------------------------
def _centroid(poly: list[list[float]]) -> tuple[float, float]:
    a = cx = cy = 0.0
    for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1], strict=True):
        w = x0 * y1 - x1 * y0
        a, cx, cy = a + w, cx + (x0 + x1) * w, cy + (y0 + y1) * w
    return cx / (3 * a), cy / (3 * a)


@pytest.mark.parametrize("name", ["WE1", "WE3", "WE5"])
def test_stability_region_is_the_support_polygon_shrunk_by_0_9(name: str) -> None:
    """docs/model.md §9: each vertex v becomes c + 0.9 (v - c), c the area centroid."""
    b = analysis_json(S.WORKED_EXAMPLES[name])["balance"]
    poly = b["support_polygon_m"]
    cx, cy = _centroid(poly)
    expected = [[cx + 0.9 * (x - cx), cy + 0.9 * (y - cy)] for x, y in poly]
    assert len(b["stability_region_m"]) == len(expected)
    for got, want in zip(b["stability_region_m"], expected, strict=True):
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_support_polygon_of_two_feet_standing_square() -> None:
    """docs/model.md §4.5 and §9: each foot 0.028 H behind to 0.124 H in front of its ankle,
    0.055 H wide; the ankles 0.101 H apart (the hips', legs straight down)."""
    H = 1.7636  # male P50
    poly = analysis_json(S.task(flexion=90))["balance"]["support_polygon_m"]
    x = 0.101 * H / 2 + 0.055 * H / 2
    expected = [[-x, -0.028 * H], [x, -0.028 * H], [x, 0.124 * H], [-x, 0.124 * H]]
    got = [c for corner in sorted(map(tuple, poly)) for c in corner]
    want = [c for corner in sorted(map(tuple, expected)) for c in corner]
    assert got == pytest.approx(want, rel=1e-12, abs=1e-12)


# --- §2: the population values that §11's subjects do not use ----------------------------------
POPULATION = {  # docs/model.md §2: (P5, P50, P95) of stature (m) and mass (kg)
    "male": ((1.6364, 1.7636, 1.8834), (62.32, 86.36, 125.02)),
    "female": ((1.5144, 1.6272, 1.7376), (50.84, 72.08, 115.08)),
}


def split_normal(p5: float, p50: float, p95: float, percentile: float) -> float:
    z = NormalDist().inv_cdf(percentile / 100)
    z95 = NormalDist().inv_cdf(0.95)
    return p50 + z * ((p50 - p5) if z < 0 else (p95 - p50)) / z95


# §11 uses male P50, P95 and female P5, P25, P50: the male lower half and the female upper
# half are checked here
@pytest.mark.parametrize(
    ("sex", "percentile"), [("male", 5), ("male", 25), ("female", 95), ("female", 75)]
)
def test_percentile_subjects(sex: str, percentile: float) -> None:
    """docs/model.md §2: stature by the split normal, mass by the same in logarithms."""
    (h5, h50, h95), (m5, m50, m95) = POPULATION[sex]
    stature = split_normal(h5, h50, h95, percentile)
    mass = math.exp(split_normal(math.log(m5), math.log(m50), math.log(m95), percentile))
    subject = analysis_json(S.task(sex, percentile))["subject"]
    assert subject["stature_m"] == pytest.approx(stature, rel=1e-12)
    assert subject["mass_kg"] == pytest.approx(mass, rel=1e-12)


# --- §7: the muscle table, through an independent statement of the two programs ---------------
R2 = math.sqrt(0.5)
MUSCLES = {  # docs/model.md §7: area / (D W), anterior / D, lateral / W, pull (l, a, n) if right
    "erector_spinae": (0.0389, -0.22, 0.14, (0.0, 0.0, -1.0)),
    "rectus_abdominis": (0.0060, 0.54, 0.12, (0.0, 0.0, -1.0)),
    "internal_oblique": (0.0168, 0.19, 0.45, (0.0, -R2, -R2)),
    "external_oblique": (0.0148, 0.19, 0.45, (0.0, R2, -R2)),
    "latissimus_dorsi": (0.0037, -0.28, 0.21, (-R2, 0.0, -R2)),
}

# Tasks whose L4/L5 solutions use every muscle, on one side or both, and asymmetrically
# (the worked examples' symmetric tasks cancel the lateral offsets of the muscles they use).
L4L5_TASKS = {
    "push_right": S.task(right_arm=((0, 90), (0, 90)), right_load=S.load(150, 0, -90)),
    "push_right_bent": S.task(
        "female", 50, 80, -15, -20, right_arm=((0, 90), (0, 90)), right_load=S.load(120, 0, -90)
    ),
    "side_pull": S.task(flexion=70, right_arm=((0, 0), (0, 0)), right_load=S.load(100)),
    "twist_push": S.task(
        rotation=30,
        right_arm=((0, 90), (0, 90)),
        left_arm=((0, 90), (0, 90)),
        right_load=S.load(100, 0, -90),
        left_load=S.load(100, 0, 90),
    ),
    "lean_back_side": S.task(flexion=110, bend=20, right_load=S.load(100)),
    "pull_up_side": S.task(right_arm=((60, 0), (60, 0)), right_load=S.load(200, -60, 0)),
}


def _muscle_rows(depth_m: float, width_m: float) -> tuple[Any, Any, Any]:
    """Per muscle (right five, then left five): area (cm²), moment of a unit force about
    L4/L5 (l, a, n), and the compression of a unit force (N/N)."""
    area, arm, comp = [], [], []
    for sign in (1.0, -1.0):
        for frac, anterior, lateral, (dl, da, dn) in MUSCLES.values():
            p = np.array([sign * lateral * width_m, anterior * depth_m, 0.0])
            d = np.array([sign * dl, da, dn])
            area.append(frac * depth_m * width_m * 1e4)
            arm.append(np.cross(p, d))
            comp.append(-dn)  # C = R_n - sum F_i d_i,n
    return np.array(area), np.array(arm).T, np.array(comp)


def _least_compression(arm: Any, comp: Any, area: Any, m: Any, sigma: float) -> float:
    lp = linprog(comp, A_eq=arm, b_eq=m, bounds=[(0.0, sigma * a) for a in area], method="highs")
    assert lp.status == 0, lp.message
    return float(lp.fun)


@pytest.mark.parametrize("name", L4L5_TASKS)
def test_l4l5_programs_from_the_table(name: str) -> None:
    """docs/model.md §7 with the table written out and solved by another LP solver (HiGHS):
    the least maximum intensity sigma*, and the least compression with sigma <= sigma* +
    1e-6 max(sigma*, 1) and with sigma <= 100 N/cm². The answers' uniqueness step may raise
    C by up to 1e-6 max(|C*|, BW) (§7); nothing else separates the two."""
    r = analysis_json(L4L5_TASKS[name])
    l4 = r["low_back"]["l4l5"]
    area, arm, comp = _muscle_rows(l4["trunk"]["depth_m"], l4["trunk"]["width_m"])
    R = -np.array(l4["load_local"]["force_n"])  # the support the lower body gives (§7)
    M = -np.array(l4["load_local"]["moment_nm"])
    n = len(area)
    # least sigma: variables (F, sigma), F_i - A_i sigma <= 0
    lp = linprog(
        np.r_[np.zeros(n), 1.0],
        A_ub=np.c_[np.eye(n), -area],
        b_ub=np.zeros(n),
        A_eq=np.c_[arm, np.zeros(3)],
        b_eq=M,
        bounds=[(0.0, None)] * (n + 1),
        method="highs",
    )
    assert lp.status == 0, lp.message
    sigma_star = max(float(lp.fun), 0.0)
    assert sigma_star < 100.0  # within capacity: min compression uses the default cap
    sigma_mi = sigma_star + 1e-6 * max(sigma_star, 1.0)
    got_sigma = l4["min_intensity"]["intensity_n_per_cm2"]
    assert sigma_star * (1 - 1e-8) <= got_sigma <= sigma_mi + 1e-8 * sigma_star, got_sigma

    bw = r["subject"]["mass_kg"] * G
    for key, sigma in (
        ("min_intensity", sigma_mi),
        ("min_compression", 100.0),
    ):
        c_star = R[2] + _least_compression(arm, comp, area, M, sigma)
        scale = max(abs(c_star), bw)
        got = l4[key]["compression_n"]
        assert c_star - 1e-7 * scale <= got <= c_star + 1.1e-6 * scale, (key, got, c_star)
