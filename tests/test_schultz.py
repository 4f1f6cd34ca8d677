"""The L4/L5 programs (docs/model.md §7): compiled data, capacity, uniqueness, solver faults."""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ssp_core.lowback import programs, schultz

from .support import l4l5_json as l4l5_distribution

finite = st.floats(-300, 300, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(rho=st.floats(0.2, 3.0), m=st.tuples(finite, finite, finite), sigma=st.floats(10, 1000))
def test_compiled_program_matches_cvxpy(
    rho: float, m: tuple[float, float, float], sigma: float
) -> None:
    """The affine map derived once reproduces cvxpy's own compilation at any parameters."""
    prog = schultz._programs().min_c
    p = np.array([rho, *(np.array(m) / 1000.0), sigma])
    ours = prog.solve(p)
    for par, value in zip(prog.parameters, (rho, np.array(m) / 1000.0, sigma), strict=True):
        par.value = value
    prog.problem.solve(solver=cp.CLARABEL)
    if prog.problem.status in ("infeasible", "infeasible_inaccurate"):
        assert ours.status == "PrimalInfeasible"
        return
    assert ours.ok
    assert float(schultz._C @ ours.x) == pytest.approx(prog.problem.value, rel=1e-6, abs=1e-8)


def test_symmetric_load_gives_symmetric_forces() -> None:
    out = l4l5_distribution([0, 0, -450], [-49, 0, 0], 0.22, 0.32)
    for sol in out.values():
        f = sol["muscles_n"]
        for name in schultz.MUSCLE_ORDER:
            assert f[f"right_{name}"] == pytest.approx(f[f"left_{name}"], abs=1e-9)
        assert abs(sol["shear_lateral_n"]) < 1e-9


def test_forces_balance_the_moment_exactly() -> None:
    force = np.array([20.0, -35.0, -600.0])
    moment = np.array([-80.0, 25.0, 30.0])
    depth, width = 0.24, 0.33
    mi, mc = schultz.distribute(force, moment, depth, width, 100.0, 800.0)
    for d in (mi, mc):
        assert d.status == "Solved"
        assert d.max_moment_residual_nm < 1e-9 * 800
        # the disc closes the force balance: muscles + disc = minus the load
        pull = schultz.DIRECTION.T @ d.muscles_n
        disc = np.array([-d.shear_lateral_n, -d.shear_anterior_n, d.compression_n])
        np.testing.assert_allclose(pull + disc, -force, atol=1e-9)
    assert mi.compression_n >= mc.compression_n - 1e-6 * 800
    area = schultz.AREA_FRACTION * depth * width * 1e4
    assert (mc.muscles_n / area).max() <= 100.0 * (1 + 1e-9)


def test_exceeding_capacity_is_a_result_not_an_error() -> None:
    out = l4l5_distribution([0, 0, -450], [-900, 0, 0], 0.15, 0.2, intensity_cap_n_per_cm2=10)
    mi, mc = out["min_intensity"], out["min_compression"]
    assert mi["exceeds_capacity"] and mc["exceeds_capacity"]
    assert mi["intensity_n_per_cm2"] > 10
    # past capacity the minimum-compression program runs at sigma* as well
    assert mc["intensity_n_per_cm2"] == pytest.approx(mi["intensity_n_per_cm2"], rel=1e-6)
    assert mc["compression_n"] == pytest.approx(mi["compression_n"], rel=1e-9)


def test_no_load_needs_no_muscle() -> None:
    out = l4l5_distribution([0, 0, -450], [0, 0, 0], 0.22, 0.32)
    for sol in out.values():
        assert sol["intensity_n_per_cm2"] == 0
        assert all(v == 0 for v in sol["muscles_n"].values())
        assert sol["compression_n"] == pytest.approx(450)


def test_a_failing_solver_gives_a_status_not_an_exception(monkeypatch: pytest.MonkeyPatch) -> None:
    """Force Clarabel to stop after one iteration: the answer says so and carries no numbers."""
    real = programs._settings

    def starved():  # type: ignore[no-untyped-def]
        s = real()
        s.max_iter = 1
        return s

    monkeypatch.setattr(programs, "_settings", starved)
    schultz.reset_programs()
    try:
        out = l4l5_distribution([0, 0, -450], [-49, 10, 5], 0.22, 0.32)
    finally:
        monkeypatch.undo()
        schultz.reset_programs()  # rebuild with the real settings next time
    for sol in out.values():
        assert sol["status"] == "solver_failed"
        assert sol["solver_status"] == "MaxIterations"
        assert sol["compression_n"] is None
        assert all(v is None for v in sol["muscles_n"].values())


def test_time_limit_is_set() -> None:
    s = programs._settings()
    assert math.isfinite(s.time_limit) and s.time_limit <= 5
    assert s.max_iter <= 200
