"""Convex programs stated once in cvxpy, re-solved many times with Clarabel.

cvxpy states each program readably with parameters (so it is DPP); we let it compile
the program to Clarabel's data once, derive the affine map parameters -> (A, b) by
probing the compiled data (the map is exactly affine for a DPP program), and then
drive a single Clarabel solver with ``update()`` on the hot path. A re-solve costs
one small matrix-vector product plus the bare Clarabel solve.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import clarabel
import cvxpy as cp
import numpy as np
import scipy.sparse as sp

# Clarabel statuses we accept as a solution (AlmostSolved meets the reduced tolerances).
ACCEPTED = ("Solved", "AlmostSolved")

# Iteration and time caps keep a pathological solve from hanging a request; the default
# programs converge in 8-15 iterations.
MAX_ITERATIONS = 100
TIME_LIMIT_S = 1.0


class Solution(NamedTuple):
    """A solver's answer: ``status`` is Clarabel's status name, ``x`` the primal point
    (the Python floats Clarabel gives: callers that need an array make one)."""

    status: str
    x: list[float]
    iterations: int

    @property
    def ok(self) -> bool:
        return self.status in ACCEPTED


def _solution(sol: object) -> Solution:
    return Solution(
        str(sol.status),  # type: ignore[attr-defined]
        sol.x,  # type: ignore[attr-defined]
        int(sol.iterations),  # type: ignore[attr-defined]
    )


def _settings() -> clarabel.DefaultSettings:
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.presolve_enable = False  # presolve may drop rows, which forbids update()
    s.chordal_decomposition_enable = False
    s.input_sparse_dropzeros = False  # keep the sparsity pattern fixed for update()
    s.max_iter = MAX_ITERATIONS
    s.time_limit = TIME_LIMIT_S
    return s


def unscaled_settings() -> clarabel.DefaultSettings:
    """The default settings without Ruiz equilibration, for a second try after a failure.

    Equilibration rescales the rows and columns of the problem data, and on a thin
    feasible set it can leave the interior-point method short of convergence: the
    uniqueness QP of one task (tests/test_edges.py, found by hypothesis) used up its 100
    iterations with it and solved in 12 without. These programs are scaled by
    construction (intensities in N/cm², moments per D W² 10⁴), so the unscaled solve is
    a sound second try.
    """
    s = _settings()
    s.equilibrate_enable = False
    return s


def tight_settings() -> clarabel.DefaultSettings:
    """Settings for a re-solve to (near) machine precision, for the rare hard case."""
    s = _settings()
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = 1e-13
    s.tol_ktratio = 1e-10
    s.max_iter = 200
    return s


class CompiledProgram:
    """A parametrised cvxpy problem with one vector variable, solved by Clarabel directly.

    ``parameters`` fixes the order of the parameter vector ``p`` given to :meth:`solve`;
    each parameter must be a scalar or a vector. Only ``A`` and ``b`` may depend on the
    parameters (the objective must not), which :meth:`__init__` checks.
    """

    def __init__(
        self,
        problem: cp.Problem,
        variable: cp.Variable,
        parameters: Sequence[cp.Parameter],
        probe: Sequence[float],
    ) -> None:
        if not problem.is_dpp():
            raise ValueError("program must be DPP")
        if len(problem.variables()) != 1:
            raise ValueError("program must have exactly one (vector) variable")
        self.problem, self.variable, self.parameters = problem, variable, tuple(parameters)
        self.n_vars = int(variable.size)
        sizes = [int(p.size) for p in parameters]
        self.n_params = sum(sizes)
        p0 = np.asarray(probe, dtype=float)
        if p0.shape != (self.n_params,):
            raise ValueError("probe point has the wrong size")

        def compile_at(
            p: np.ndarray,
        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Any]:
            offset = 0
            for par, k in zip(parameters, sizes, strict=True):
                par.value = p[offset] if par.ndim == 0 else p[offset : offset + k]
                offset += k
            data, _, _ = problem.get_problem_data(cp.CLARABEL)
            P = data["P"].toarray() if data.get("P") is not None else np.zeros((self.n_vars,) * 2)
            return (
                data["A"].toarray(),
                np.asarray(data["b"], float),
                P,
                np.asarray(data["c"], float),
                data["dims"],
            )

        A0, b0, P0, q0, dims = compile_at(p0)
        dA, db = [], []
        for k in range(self.n_params):
            pk = p0.copy()
            pk[k] += 1.0
            Ak, bk, Pk, qk, _ = compile_at(pk)
            if not (np.allclose(Pk, P0, atol=0, rtol=0) and np.array_equal(qk, q0)):
                raise ValueError("the objective must not depend on the parameters")
            dA.append(Ak - A0)
            db.append(bk - b0)
        self._dims = dims
        mask = (A0 != 0) | np.any([d != 0 for d in dA], axis=0)
        # CSC order: column-major over the mask.
        cols, rows = np.nonzero(mask.T)
        self._rows, self._cols = rows, cols
        coef_A = np.stack([d[rows, cols] for d in dA], axis=1)  # (nnz, n_params)
        self._A_coef = coef_A
        self._A_base = A0[rows, cols] - coef_A @ p0
        self._A_params = np.flatnonzero(np.any(coef_A != 0, axis=0))
        coef_b = np.stack(db, axis=1)  # (m, n_params)
        self._b_coef = coef_b
        self._b_base = b0 - coef_b @ p0
        self.q = q0
        self.P = sp.triu(sp.csc_matrix(P0), format="csc")
        self._shape = A0.shape
        cones: list[object] = []
        if dims.zero:
            cones.append(clarabel.ZeroConeT(dims.zero))
        if dims.nonneg:
            cones.append(clarabel.NonnegativeConeT(dims.nonneg))
        if dims.soc or dims.exp or dims.psd or dims.p3d:
            raise ValueError("only zero and nonnegative cones are supported")
        self._cones = cones
        self._solver = clarabel.DefaultSolver(
            self.P, self.q, self._matrix(self._A_values(p0)), self.rhs(p0), cones, _settings()
        )
        self._A_index = self._A_params.tolist()
        self._last_A = [p0[k].item() for k in self._A_index]
        #: when a list, every solve appends its parameter vector (benchmarks replay them)
        self.trace: list[np.ndarray] | None = None

    # -- the affine map ----------------------------------------------------------------
    def _A_values(self, p: np.ndarray) -> np.ndarray:
        return self._A_base + self._A_coef @ p

    def _matrix(self, values: np.ndarray) -> sp.csc_matrix:
        return sp.csc_matrix((values, (self._rows, self._cols)), shape=self._shape)

    def rhs(self, p: np.ndarray) -> np.ndarray:
        """Clarabel's ``b`` for the parameter vector ``p``."""
        b = self._b_coef @ p
        b += self._b_base
        return b

    # -- solving -----------------------------------------------------------------------------
    def solve(self, p: np.ndarray) -> Solution:
        """Solve at parameter vector ``p`` (order of the constructor's ``parameters``)."""
        b = self.rhs(p)
        # A changes only with the parameters it depends on (here the trunk's D / W), so it
        # is sent to the solver only when those change.
        values = p.tolist()
        key = [values[k] for k in self._A_index]
        if key != self._last_A:
            self._solver.update(A=self._A_values(p), b=b)
            self._last_A = key
        else:
            self._solver.update(b=b)
        if self.trace is not None:
            self.trace.append(p.copy())
        return _solution(self._solver.solve())

    def bare_solver(self, p: np.ndarray) -> tuple[clarabel.DefaultSolver, np.ndarray]:
        """A separate Clarabel solver with this program's matrices at ``p``, and its ``b``.

        For measuring the solver floor: ``solver.update(b=b); solver.solve()`` is the bare
        cost of one of this program's solves.
        """
        solver = clarabel.DefaultSolver(
            self.P, self.q, self._matrix(self._A_values(p)), self.rhs(p), self._cones, _settings()
        )
        return solver, self.rhs(p)

    def solve_with(self, p: np.ndarray, settings: clarabel.DefaultSettings) -> Solution:
        """Solve once with other ``settings`` (a fresh solver; for tests and diagnostics)."""
        solver = clarabel.DefaultSolver(
            self.P, self.q, self._matrix(self._A_values(p)), self.rhs(p), self._cones, settings
        )
        return _solution(solver.solve())
