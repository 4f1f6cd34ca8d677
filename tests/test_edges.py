"""The edges of the valid domain give finite results and a passing equilibrium audit."""

from __future__ import annotations

import itertools
import math
from typing import Any

import pytest

from ssp_core import InvalidInput, Task

from . import support as S
from .support import analyses_json as analyze_many

UP = ((90.0, 90.0), (90.0, 90.0))
DOWN = ((-90.0, 90.0), (-90.0, 90.0))
ACROSS = ((0.0, 180.0), (0.0, -180.0))

EDGE_TASKS: list[dict[str, Any]] = []
for flexion, bend, rotation in itertools.product((0, 180), (-60, 60), (-90, 90)):
    EDGE_TASKS.append(S.task("female", 1, flexion, bend, rotation))
for arms, load in itertools.product((UP, DOWN, ACROSS), (None, S.load(4448), S.load(4448, 0, 0))):
    EDGE_TASKS.append(
        S.task("male", 99, 90, right_arm=arms, left_arm=arms, right_load=load, left_load=load)
    )
for legs in ((0, 0), (180, 180), (180, 0), (0, 180)):
    EDGE_TASKS.append(S.task("male", 50, 45, legs=legs, right_load=S.load(4448)))
EDGE_TASKS.append(
    {
        **S.task(
            "male",
            50,
            0,
            60,
            90,
            right_load=S.load(4448, -90, 180),
            left_load=S.load(4448, 0, -180),
        ),
        "options": {"trunk": {"depth_m": 0.1, "width_m": 0.6}, "intensity_cap_n_per_cm2": 10},
    }
)
EDGE_TASKS.append(
    {
        "subject": {"sex": "female", "stature_m": 1.2, "mass_kg": 250},
        "posture": S.task(flexion=180, bend=-60)["posture"],
        "hand_loads": {"right": S.load(4448, 90, 0)},  # lifts the subject: a clear error
        "options": {"trunk": {"depth_m": 0.5, "width_m": 0.15}, "intensity_cap_n_per_cm2": 1000},
    }
)


@pytest.mark.parametrize("task", EDGE_TASKS)
def test_edges_are_finite_and_balanced(task: dict[str, Any]) -> None:
    (r,) = analyze_many([Task.from_dict(task)])
    if isinstance(r, InvalidInput):
        assert r.pointer == "/hand_loads"
        return
    bw = r["subject"]["mass_kg"] * 9.81
    h = r["subject"]["stature_m"]
    assert r["equilibrium"]["max_force_residual_n"] < 1e-9 * bw
    assert r["equilibrium"]["max_moment_residual_nm"] < 1e-9 * bw * h
    for sol in ("min_intensity", "min_compression"):
        assert r["low_back"]["l4l5"][sol]["status"] == "solved"
    for key, value in S.flatten(r).items():
        if isinstance(value, float):
            assert math.isfinite(value), key
        elif isinstance(value, list):
            for v in value:
                for x in v if isinstance(v, list) else [v]:
                    assert x is None or math.isfinite(x), key


def test_max_loads_exceed_capacity_but_still_solve() -> None:
    (r,) = analyze_many([Task.from_dict(EDGE_TASKS[-2])])
    assert not isinstance(r, InvalidInput)
    assert r["low_back"]["l4l5"]["min_intensity"]["exceeds_capacity"] is True
    assert r["low_back"]["l4l5"]["verdict"] == "above_maximum_permissible_limit"


# Found by hypothesis (test_mirror_symmetry): the minimum-compression uniqueness QP of this
# task ran out of its 100 iterations under Clarabel's equilibration, and solved in 12
# without it, which is the second try now (ssp_core/lowback/schultz.py, _solve).
THIN_QP_TASK: dict[str, Any] = {
    "subject": {"sex": "female", "percentile": 2.0},
    "posture": {
        "trunk": {"flexion_deg": 162.0, "lateral_bend_deg": 14.0, "axial_rotation_deg": 1.0},
        "right": {
            "upper_arm": {"vertical_deg": 0.0, "horizontal_deg": 0.0},
            "forearm": {"vertical_deg": 0.0, "horizontal_deg": 18.0},
            "upper_leg_deg": 0.0,
            "lower_leg_deg": 0.0,
        },
        "left": {
            "upper_arm": {"vertical_deg": 0.0, "horizontal_deg": 4.0},
            "forearm": {"vertical_deg": 0.0, "horizontal_deg": 51.0},
            "upper_leg_deg": 0.0,
            "lower_leg_deg": 0.0,
        },
    },
}


def test_a_hard_uniqueness_qp_is_solved_on_the_second_try() -> None:
    for task in (THIN_QP_TASK, S.mirror_task(THIN_QP_TASK)):
        (r,) = analyze_many([Task.from_dict(task)])
        assert not isinstance(r, InvalidInput)
        for sol in ("min_intensity", "min_compression"):
            s = r["low_back"]["l4l5"][sol]
            assert s["status"] == "solved", (sol, s["solver_status"])
            assert s["intensity_n_per_cm2"] <= 100.0 + 1e-9
        mi, mc = (
            r["low_back"]["l4l5"][k]["compression_n"] for k in ("min_intensity", "min_compression")
        )
        assert mi >= mc - 1e-6 * max(abs(mc), 1000.0)
