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

import math
import threading
from typing import NamedTuple

import cvxpy as cp
import numpy as np
from scipy.linalg.lapack import dgesv

from ..data import constants as K
from ..data import table
from ..posture import SIDES
from ..results import L4L5Solutions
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


def _balance_rows(rho: np.ndarray) -> np.ndarray:
    """The moment balance G(rho) u = m, per (D W² 10⁴), of each task: (n, 3, 10)."""
    out: np.ndarray = _G0 + rho[:, None, None] * _G1
    return out


# Up to this many runs, each answer is cleaned on its own, over Python floats and LAPACK's
# dgesv (a few numpy calls per run); above it, over the batch (numpy's stacked linear
# algebra costs ~15 µs a call whatever the batch, which pays from a few runs on). The
# answers are the same to rounding (tests/test_schultz.py compares them).
_ROWS_ONE_BY_ONE = 4


def _finish_one(u: list[float], G: np.ndarray, m: np.ndarray, sigma: float) -> np.ndarray | None:
    """One run's answer made clean (:func:`_clean`), None if it cannot be."""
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
    step = _least_norm_one(G[:, free], residual)
    if step is None:
        return None
    x[free] += step
    done = x.tolist()
    return x if min(done) >= 0.0 and max(done) <= sigma else None


def _least_norm_one(E: np.ndarray, r: np.ndarray) -> np.ndarray | None:
    """The least-norm solution of E x = r (E at most 3 x 10) if the system is consistent
    to rounding, else None. LAPACK is called directly: numpy's wrappers cost more than
    these solves."""
    rows, cols = E.shape
    if rows <= cols:
        _, _, y, info = dgesv(E @ E.T, r)
        x = E.T @ y
    else:
        _, _, x, info = dgesv(E.T @ E, E.T @ r)
    tol = 1e-12 * max(*map(abs, r.tolist()), 1e-3)  # (Python floats: r has 3 entries)
    if info != 0 or max(map(abs, (E @ x - r).tolist())) > tol:
        x = np.linalg.lstsq(E, r, rcond=None)[0]
        if max(map(abs, (E @ x - r).tolist())) > tol:
            return None
    return x


def _finish_batched(
    u: np.ndarray, G: np.ndarray, m: np.ndarray, sigma: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_finish_one` over the batch: the answers (k, 10) and whether each is clean."""
    band = 1e-6 * np.maximum(sigma, 1.0)[:, None]
    top = sigma[:, None] - band
    low, high = u <= band, u >= top
    free = ~(low | high)
    clean = np.where(low, 0.0, np.where(high, sigma[:, None], u))
    residual = m - (G @ clean[:, :, None])[:, :, 0]
    E = G * free[:, None, :]  # the balance rows of the free intensities
    # to rounding of the residual, or of the load where no intensity is free
    scale = np.where(free.any(axis=1), np.abs(residual).max(axis=1), np.abs(m).max(axis=1))
    tol = 1e-12 * np.maximum(scale, 1e-3)
    step = _least_norm_batched(E, residual, free)
    x = clean + step
    gap = np.abs((E @ step[:, :, None])[:, :, 0] - residual).max(axis=1)
    ok = (gap <= tol) & (x.min(axis=1) >= 0.0) & (x.max(axis=1) <= sigma)
    return x, ok


def _least_norm_batched(E: np.ndarray, r: np.ndarray, free: np.ndarray) -> np.ndarray:
    """The least-norm solutions x (k, 10) of E x = r over the batch, E (k, 3, 10) zero in
    its fixed columns (``free`` False): by the SVD's pseudo-inverse, one call for all
    (the normal equations of a degenerate vertex may be singular, or near it, where the
    SVD is not). x is 0 on the fixed columns (the SVD leaves rounding, ~1e-25, there)."""
    out: np.ndarray = (np.linalg.pinv(E) @ r[:, :, None])[:, :, 0] * free
    return out


class _Runs:
    """The runs of the min-compression LP and its uniqueness QP being solved (filled in
    by :func:`solve_batch`), and one more that stays unsolved: the tasks without a run
    read it."""

    def __init__(self, k: int) -> None:
        self.x: list[list[float] | None] = [None] * (k + 1)  # the QP's answer
        self.p = np.empty((k + 1, 6))  # each run's parameter vector, for a tight re-solve
        self.status = ["NotSolved"] * (k + 1)


def solve_batch(
    load_force_n: np.ndarray,
    load_moment_nm: np.ndarray,
    depth_m: np.ndarray,
    width_m: np.ndarray,
    intensity_cap_n_per_cm2: np.ndarray,
    body_weight_n: np.ndarray,
    skip: np.ndarray,
) -> tuple[L4L5Solutions, L4L5Solutions]:
    """(minimum intensity, minimum compression) for n L4/L5 loads, each (n,) or (n, 3).

    ``load_force_n`` and ``load_moment_nm`` are the L4/L5 joint loads (§1 convention) in
    the local frame (lateral, anterior, axial). ``body_weight_n`` scales the uniqueness
    tolerance (C <= C* + 1e-6 max(|C*|, BW)). A task in ``skip`` is not solved (NaN,
    status NotSolved). The programs run one task at a time (one Clarabel solve each);
    everything around them runs over the batch.
    """
    n = len(skip)
    R = -np.asarray(load_force_n, dtype=float)  # the support the lower body must give
    M = -np.asarray(load_moment_nm, dtype=float)
    cap = np.asarray(intensity_cap_n_per_cm2, dtype=float)
    scale_c = depth_m * width_m * K.CM2_PER_M2  # C = R_n + scale_c * (c @ u)
    # the parameter vectors (rho, m, sigma, kappa); each program reads its first part
    P = np.empty((n, 6))
    P[:, 0] = depth_m / width_m
    P[:, 1:4] = M / (scale_c * width_m)[:, None]
    todo = [i for i, skipped in enumerate(np.asarray(skip).tolist()) if not skipped]
    bw, R_n, sc = body_weight_n.tolist(), R[:, 2].tolist(), scale_c.tolist()
    # the solvers keep state between update() and solve(): one batch at a time
    with _lock:
        progs = _programs()
        sigma_star, first_status = _least_intensities(progs, P, todo)
        # (per task, over Python floats: there is one solve per task anyway)
        exceeds = [s > c for s, c in zip(sigma_star, cap.tolist(), strict=True)]  # NaN: False
        solved_first = [i for i in todo if first_status[i] in ACCEPTED]
        again = [i for i in solved_first if not exceeds[i]]
        tasks = solved_first + again  # the runs: every min-intensity, then min-compression
        sigma_mi = [sigma_star[i] + K.DOUBLE_LP_SLACK * max(sigma_star[i], 1.0) for i in tasks]
        # Past the muscles' capacity the minimum-compression program uses sigma* too: it
        # is the same program, so its answer is the same and it is not run again.
        sigmas = [*sigma_mi[: len(solved_first)], *(float(cap[i]) for i in again)]
        runs = _Runs(len(tasks))
        for r, (i, sigma) in enumerate(zip(tasks, sigmas, strict=True)):
            p = runs.p[r]
            p[:5] = P[i, :5]
            p[4] = sigma
            lp = _solve(progs.min_c, p[:5])
            if not lp.ok:
                runs.status[r] = lp.status
                continue
            cu = sum([c * v for c, v in zip(_C_LIST, lp.x, strict=True)])
            c_star = R_n[i] + sc[i] * cu
            p[5] = cu + K.UNIQUENESS_SLACK * max(abs(c_star), bw[i]) / sc[i]
            qp = _solve(progs.unique, p)
            runs.status[r] = qp.status
            if qp.ok:
                runs.x[r] = qp.x
        u = _clean(progs, runs, P[:, :4], tasks, sigmas)
    index = np.array([*tasks, 0], dtype=np.intp)  # the unsolved last run: any task's row
    solved = np.array([x is not None for x in runs.x], dtype=bool)
    out = _report(u, R[index], M[index], depth_m[index], width_m[index], solved)
    # each task's run of each solution; past capacity both solutions are the first run
    k, none = len(solved_first), len(tasks)
    mi_run = np.full(n, none, dtype=np.intp)
    mi_run[solved_first] = np.arange(k)
    mc_run = mi_run.copy()
    mc_run[again] = np.arange(k, none)
    # a task without a run has its first program's status (NotSolved where skipped)
    flags = np.array(exceeds, dtype=bool).reshape(n)
    return _gather(out, mi_run, runs.status, first_status, flags), _gather(
        out, mc_run, runs.status, first_status, flags
    )


def _least_intensities(
    progs: _Programs, P: np.ndarray, todo: list[int]
) -> tuple[list[float], list[str]]:
    """sigma* (NaN where not solved) and the first program's status of each task."""
    n = len(P)
    sigma_star = [math.nan] * n
    status = ["NotSolved"] * n
    for i in todo:
        first = _solve(progs.min_sigma, P[i, :4])
        status[i] = first.status
        if first.ok:
            sigma_star[i] = max(float(first.x[N_MUSCLES]), 0.0)
    return sigma_star, status


def _clean(
    progs: _Programs, runs: _Runs, P: np.ndarray, tasks: list[int], sigmas: list[float]
) -> np.ndarray:
    """Every solved run's intensities made clean, (k + 1, 10) with NaN rows for the
    others; a run whose answer cannot be (rare) is solved again tightly, else clipped to
    the bounds. ``P`` (n, 4) holds each task's (rho, m), ``sigmas`` each run's intensity
    bound.

    An interior-point method stops near, not at, the bounds it meets, and meets G u = m
    to its tolerance (1e-8 relative), which heavy loads on a light subject turn into a
    moment residual the equilibrium audit (1e-9 BW H) can see. So intensities within
    1e-6 max(sigma, 1) of a bound are set on it, and the others (the free ones) take the
    least-norm change that restores the balance: by the normal equations on the smaller
    side of the free intensities' balance rows, least squares (SVD) where they fail (a
    degenerate vertex may still be consistent). Both changes are far inside the
    programs' own slack (1e-6 relative). An answer is not clean when the system is
    inconsistent (to rounding: a looser test would accept a moment imbalance the audit
    can see for light subjects under heavy loads) or the change leaves the bounds.
    """
    u = np.full((len(runs.x), N_MUSCLES), np.nan)
    answers = [(r, x) for r, x in enumerate(runs.x) if x is not None]
    solved = [r for r, _ in answers]
    if len(solved) <= _ROWS_ONE_BY_ONE:
        for r, answer in answers:
            i = tasks[r]
            G, m = _G0 + P[i, 0] * _G1, P[i, 1:4]  # its row of _balance_rows
            x = _finish_one(answer, G, m, sigmas[r])
            if x is None:
                x = _again(progs, runs, r, G, m, sigmas[r])
            if x is not None:
                u[r] = x
        return u
    at = [tasks[r] for r in solved]
    G, m = _balance_rows(P[at, 0]), P[at, 1:4]
    u[solved], clean = _finish_batched(
        np.array([x for _, x in answers]), G, m, np.array([sigmas[r] for r in solved])
    )
    for j in np.flatnonzero(~clean).tolist():
        r = solved[j]
        again = _again(progs, runs, r, G[j], m[j], sigmas[r])
        u[r] = np.nan if again is None else again
    return u


def _again(
    progs: _Programs, runs: _Runs, r: int, G: np.ndarray, m: np.ndarray, sigma: float
) -> np.ndarray | None:
    """Run ``r``'s uniqueness QP solved again tightly and cleaned (clipped to the bounds
    if it still cannot be); None, and the run unsolved, if the solver fails."""
    qp = progs.unique.solve_with(runs.p[r], tight_settings())
    runs.status[r] = qp.status
    if not qp.ok:
        runs.x[r] = None
        return None
    x = _finish_one(qp.x, G, m, sigma)
    return x if x is not None else np.clip(np.array(qp.x), 0.0, sigma)


class _Reported(NamedTuple):
    """The reported numbers of each run (rows as the runs)."""

    muscles_n: np.ndarray
    compression_n: np.ndarray
    shear_anterior_n: np.ndarray
    shear_lateral_n: np.ndarray
    intensity_n_per_cm2: np.ndarray
    max_moment_residual_nm: np.ndarray


def _report(
    u: np.ndarray,
    R: np.ndarray,
    M: np.ndarray,
    depth_m: np.ndarray,
    width_m: np.ndarray,
    solved: np.ndarray,
) -> _Reported:
    F = (AREA_FRACTION * (depth_m * width_m * K.CM2_PER_M2)[:, None]) * u
    F[np.abs(F) < K.ZERO_FORCE_N] = 0.0
    sums = F @ _REPORT.T  # (k, 9)
    # Disc forces on the upper body: S_l l + S_a a + C n = R - (muscles' resultant).
    disc = R - sums[:, :3]
    moment = width_m[:, None] * sums[:, 3:6] + depth_m[:, None] * sums[:, 6:]
    residual = np.abs(moment - M).max(axis=1)
    return _Reported(
        muscles_n=F,
        compression_n=disc[:, 2],
        shear_anterior_n=-disc[:, 1],
        shear_lateral_n=-disc[:, 0],
        intensity_n_per_cm2=u.max(axis=1),
        max_moment_residual_nm=np.where(solved, residual, 0.0),
    )


def _gather(
    out: _Reported,
    run: np.ndarray,
    run_status: list[str],
    first_status: list[str],
    exceeds: np.ndarray,
) -> L4L5Solutions:
    """One solution over the n tasks: task i's numbers are those of run ``run[i]`` (the
    unsolved last run where it has none: NaN, and its first program's status)."""
    last = len(run_status) - 1
    status = tuple(
        first if r == last else run_status[r]
        for r, first in zip(run.tolist(), first_status, strict=True)
    )
    return L4L5Solutions(
        compression_n=out.compression_n[run],
        shear_anterior_n=out.shear_anterior_n[run],
        shear_lateral_n=out.shear_lateral_n[run],
        intensity_n_per_cm2=out.intensity_n_per_cm2[run],
        exceeds_capacity=exceeds,
        solved=np.array([x in ACCEPTED for x in status], dtype=bool).reshape(len(run)),
        solver_status=status,
        muscles_n=out.muscles_n[run],
        max_moment_residual_nm=out.max_moment_residual_nm[run],
    )


SOLVED = ACCEPTED  # Clarabel's statuses of a solution we report (else: solver_failed)


def min_intensity_compressions(
    load_force_n: np.ndarray,
    load_moment_nm: np.ndarray,
    depth_m: np.ndarray,
    width_m: np.ndarray,
    intensity_cap_n_per_cm2: np.ndarray,
    skip: np.ndarray,
) -> L4L5Solutions:
    """The minimum-intensity solution's compression C* and capacity flag alone, for n
    loads: the double LP without the uniqueness QP, which moves C by at most its slack
    (1e-6 of max(|C*|, BW)) and fixes only which muscles share it. For searches that need
    only the compression (the maximum load of docs/model.md §17): two solves, not five;
    the muscles, shears and intensity are NaN."""
    n = len(skip)
    R_n = (-np.asarray(load_force_n, dtype=float)[:, 2]).tolist()
    scale_c = depth_m * width_m * K.CM2_PER_M2
    P = np.empty((n, 5))
    P[:, 0] = depth_m / width_m
    P[:, 1:4] = -np.asarray(load_moment_nm, dtype=float) / (scale_c * width_m)[:, None]
    todo = np.flatnonzero(~np.asarray(skip, dtype=bool)).tolist()
    compression = np.full(n, np.nan)
    with _lock:
        progs = _programs()
        sigma_list, status = _least_intensities(progs, P, todo)
        sigma_star = np.array(sigma_list).reshape(n)
        P[:, 4] = sigma_star + K.DOUBLE_LP_SLACK * np.maximum(sigma_star, 1.0)
        sc = scale_c.tolist()
        for i in todo:
            if status[i] not in ACCEPTED:
                continue
            lp = _solve(progs.min_c, P[i])
            status[i] = lp.status
            if lp.ok:
                cu = sum([c * v for c, v in zip(_C_LIST, lp.x, strict=True)])
                compression[i] = R_n[i] + sc[i] * cu
    nan = np.full(n, np.nan)
    return L4L5Solutions(
        compression_n=compression,
        shear_anterior_n=nan,
        shear_lateral_n=nan,
        intensity_n_per_cm2=nan,
        exceeds_capacity=sigma_star > np.asarray(intensity_cap_n_per_cm2, dtype=float),
        solved=np.array([s in ACCEPTED for s in status], dtype=bool).reshape(n),
        solver_status=tuple(status),
        muscles_n=np.full((n, N_MUSCLES), np.nan),
        max_moment_residual_nm=np.zeros(n),
    )
