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
    one = np.ones(1)
    mi, mc = schultz.solve_batch(
        force[None], moment[None], depth * one, width * one, 100.0 * one, 800.0 * one,
        np.zeros(1, dtype=bool),
    )  # fmt: skip
    for d in (mi, mc):
        assert d.solver_status == ("Solved",)
        assert d.max_moment_residual_nm[0] < 1e-9 * 800
        # the disc closes the force balance: muscles + disc = minus the load
        pull = schultz.DIRECTION.T @ d.muscles_n[0]
        disc = np.array([-d.shear_lateral_n[0], -d.shear_anterior_n[0], d.compression_n[0]])
        np.testing.assert_allclose(pull + disc, -force, atol=1e-9)
    assert mi.compression_n[0] >= mc.compression_n[0] - 1e-6 * 800
    area = schultz.AREA_FRACTION * depth * width * 1e4
    assert (mc.muscles_n[0] / area).max() <= 100.0 * (1 + 1e-9)


def test_a_batch_answers_each_load_as_alone() -> None:
    """Loads solved together (one skipped, one past capacity) answer as each alone."""
    rng = np.random.default_rng(7)
    n = 6
    force = np.column_stack([rng.uniform(-50, 50, (n, 2)), rng.uniform(-900, -300, n)])
    moment = rng.uniform(-120, 120, (n, 3))
    depth, width = rng.uniform(0.18, 0.26, n), rng.uniform(0.28, 0.36, n)
    cap = np.full(n, 100.0)
    cap[2] = 5.0  # past the muscles' capacity
    bw = rng.uniform(500, 1000, n)
    skip = np.zeros(n, dtype=bool)
    skip[4] = True
    together = schultz.solve_batch(force, moment, depth, width, cap, bw, skip)
    for i in range(n):
        s = slice(i, i + 1)
        alone = schultz.solve_batch(force[s], moment[s], depth[s], width[s], cap[s], bw[s], skip[s])
        for both, one in zip(together, alone, strict=True):
            assert both.solver_status[i] == one.solver_status[0]
            np.testing.assert_allclose(both.muscles_n[i], one.muscles_n[0], rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(both.compression_n[i], one.compression_n[0], rtol=1e-12)
    mi, mc = together
    assert mi.solver_status[4] == "NotSolved" and np.isnan(mi.compression_n[4])
    assert mi.exceeds_capacity[2] and mc.compression_n[2] == mi.compression_n[2]
    assert mi.solved.sum() == n - 1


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


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    free_count=st.lists(st.integers(0, 10), min_size=5, max_size=8),
    repeated=st.booleans(),
)
def test_the_least_norm_steps_one_by_one_and_batched_agree(
    seed: int, free_count: list[int], repeated: bool
) -> None:
    """Both ways of the finish step give the least-norm solution of a consistent system
    on the free intensities (numpy's least squares), with any number free; a repeated
    free column (an exactly singular narrow system) is settled by the batch's SVD."""
    rng = np.random.default_rng(seed)
    k = len(free_count)
    G = rng.normal(size=(k, 3, schultz.N_MUSCLES))
    free = np.zeros((k, schultz.N_MUSCLES), dtype=bool)
    for i, c in enumerate(free_count):
        free[i, rng.permutation(schultz.N_MUSCLES)[:c]] = True
        cols = np.flatnonzero(free[i])
        if repeated and len(cols) == 2:
            G[i, :, cols[1]] = G[i, :, cols[0]]
    E = G * free[:, None, :]
    r = (E @ rng.normal(size=(k, schultz.N_MUSCLES, 1)))[:, :, 0]  # consistent
    batched = schultz._least_norm_batched(E, r, free)
    for i in range(k):
        cols = np.flatnonzero(free[i])
        want = np.zeros(schultz.N_MUSCLES)
        if len(cols):
            want[cols] = np.linalg.lstsq(E[i][:, cols], r[i], rcond=None)[0]
        np.testing.assert_allclose(batched[i], want, atol=1e-9 * (1 + np.abs(want).max()))
        assert (batched[i][~free[i]] == 0).all()
        if len(cols):
            one = schultz._least_norm_one(E[i][:, cols], r[i])
            if one is None:  # inconsistent to 1e-12: only an ill-conditioned draw
                assert np.linalg.cond(E[i][:, cols]) > 1e6
            elif repeated and len(cols) == 2:
                # the normal equations of two equal columns solve it, but not always with
                # the least norm (their rounding may hide the singularity from dgesv): a
                # degenerate case the muscles' distinct moment arms never make
                np.testing.assert_allclose(E[i][:, cols] @ one, r[i], atol=1e-9)
            else:
                np.testing.assert_allclose(one, want[cols], atol=1e-9 * (1 + np.abs(want).max()))


# --- an answer the cleaning step cannot make clean (rare: forced here) ----------------------


def _loads(n: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(11)
    force = np.column_stack([rng.uniform(-50, 50, (n, 2)), rng.uniform(-900, -300, n)])
    moment = rng.uniform(-120, 120, (n, 3))
    one = np.ones(n)
    return force, moment, 0.23 * one, 0.32 * one, 100.0 * one, 800.0 * one, np.zeros(n, bool)


@pytest.mark.parametrize("n", [1, 6])  # cleaned one by one, and over the batch
def test_an_answer_that_cannot_be_cleaned_is_solved_again_tightly(monkeypatch, n) -> None:
    """The tight re-solve, cleaned, gives the same solution to the programs' slack (and
    a clean one: bounds met, the moment balanced to rounding)."""
    loads = _loads(n)
    expected = schultz.solve_batch(*loads)
    calls: list[int] = []
    real_one, real_batched = schultz._finish_one, schultz._finish_batched

    def once_unclean(u, G, m, sigma):  # type: ignore[no-untyped-def]
        calls.append(1)
        return None if len(calls) == 1 else real_one(u, G, m, sigma)

    def first_unclean(u, G, m, sigma):  # type: ignore[no-untyped-def]
        x, ok = real_batched(u, G, m, sigma)
        ok[0] = False
        return x, ok

    monkeypatch.setattr(schultz, "_finish_one", once_unclean)
    monkeypatch.setattr(schultz, "_finish_batched", first_unclean)
    tight: list[np.ndarray] = []
    real_with = schultz._programs().unique.solve_with

    def spied(p, s):  # type: ignore[no-untyped-def]
        tight.append(p.copy())
        return real_with(p, s)

    monkeypatch.setattr(schultz._programs().unique, "solve_with", spied)
    got = schultz.solve_batch(*loads)
    assert len(tight) == 1  # the first run (task 0's minimum intensity), once
    for g, e in zip(got, expected, strict=True):
        assert all(s in schultz.SOLVED for s in g.solver_status)
        np.testing.assert_allclose(g.compression_n, e.compression_n, rtol=1e-6)
        np.testing.assert_allclose(g.muscles_n, e.muscles_n, atol=1e-3)
        assert (g.max_moment_residual_nm < 1e-9 * 800).all()
        assert (g.muscles_n >= 0).all()


def test_an_answer_still_unclean_after_the_tight_solve_is_clipped_to_the_bounds(
    monkeypatch,
) -> None:
    loads = _loads(1)
    expected = schultz.solve_batch(*loads)
    monkeypatch.setattr(schultz, "_finish_one", lambda u, G, m, sigma: None)
    mi, mc = schultz.solve_batch(*loads)
    area = schultz.AREA_FRACTION * 0.23 * 0.32 * 1e4
    for g, e in ((mi, expected[0]), (mc, expected[1])):
        assert g.solved[0]
        u = g.muscles_n[0] / area
        assert u.min() >= 0.0
        np.testing.assert_allclose(g.compression_n, e.compression_n, rtol=1e-5)
    assert (mc.muscles_n[0] / area).max() <= 100.0


def test_a_tight_solve_that_fails_leaves_the_run_unsolved(monkeypatch) -> None:
    loads = _loads(1)
    monkeypatch.setattr(schultz, "_finish_one", lambda u, G, m, sigma: None)
    failed = programs.Solution("NumericalError", [], 0)
    monkeypatch.setattr(schultz._programs().unique, "solve_with", lambda p, s: failed)
    for g in schultz.solve_batch(*loads):
        assert g.solver_status == ("NumericalError",)
        assert not g.solved[0]
        assert math.isnan(g.compression_n[0])
        assert np.isnan(g.muscles_n[0]).all()
