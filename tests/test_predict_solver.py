"""The runs of docs/model.md §18.7 (ssp_core.predict.solve): the first start in scaled
variables, the least-shortfall run first when the baseline is short of balance or ground
reaction, and the first start left out when even that run cannot keep them."""

from __future__ import annotations

import copy
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ssp_core import predict as P

from .worked_examples import PREDICTIONS


@pytest.fixture(autouse=True)
def _one_thread() -> Iterator[None]:
    with P._threads().limit(limits=1):
        yield


def _problem(request: dict[str, Any]) -> P.Problem:
    req = P.PredictRequest.from_dict(request)
    body = P.body_of(req)
    setting = P._setting(req, body)
    q0 = np.radians(P._boundary(req, body, setting, "start").q_deg)
    q1 = np.radians(P._boundary(req, body, setting, "end").q_deg)
    return P.Problem(body, q0, q1, setting)


class _Spy:
    """Records the runs solve makes, in order: "i" (step 7b (i)), "check" (the shortfalls
    alone from (i)'s result), "first" (P(0) from c = 0, scaled) and "p(σ)" (step 7b (ii))."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.calls: list[str] = []
        least, run_p = P._least_shortfall, P._run_p

        def spy_least(prob: P.Problem, *args: Any, **kw: Any) -> Any:
            self.calls.append("check" if kw.get("effort", 1e-3) == 0.0 else "i")
            return least(prob, *args, **kw)

        def spy_run_p(prob: P.Problem, c0: np.ndarray, Pm: Any, sb: float, sg: float) -> Any:
            assert Pm is not None  # every P run is in scaled variables
            self.calls.append("first" if not c0.any() and sb == sg == 0.0 else "p(σ)")
            return run_p(prob, c0, Pm, sb, sg)

        monkeypatch.setattr(P, "_least_shortfall", spy_least)
        monkeypatch.setattr(P, "_run_p", spy_run_p)


def _score(c: P.Candidate) -> float:
    return c.objective + c.smoothness + 1e6 * (c.shortfall_b + c.shortfall_g)


def test_baseline_in_balance_runs_the_first_start_alone(monkeypatch: pytest.MonkeyPatch) -> None:
    req = copy.deepcopy(PREDICTIONS["WE9"]["request"])
    req["prediction"] = {"balance": "none"}
    prob = _problem(req)
    spy = _Spy(monkeypatch)
    sol = P.solve(prob)
    assert spy.calls == ["first"]  # no least-shortfall run: nothing to fall short of
    assert (sol.name, sol.starts, sol.status) == ("first_start", 1, "converged")


def test_least_shortfall_first_then_the_first_start_as_before(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    prob = _problem(PREDICTIONS["WE9"]["request"])  # the baseline is out of balance
    base = P._candidate(prob, np.zeros(prob.n_var), False)
    assert base.shortfall_b > 1e-4
    # the first start on its own: from c = 0 in the scaled variables
    zero = np.zeros(prob.n_var)
    scale = P._scaling(prob, zero, prob.st.smoothness_weight)
    c1, ok1, it1 = P._run_p(prob, zero, scale, 0.0, 0.0)
    assert ok1
    spy = _Spy(monkeypatch)
    sol = P.solve(prob)
    assert spy.calls == ["i", "first"]  # (i) ends within 1e-4: no check, the first start
    assert (sol.name, sol.starts, sol.status) == ("first_start", 1, "converged")
    np.testing.assert_array_equal(sol.chosen.c.ravel(), c1)  # the same run, the same bits
    assert sol.iterations > it1  # the least-shortfall run's iterations are counted


def test_first_start_left_out_when_balance_cannot_be_kept(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    prob = _problem(PREDICTIONS["WE11"]["request"])
    spy = _Spy(monkeypatch)
    sol = P.solve(prob)
    assert spy.calls == ["i", "check", "p(σ)"]
    assert (sol.name, sol.starts) == ("second_start", 1)
    assert sol.chosen.shortfall_b > 1e-4
    # the first start, had it run (scaled, or in c as first written), would not have been
    # the answer (step 7c)
    monkeypatch.undo()
    zero = np.zeros(prob.n_var)
    for scale in (P._scaling(prob, zero, prob.st.smoothness_weight), None):
        c1, ok1, _ = P._run_p(prob, zero, scale, 0.0, 0.0)
        first = P._candidate(prob, c1, ok1)
        assert not (P._ok(first) and first.shortfall_b + first.shortfall_g <= 1e-6)
        assert first.violation > 1e-6 or _score(first) >= _score(sol.chosen)


def _short_stage_one(
    monkeypatch: pytest.MonkeyPatch, success: bool
) -> tuple[P.Problem, P.Candidate]:
    """WE9 with (i) replaced by the baseline itself (short by 71 mm), as if (i) had ended
    there (converged or not)."""
    prob = _problem(PREDICTIONS["WE9"]["request"])
    base = P._candidate(prob, np.zeros(prob.n_var), success)
    assert base.shortfall_b > 0.05
    monkeypatch.setattr(P, "_stage_one", lambda prob, b: (base, 7))
    return prob, base


def test_first_start_runs_when_the_check_finds_the_shortfalls_removable(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    prob, _ = _short_stage_one(monkeypatch, success=True)
    spy = _Spy(monkeypatch)
    sol = P.solve(prob)
    # the check from the baseline brings its 71 mm within 1e-6 in a few iterations:
    # WE9 can keep balance, so the first start runs and is the answer
    assert spy.calls == ["check", "first"]
    assert (sol.name, sol.starts, sol.status) == ("first_start", 1, "converged")
    assert sol.chosen.shortfall_b <= 1e-6


def test_first_start_runs_when_the_least_shortfall_run_did_not_converge(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    prob, _ = _short_stage_one(monkeypatch, success=False)
    spy = _Spy(monkeypatch)
    sol = P.solve(prob)
    assert spy.calls == ["first"]  # an unconverged (i) proves nothing: no check
    assert sol.name == "first_start"


def test_scaled_first_start_reaches_the_same_optimum_as_in_c() -> None:
    """The scaling changes SLSQP's path, not the problem: on WE9 both reach one optimum."""
    prob = _problem(PREDICTIONS["WE9"]["request"])
    zero = np.zeros(prob.n_var)
    got = []
    for scale in (P._scaling(prob, zero, prob.st.smoothness_weight), None):
        c1, ok1, _ = P._run_p(prob, zero, scale, 0.0, 0.0)
        cand = P._candidate(prob, c1, ok1)
        assert P._ok(cand) and cand.shortfall_b + cand.shortfall_g <= 1e-6
        got.append(cand.objective + cand.smoothness)
    assert got[0] == pytest.approx(got[1], rel=1e-6)


@given(
    st.lists(
        st.tuples(
            st.floats(45, 120),
            st.floats(40, 180),
            st.floats(0, 120),
            st.floats(-180, 180),
            st.floats(-180, 180),
        ),
        min_size=1,
        max_size=12,
    ),
    st.sampled_from(["WE9", "WE10"]),
)
@settings(max_examples=25, deadline=None)
def test_body_at_rest_is_the_motion_with_zero_rates_bit_for_bit(
    rows: list[tuple[float, ...]], name: str
) -> None:
    body = P.body_of(P.PredictRequest.from_dict(PREDICTIONS[name]["request"]))
    q = np.radians(np.array(rows))
    zero = np.zeros_like(q)
    moving, rest = P.pointwise(body, q, zero, zero), P.pointwise(body, q, None, None)
    for f in P._POINT_FIELDS:
        a, b = getattr(moving, f), getattr(rest, f)
        assert a.shape == b.shape, f
        np.testing.assert_array_equal(a, b, err_msg=f)


@given(
    st.tuples(
        st.floats(50, 115),
        st.floats(45, 175),
        st.floats(1, 115),
        st.floats(-170, 170),
        st.floats(-170, 170),
    ),
    st.sampled_from(["WE9", "WE10"]),
)
@settings(max_examples=20, deadline=None)
def test_grip_target_derivatives_are_the_central_differences(
    x: tuple[float, ...], name: str
) -> None:
    """Step 8's polish takes exact derivatives; they match central differences (1e-6 rad)
    of the values it minimises and constrains."""
    req = P.PredictRequest.from_dict(PREDICTIONS[name]["request"])
    body = P.body_of(req)
    setting = P._setting(req, body)
    tgt = np.array([0.4, 0.3])
    x0 = np.array(x)
    exact = P._grip_derivatives(body, setting, tgt, x0)
    h = np.degrees(1e-6)
    for k, d_exact in enumerate(exact):
        cols = []
        for i in range(5):
            e = np.zeros(5)
            e[i] = h
            up = P._grip_values(body, setting, tgt, x0 + e)[k]
            down = P._grip_values(body, setting, tgt, x0 - e)[k]
            cols.append((up - down) / (2 * h))
        fd = np.stack(cols, axis=-1)
        scale = max(1e-9, float(np.abs(fd).max()))
        np.testing.assert_allclose(d_exact, fd, rtol=0, atol=1e-6 * scale)
