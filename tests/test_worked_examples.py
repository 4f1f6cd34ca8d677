"""docs/model.md §11: the worked examples, within 1 % (1e-6 absolute where the value is 0)."""

from __future__ import annotations

import pytest

from ssp_core import Task
from ssp_core.anthropometry import from_percentile

from .support import WORKED_EXAMPLES
from .support import analysis_json as analyze

# quantity -> how to read it from an analysis
READ = {
    "l5s1_moment": lambda r: r["joints"]["l5s1"]["moment_nm"],
    "l5s1_compression": lambda r: r["low_back"]["l5s1"]["compression_n"],
    "l5s1_shear_anterior": lambda r: r["low_back"]["l5s1"]["shear_anterior_n"],
    "erector": lambda r: r["low_back"]["l5s1"]["erector_force_n"],
    "rectus": lambda r: r["low_back"]["l5s1"]["rectus_force_n"],
    "abdominal_force": lambda r: r["low_back"]["l5s1"]["abdominal_force_n"],
    "l4l5_mi_compression": lambda r: r["low_back"]["l4l5"]["min_intensity"]["compression_n"],
    "l4l5_mi_shear_anterior": lambda r: r["low_back"]["l4l5"]["min_intensity"]["shear_anterior_n"],
    "sigma_star": lambda r: r["low_back"]["l4l5"]["min_intensity"]["intensity_n_per_cm2"],
    "l4l5_mc_compression": lambda r: r["low_back"]["l4l5"]["min_compression"]["compression_n"],
    "cop": lambda r: r["balance"]["center_of_pressure_m"],
    "right_share": lambda r: r["balance"]["load_share"]["right"],
    "friction": lambda r: r["balance"]["friction_required"],
    "free_moment": lambda r: r["ground"]["free_moment_nm"],
    "margin": lambda r: r["balance"]["margin_m"],
    "balance": lambda r: r["balance"]["status"],
}

# The table of docs/model.md §11, column by column.
EXPECTED = {
    "WE1": {
        "l5s1_moment": (0, 0, 0),
        "l5s1_compression": 339.0,
        "l5s1_shear_anterior": 284.5,
        "erector": 0,
        "rectus": 0,
        "abdominal_force": 0,
        "l4l5_mi_compression": 442.6,
        "l4l5_mi_shear_anterior": 0,
        "sigma_star": 0,
        "l4l5_mc_compression": 442.6,
        "cop": (0, 0.002403),
        "right_share": 0.5,
        "friction": 0,
        "free_moment": 0,
        "margin": 0.05178,
        "balance": "acceptable",
    },
    "WE2": {
        "l5s1_moment": (-196.0, 0, 0),
        "l5s1_compression": 3392,
        "l5s1_shear_anterior": 499.4,
        "erector": 3338,
        "rectus": 0,
        "abdominal_force": 211.0,
        "l4l5_mi_compression": 3645,
        "l4l5_mi_shear_anterior": 520.5,
        "sigma_star": 52.89,
        "l4l5_mc_compression": 3593,
        "cop": (0, 0.2407),
        "right_share": 0.5,
        "friction": 0,
        "free_moment": 0,
        "margin": -0.03889,
        "balance": "unacceptable",
    },
    "WE3": {
        "l5s1_moment": (-167.9, 65.59, 0),
        "l5s1_compression": 3248,
        "l5s1_shear_anterior": 444.0,
        "erector": 2921,
        "rectus": 0,
        "abdominal_force": 201.8,
        "l4l5_mi_compression": 3711,
        "l4l5_mi_shear_anterior": 172.6,
        "sigma_star": 25.95,
        "l4l5_mc_compression": 2601,
        "cop": (0.05136, 0.1381),
        "right_share": 0.770,
        "friction": 0,
        "free_moment": 0,
        "margin": 0.09544,
        "balance": "acceptable",
    },
    "WE4": {
        "l5s1_moment": (65.33, 0, 0),
        "l5s1_compression": 981.4,
        "l5s1_shear_anterior": 14.26,
        "erector": 0,
        "rectus": 653.3,
        "abdominal_force": 0,
        "l4l5_mi_compression": 1363,
        "l4l5_mi_shear_anterior": -255.0,
        "sigma_star": 32.91,
        "l4l5_mc_compression": 799.6,
        "cop": (0, -0.4888),
        "right_share": 0.5,
        "friction": 0.4008,
        "free_moment": 0,
        "margin": -0.4464,
        "balance": "unacceptable",
    },
    "WE5": {
        "l5s1_moment": (-46.03, 13.57, 89.41),
        "l5s1_compression": 1109,
        "l5s1_shear_anterior": 361.1,
        "erector": 871.2,
        "rectus": 0,
        "abdominal_force": 36.83,
        "l4l5_mi_compression": 2209,
        "l4l5_mi_shear_anterior": 66.18,
        "sigma_star": 27.75,
        "l4l5_mc_compression": 2034,
        "cop": (0.01601, 0.1801),
        "right_share": 1,
        "friction": 0.1180,
        "free_moment": -87.81,
        "margin": -0.02455,
        "balance": "unacceptable",
    },
}

CASES = [(we, q) for we, row in EXPECTED.items() for q in row]


def close(actual: float, expected: float) -> bool:
    if expected == 0:
        return abs(actual) <= 1e-6
    # the table's values carry 4 significant figures: 1 % covers their rounding
    return abs(actual - expected) <= 0.01 * abs(expected)


@pytest.fixture(scope="module")
def results() -> dict[str, dict]:
    return {name: analyze(Task.from_dict(t)) for name, t in WORKED_EXAMPLES.items()}


@pytest.mark.parametrize(("we", "quantity"), CASES, ids=[f"{w}-{q}" for w, q in CASES])
def test_worked_example(results: dict[str, dict], we: str, quantity: str) -> None:
    actual = READ[quantity](results[we])
    expected = EXPECTED[we][quantity]
    if isinstance(expected, str):
        assert actual == expected
    elif isinstance(expected, tuple):
        assert len(actual) == len(expected)
        for a, e in zip(actual, expected, strict=True):
            assert close(a, e), (actual, expected)
    else:
        assert close(actual, expected), (actual, expected)


def test_we2_disc_tilt_is_62_degrees(results: dict[str, dict]) -> None:
    assert results["WE2"]["low_back"]["l5s1"]["disc_tilt_deg"] == pytest.approx(62.0, abs=1e-9)


def test_we6_percentile_subject() -> None:
    stature, mass = from_percentile("female", 25.0)
    assert float(stature) == pytest.approx(1.5809, rel=1e-4)
    assert float(mass) == pytest.approx(62.466, rel=1e-4)


def test_we6_compressions(results: dict[str, dict]) -> None:
    r = results["WE6"]
    assert close(r["low_back"]["l5s1"]["compression_n"], 1332)
    assert close(r["low_back"]["l4l5"]["min_intensity"]["compression_n"], 1352)


def test_we4_takes_the_rectus_branch(results: dict[str, dict]) -> None:
    l5 = results["WE4"]["low_back"]["l5s1"]
    assert l5["extension_moment_nm"] < 0
    assert l5["erector_force_n"] == 0 and l5["abdominal_pressure_pa"] == 0


def test_verdicts_of_the_examples(results: dict[str, dict]) -> None:
    # WE2's L5/S1 (3392 N) is just under the 3400 N action limit; its L4/L5 (3645 N) is over.
    assert results["WE2"]["low_back"]["l5s1"]["verdict"] == "below_action_limit"
    assert results["WE2"]["low_back"]["l4l5"]["verdict"] == "above_action_limit"
    assert results["WE1"]["low_back"]["l4l5"]["verdict"] == "below_action_limit"
