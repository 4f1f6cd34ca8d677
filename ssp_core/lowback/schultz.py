"""docs/model.md §7: the Schultz-Andersson five-muscle-pair model at L4/L5.

Ten muscle equivalents (five per side) and the disc (compression C, shears S_l, S_a)
balance the L4/L5 load. The muscles' share is indeterminate; it is resolved by
linear programs (Schultz & Andersson 1981; Bean, Chaffin & Schultz 1988):

- minimum compression: minimise C with every muscle intensity F_i / A_i <= sigma_max;
- minimum intensity (double LP): minimise sigma = max F_i / A_i, giving sigma*, then
  minimise C with sigma <= sigma* (+ a tiny slack).

Each LP's optimum may be a face rather than a point, so each answer is made unique by
a small quadratic program: among the optimal points, the least sum of squared
intensities. The interior-point method keeps a left-right symmetric task symmetric to
rounding (5e-13 N seen); a last step sets the answer exactly on the bounds it meets
and makes the moment balance hold to rounding, not just to the solver's tolerance.

Inside, the unknowns are the intensities u_i = F_i / A_i (N/cm²) and the moment balance
is divided by D W² 10⁴, so the constraint matrix depends on the trunk only through the
ratio D/W and the programs can be compiled once.
"""

from __future__ import annotations

import threading
from typing import NamedTuple

import cvxpy as cp
import numpy as np
from scipy.linalg.lapack import dgesv

from ..data import constants as K
from ..data import table
from ..posture import SIDES
from .programs import ACCEPTED, CompiledProgram, Solution, tight_settings, unscaled_settings

_M = table("muscles")
MUSCLE_ORDER: tuple[str, ...] = tuple(_M["order"])
MUSCLE_NAMES: tuple[str, ...] = tuple(f"{side}_{name}" for side in SIDES for name in MUSCLE_ORDER)
N_MUSCLES = len(MUSCLE_NAMES)


def _geometry() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per muscle (right five, then left five): area fraction, pull direction d (l, a, n),
    centroid offsets (lateral/W, anterior/D)."""
    frac, d, lat, ant = [], [], [], []
    for sign in (1.0, -1.0):
        for name in MUSCLE_ORDER:
            m = _M["muscles"][name]
            dl, da, dn = m["direction_lan"]
            frac.append(m["area_per_depth_width"])
            d.append((sign * dl, da, dn))
            lat.append(sign * m["lateral_per_width"])
            ant.append(m["anterior_per_depth"])
    return np.array(frac), np.array(d), np.array(lat), np.array(ant)


AREA_FRACTION, DIRECTION, LATERAL, ANTERIOR = _geometry()

# Moment of a unit intensity about L4/L5, per (D W² 10⁴): (p / W) x d * fraction, split into
# the part independent of rho = D / W (G0) and the part proportional to it (G1).
# p / W = (lateral, anterior * rho, 0).
_G0 = (
    AREA_FRACTION
    * np.stack([np.zeros(N_MUSCLES), -LATERAL * DIRECTION[:, 2], LATERAL * DIRECTION[:, 1]])
).copy()
_G1 = (
    AREA_FRACTION
    * np.stack([ANTERIOR * DIRECTION[:, 2], np.zeros(N_MUSCLES), -ANTERIOR * DIRECTION[:, 0]])
).copy()
# Moment about L4/L5 of a unit muscle force, per metre of W (lateral offsets) and of D
# (anterior offsets): p x d with p = (lateral W, anterior D, 0).
_ARM_W = _G0 / AREA_FRACTION
_ARM_D = _G1 / AREA_FRACTION
# Compression per unit intensity, per (D W 10⁴): C = R_n + D W 10⁴ * c @ u.
_C = AREA_FRACTION * -DIRECTION[:, 2]
_C_LIST = _C.tolist()
# Muscle forces F (N) -> their resultant (l, a, n), and their moment about L4/L5 split as
# (per metre of W, per metre of D): one product gives the report's three sums.
_REPORT = np.vstack([DIRECTION.T, _ARM_W, _ARM_D])


def reference_trunk(stature_m: np.ndarray, mass_kg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Default trunk depth and width (m): the reference trunk scaled by √((m/70)/(H/1.75))."""
    ref = _M["reference_trunk"]
    k = np.sqrt((mass_kg / ref["mass_kg"]) / (stature_m / ref["stature_m"]))
    return ref["depth_m"] * k, ref["width_m"] * k


class _Programs:
    """The three programs, compiled once per thread (a Clarabel solver is not re-entrant)."""

    def __init__(self) -> None:
        u = cp.Variable(N_MUSCLES, name="u")
        z = cp.Variable(N_MUSCLES + 1, name="u_sigma")
        rho = cp.Parameter(name="rho")
        m = cp.Parameter(3, name="moment")
        sigma = cp.Parameter(name="sigma")
        kappa = cp.Parameter(name="kappa")
        probe_m = [0.3, -0.2, 0.1]

        def balance(x: cp.Expression) -> cp.Constraint:
            return _G0 @ x + rho * (_G1 @ x) == m

        # 1. least maximum intensity
        zu, zs = z[:N_MUSCLES], z[N_MUSCLES]
        self.min_sigma = CompiledProgram(
            cp.Problem(cp.Minimize(zs), [balance(zu), zu >= 0, zu <= zs]),
            z,
            [rho, m],
            [0.7, *probe_m],
        )
        # 2. least compression under an intensity cap
        self.min_c = CompiledProgram(
            cp.Problem(cp.Minimize(_C @ u), [balance(u), u >= 0, u <= sigma]),
            u,
            [rho, m, sigma],
            [0.7, *probe_m, 50.0],
        )
        # 3. among points with compression <= kappa, least sum of squared intensities
        self.unique = CompiledProgram(
            cp.Problem(
                cp.Minimize(cp.sum_squares(u)),
                [balance(u), u >= 0, u <= sigma, _C @ u <= kappa],
            ),
            u,
            [rho, m, sigma, kappa],
            [0.7, *probe_m, 50.0, 3.0],
        )


# One set of programs per process. A Clarabel solver keeps state between update() and
# solve(), so callers take the lock for a whole distribution; the work is CPU-bound and
# holds the GIL anyway, so threads lose nothing by queueing.
_lock = threading.RLock()
_shared: _Programs | None = None


def _solve(program: CompiledProgram, p: np.ndarray) -> Solution:
    """``program`` at ``p``; if that fails, once more without equilibration.

    (Settings for a second try, here and below, are made when needed, from the current
    defaults: it is rare, and a solver configured to fail, as the reliability tests do,
    fails again.)
    """
    solution = program.solve(p)
    return solution if solution.ok else program.solve_with(p, unscaled_settings())


def _programs() -> _Programs:
    global _shared
    with _lock:
        if _shared is None:
            _shared = _Programs()
        return _shared


def reset_programs() -> None:
    """Drop the compiled programs (they are rebuilt, with the current settings, on use)."""
    global _shared
    with _lock:
        _shared = None


def _balance_rows(rho: float) -> np.ndarray:
    """The moment balance G(rho) u = m, per (D W² 10⁴) (3 x 10)."""
    return _G0 + rho * _G1


def _finish(u: list[float], G: np.ndarray, m: np.ndarray, sigma: float) -> np.ndarray | None:
    """The interior-point answer ``u`` made clean: bounds met exactly, balance to rounding.

    An interior-point method stops near, not at, the bounds it meets, and meets G u = m
    to its tolerance (1e-8 relative), which heavy loads on a light subject turn into a
    moment residual the equilibrium audit (1e-9 BW H) can see. So intensities within
    1e-6 max(sigma, 1) of a bound are set on it, and the others take the least change
    that restores the balance; both changes are far inside the programs' own slack
    (1e-6 relative). None if the change would leave the bounds.
    """
    band = 1e-6 * max(sigma, 1.0)
    top = sigma - band
    # (ten values: a loop over Python floats costs less than the array operations)
    clean = list(u)
    free = []
    for i, v in enumerate(clean):
        if v <= band:
            clean[i] = 0.0
        elif v >= top:
            clean[i] = sigma
        else:
            free.append(i)
    x = np.array(clean)
    residual = m - G @ x
    if not free:
        scale = max(*map(abs, m.tolist()), 1e-3)
        return x if max(map(abs, residual.tolist())) <= 1e-12 * scale else None
    step = _least_norm(G[:, free], residual)
    if step is None:
        return None
    x[free] += step
    done = x.tolist()
    return x if min(done) >= 0.0 and max(done) <= sigma else None


def _least_norm(E: np.ndarray, r: np.ndarray) -> np.ndarray | None:
    """The least-norm solution of E x = r if the system is consistent, else None.

    E is at most 4 x 10. LAPACK is called directly: numpy's wrappers cost more than these
    solves. With more rows than columns (a degenerate vertex) the system may still be
    consistent, so the normal equations are taken on the smaller side; least squares by
    SVD settles what they cannot.
    """
    rows, cols = E.shape
    if rows <= cols:
        _, _, y, info = dgesv(E @ E.T, r)
        x = E.T @ y
    else:
        _, _, x, info = dgesv(E.T @ E, E.T @ r)
    # consistent means to rounding: a looser test would accept a moment imbalance that
    # the equilibrium audit (1e-9 BW H) can see for light subjects under heavy loads
    tol = 1e-12 * max(*map(abs, r.tolist()), 1e-3)  # (Python floats: r has 3 entries)
    if info != 0 or max(map(abs, (E @ x - r).tolist())) > tol:
        x = np.linalg.lstsq(E, r, rcond=None)[0]
        if max(map(abs, (E @ x - r).tolist())) > tol:
            return None
    return x


class Distribution(NamedTuple):
    """One L4/L5 solution: muscle forces (N, order of MUSCLE_NAMES), disc loads (N)."""

    status: str
    muscles_n: np.ndarray
    compression_n: float
    shear_anterior_n: float
    shear_lateral_n: float
    intensity_n_per_cm2: float
    exceeds_capacity: bool
    max_force_residual_n: float
    max_moment_residual_nm: float


def _failed(status: str, exceeds: bool) -> Distribution:
    nan = float("nan")
    return Distribution(status, np.full(N_MUSCLES, nan), nan, nan, nan, nan, exceeds, 0.0, 0.0)


SOLVED = ACCEPTED  # Clarabel's statuses of a solution we report (else: solver_failed)
# the stand-in for a task that is not solved at all (it was rejected before §7)
NOT_SOLVED = _failed("NotSolved", False)


def _report(
    u: np.ndarray,
    R: np.ndarray,
    M: np.ndarray,
    depth_m: float,
    width_m: float,
    exceeds: bool,
    status: str,
) -> Distribution:
    F = (AREA_FRACTION * (depth_m * width_m * K.CM2_PER_M2)) * u
    F[np.abs(F) < K.ZERO_FORCE_N] = 0.0
    sums = _REPORT @ F
    # Disc forces on the upper body: S_l l + S_a a + C n = R - (muscles' resultant).
    S_l, S_a, C = (R - sums[:3]).tolist()
    moment = width_m * sums[3:6] + depth_m * sums[6:]
    return Distribution(
        status=status,
        muscles_n=F,
        compression_n=C,
        shear_anterior_n=-S_a,
        shear_lateral_n=-S_l,
        intensity_n_per_cm2=float(u.max()),
        exceeds_capacity=exceeds,
        max_force_residual_n=0.0,  # the disc forces are defined by the force balance
        max_moment_residual_nm=float(np.abs(moment - M).max()),
    )


def distribute(
    load_force_n: np.ndarray,
    load_moment_nm: np.ndarray,
    depth_m: float,
    width_m: float,
    intensity_cap_n_per_cm2: float,
    body_weight_n: float,
) -> tuple[Distribution, Distribution]:
    """(minimum intensity, minimum compression) for one L4/L5 load.

    ``load_force_n`` and ``load_moment_nm`` are the L4/L5 joint load (§1 convention) in
    the local frame (lateral, anterior, axial). ``body_weight_n`` scales the uniqueness
    tolerance (C <= C* + 1e-6 max(|C*|, BW)).
    """
    # the solvers keep state between update() and solve(): one distribution at a time
    with _lock:
        progs = _programs()
        R = -np.asarray(load_force_n, dtype=float)  # the support the lower body must give
        M = -np.asarray(load_moment_nm, dtype=float)
        rho = depth_m / width_m
        scale_c = depth_m * width_m * K.CM2_PER_M2  # C = R_n + scale_c * (c @ u)
        G = _balance_rows(rho)
        cap = intensity_cap_n_per_cm2
        # the parameter vector (rho, m, sigma, kappa); each program reads its first part
        p = np.empty(6)
        p[0] = rho
        m = p[1:4]
        np.divide(M, scale_c * width_m, out=m)

        first = _solve(progs.min_sigma, p[:4])
        if not first.ok:
            return _failed(first.status, False), _failed(first.status, False)
        sigma_star = max(float(first.x[N_MUSCLES]), 0.0)
        exceeds = sigma_star > cap
        sigma_mi = sigma_star + K.DOUBLE_LP_SLACK * max(sigma_star, 1.0)
        sigma_mc = sigma_mi if exceeds else cap
        R_n = float(R[2])

        def solve_at(sigma: float) -> Distribution:
            p[4] = sigma
            lp = _solve(progs.min_c, p[:5])
            if not lp.ok:
                return _failed(lp.status, exceeds)
            cu = sum([c * v for c, v in zip(_C_LIST, lp.x, strict=True)])
            c_star = R_n + scale_c * cu
            p[5] = cu + K.UNIQUENESS_SLACK * max(abs(c_star), body_weight_n) / scale_c
            qp = _solve(progs.unique, p)
            if not qp.ok:
                return _failed(qp.status, exceeds)
            u = _finish(qp.x, G, m, sigma)
            if u is None:
                # the balance step would cross a bound (rare): solve again, tightly
                qp = progs.unique.solve_with(p, tight_settings())
                if not qp.ok:
                    return _failed(qp.status, exceeds)
                u = _finish(qp.x, G, m, sigma)
                if u is None:
                    u = np.clip(np.array(qp.x), 0.0, sigma)
            return _report(u, R, M, depth_m, width_m, exceeds, qp.status)

        min_intensity = solve_at(sigma_mi)
        # Past the muscles' capacity the minimum-compression program uses sigma* too: it is
        # the same program, so its answer is the same.
        return min_intensity, (min_intensity if exceeds else solve_at(sigma_mc))


def min_intensity_compression(
    load_force_n: np.ndarray,
    load_moment_nm: np.ndarray,
    depth_m: float,
    width_m: float,
    intensity_cap_n_per_cm2: float,
) -> tuple[float, bool, str]:
    """(compression C*, exceeds capacity, solver status) of the minimum-intensity solution
    alone: the double LP without the uniqueness QP, which moves C by at most its slack
    (1e-6 of max(|C*|, BW)) and fixes only which muscles share it. For searches that need
    only the compression (the maximum load of docs/model.md §17): two solves, not five."""
    with _lock:
        progs = _programs()
        R = -np.asarray(load_force_n, dtype=float)
        M = -np.asarray(load_moment_nm, dtype=float)
        scale_c = depth_m * width_m * K.CM2_PER_M2
        p = np.empty(5)
        p[0] = depth_m / width_m
        np.divide(M, scale_c * width_m, out=p[1:4])
        first = _solve(progs.min_sigma, p[:4])
        if not first.ok:
            return float("nan"), False, first.status
        sigma_star = max(float(first.x[N_MUSCLES]), 0.0)
        p[4] = sigma_star + K.DOUBLE_LP_SLACK * max(sigma_star, 1.0)
        lp = _solve(progs.min_c, p)
        if not lp.ok:
            return float("nan"), sigma_star > intensity_cap_n_per_cm2, lp.status
        cu = sum([c * v for c, v in zip(_C_LIST, lp.x, strict=True)])
        return float(R[2]) + scale_c * cu, sigma_star > intensity_cap_n_per_cm2, lp.status
