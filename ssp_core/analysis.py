"""The pipeline: tasks -> analyses, written once for arrays.

A single task is a batch of one. Geometry, statics, Chaffin's model and the verdicts
run vectorised over the batch; only the Schultz programs (one Clarabel solver call per
program) and the small balance polygons loop per task.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from . import balance as balance_mod
from . import gcpause, linkage, statics
from .anthropometry import Bodies, from_percentile, population_table
from .data import constants as K
from .errors import InvalidInput
from .limits import VERDICTS, verdict_codes
from .linkage import ANKLES, JOINTS
from .lowback import chaffin, schultz
from .model import Task, TrunkSize, check_range
from .posture import (
    LEFT,
    RIGHT,
    WARNING_MESSAGES,
    WARNINGS,
    leg_direction,
    limb_direction,
    warning_flags,
)
from .vec import cross, dot, norm

SIDES = ("right", "left")
# Tasks vectorised together. Larger chunks gain nothing per task and their arrays leave
# the caches: 10 000 tasks took 553 µs a task in one chunk, 489 µs in chunks of 256.
CHUNK = 256
# the right foot's share of the ground reaction for each support (NaN: from the COP)
_FORCED_SHARE = {"both": math.nan, "right": 1.0, "left": 0.0}
# each warning as reported (code, message, field), in the columns of warning_flags
_WARNING_ITEMS = tuple(
    {"code": code, "message": WARNING_MESSAGES[code].format(thr), "field": ptr}
    for code, ptr, thr in WARNINGS
)


def _num(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _vec(a: Sequence[float]) -> list[float | None]:
    return [v if math.isfinite(v) else None for v in a]


class _Inputs(NamedTuple):
    bodies: Bodies
    posture: linkage.PostureArrays
    hand_force_n: np.ndarray  # (n, 2 sides, 3)
    forced_share_right: np.ndarray  # (n,) 1 or 0 on one foot, NaN on both
    depth_m: np.ndarray
    width_m: np.ndarray
    cap: np.ndarray
    action_n: np.ndarray
    maximum_n: np.ndarray


_NO_LOAD = (0.0, 0.0, 0.0)


def _numbers(t: Task) -> tuple[float, ...]:
    """One task's numbers, in the columns _stack reads (the slices below)."""
    p, loads, opts = t.posture, t.hand_loads, t.options
    tr, r, l = p.trunk, p.right, p.left  # noqa: E741
    hr, hl = loads.right, loads.left
    right = _NO_LOAD if hr is None else (hr.magnitude_n, hr.vertical_deg, hr.horizontal_deg)
    left = _NO_LOAD if hl is None else (hl.magnitude_n, hl.vertical_deg, hl.horizontal_deg)
    return (
        tr.flexion_deg, tr.lateral_bend_deg, tr.axial_rotation_deg,
        r.upper_arm.vertical_deg, r.forearm.vertical_deg,
        l.upper_arm.vertical_deg, l.forearm.vertical_deg, right[1], left[1],
        r.upper_arm.horizontal_deg, r.forearm.horizontal_deg,
        l.upper_arm.horizontal_deg, l.forearm.horizontal_deg, right[2], left[2],
        r.upper_leg_deg, r.lower_leg_deg, l.upper_leg_deg, l.lower_leg_deg,
        right[0], left[0],
        opts.intensity_cap_n_per_cm2, opts.limits.action_n, opts.limits.maximum_n,
        _FORCED_SHARE[opts.support],
    )  # fmt: skip


# Column slices of the matrix of _numbers. The arm segments (linkage.ARM_SEGMENTS) and
# then the two hand loads share one direction formula (§3), so their vertical and
# horizontal angles sit side by side and one call gives all six unit vectors.
_TRUNK, _LIMB_V, _LIMB_H, _LEG = slice(0, 3), slice(3, 9), slice(9, 15), slice(15, 19)
_ANGLES = slice(0, 19)
_LOAD_N, _CAP, _ACTION, _MAXIMUM, _SHARE = slice(19, 21), 21, 22, 23, 24
_LIMB_SIDE = np.array([RIGHT, RIGHT, LEFT, LEFT, RIGHT, RIGHT])  # loads: a from +X on both


def _stack(tasks: Sequence[Task]) -> _Inputs:
    n = len(tasks)
    x = np.array([_numbers(t) for t in tasks], dtype=float).reshape(n, 25)
    stature = np.empty(n)
    mass = np.empty(n)
    by_sex: dict[str, list[int]] = {"male": [], "female": []}
    for i, t in enumerate(tasks):
        s = t.subject
        if s.percentile is not None:
            by_sex[s.sex].append(i)
        else:
            stature[i], mass[i] = s.stature_m, s.mass_kg
    for sex, idx in by_sex.items():
        if idx:
            pct = np.array([tasks[i].subject.percentile for i in idx])
            stature[idx], mass[idx] = from_percentile(sex, pct)
    # every posture and load angle through one sin and one cos
    rad = np.radians(x[:, _ANGLES])
    sin, cos = np.sin(rad), np.cos(rad)
    directions = limb_direction(  # (n, 6, 3)
        sin[:, _LIMB_V], cos[:, _LIMB_V], sin[:, _LIMB_H], cos[:, _LIMB_H], _LIMB_SIDE
    )
    depth, width = schultz.reference_trunk(stature, mass)
    for i, t in enumerate(tasks):
        if t.options.trunk is not None:
            depth[i], width[i] = t.options.trunk.depth_m, t.options.trunk.width_m
    return _Inputs(
        bodies=Bodies(stature, mass),
        posture=linkage.PostureArrays(
            trunk_deg=x[:, _TRUNK],
            trunk_sin=sin[:, _TRUNK],
            trunk_cos=cos[:, _TRUNK],
            arm_dir=directions[:, :4],
            leg_deg=x[:, _LEG],
            leg_dir=leg_direction(sin[:, _LEG], cos[:, _LEG]),
        ),
        hand_force_n=x[:, _LOAD_N, None] * directions[:, 4:],
        forced_share_right=x[:, _SHARE],
        depth_m=depth,
        width_m=width,
        cap=x[:, _CAP],
        action_n=x[:, _ACTION],
        maximum_n=x[:, _MAXIMUM],
    )


def _solution(d: schultz.Distribution) -> dict[str, Any]:
    return {
        "compression_n": _num(d.compression_n),
        "shear_anterior_n": _num(d.shear_anterior_n),
        "shear_lateral_n": _num(d.shear_lateral_n),
        "intensity_n_per_cm2": _num(d.intensity_n_per_cm2),
        "exceeds_capacity": d.exceeds_capacity,
        "status": "solved" if d.status in ("Solved", "AlmostSolved") else "solver_failed",
        "solver_status": d.status,
        "muscles_n": dict(zip(schultz.MUSCLE_NAMES, _vec(d.muscles_n.tolist()), strict=True)),
    }


def _lift_off_error(bw: float, rz: float) -> InvalidInput:
    return InvalidInput(
        "/hand_loads",
        f"the hand loads lift the subject off the ground (vertical ground reaction {rz:.1f} N "
        f"is under {K.LIFT_OFF_FRACTION_BW:g} of body weight, {K.LIFT_OFF_FRACTION_BW * bw:.1f} N)",
        "hand loads whose upward part leaves at least 5 % of body weight on the feet",
    )


def analyze_many(tasks: Sequence[Task]) -> list[dict[str, Any] | InvalidInput]:
    """Analyse ``tasks``; each item is its analysis (a JSON-ready dict) or its InvalidInput."""
    if len(tasks) <= 1:
        return _analyze_many(tasks)
    out: list[dict[str, Any] | InvalidInput] = []
    with gcpause.paused():  # the results hold no cycles (see gcpause)
        for start in range(0, len(tasks), CHUNK):
            out.extend(_analyze_many(tasks[start : start + CHUNK]))
    return out


def _analyze_many(tasks: Sequence[Task]) -> list[dict[str, Any] | InvalidInput]:
    if not tasks:
        return []
    inp = _stack(tasks)
    bodies, post = inp.bodies, inp.posture
    link = linkage.build(bodies, post)
    st = statics.solve(bodies, link, inp.hand_force_n, inp.forced_share_right)
    leg = post.leg_deg
    mean_thigh = 0.5 * (leg[:, 0] + leg[:, 2])
    F5, M5 = st.joint("l5s1")
    F4, M4 = st.joint("l4l5")
    l5 = chaffin.solve(
        F5,
        M5,
        link.pelvic_rotation_deg,
        st.joint("hip_center")[1][:, 0],
        chaffin.hip_flexion_deg(mean_thigh, post.flexion_deg),
    )

    # L4/L5 local frame (§7): axial n, lateral l (shoulder line less its n part), anterior a.
    n_ax = link.point("shoulder_center") - link.point("l4l5")
    n_ax /= norm(n_ax)[:, None]
    line = link.shoulder_line
    l_ax = line - dot(line, n_ax)[:, None] * n_ax
    l_ax /= norm(l_ax)[:, None]
    frame = np.empty((len(tasks), 3, 3))  # (n, axes l a n, components)
    frame[:, 0], frame[:, 1], frame[:, 2] = l_ax, cross(n_ax, l_ax), n_ax
    FM4 = np.empty((len(tasks), 3, 2))
    FM4[:, :, 0], FM4[:, :, 1] = F4, M4
    load = frame @ FM4  # (n, axes, force / moment)

    bw = bodies.body_weight_n
    flags = warning_flags(post.trunk_deg, post.arm_dir, leg).tolist()
    l5_code = verdict_codes(l5.compression_n, inp.action_n, inp.maximum_n)

    # Plain Python lists once for the whole batch: indexing them is cheaper than numpy.
    L = {name: getattr(l5, name).tolist() for name in l5._fields}
    pos = link.points[:, : len(JOINTS)].tolist()
    frc, mom = st.force_n.tolist(), st.moment_nm.tolist()
    R = st.reaction_n.tolist()
    cop = st.cop_m.tolist()
    cog = st.cog_m.tolist()
    Tz = st.free_moment_nm.tolist()
    shares = st.share.tolist()
    fpt = st.foot_point_m.tolist()
    ank = link.points[:, ANKLES, :2].tolist()
    H = bodies.stature_m.tolist()
    mass = bodies.mass_kg.tolist()
    bwl = bw.tolist()
    heel = bodies.dimension_m("heel_behind_ankle").tolist()
    toe = bodies.dimension_m("toe_in_front_of_ankle").tolist()
    half_w = (0.5 * bodies.dimension_m("foot_breadth")).tolist()
    lF, lM = load[:, :, 0].tolist(), load[:, :, 1].tolist()
    depth, width, cap = inp.depth_m.tolist(), inp.width_m.tolist(), inp.cap.tolist()
    res_F, res_M = st.max_force_residual_n.tolist(), st.max_moment_residual_nm.tolist()
    lifted = st.lifted.tolist()
    action, maximum = inp.action_n.tolist(), inp.maximum_n.tolist()

    out: list[dict[str, Any] | InvalidInput] = []
    for i, task in enumerate(tasks):
        if lifted[i]:
            out.append(_lift_off_error(bwl[i], R[i][2]))
            continue
        mi, mc = schultz.distribute(
            np.array(lF[i]), np.array(lM[i]), depth[i], width[i], cap[i], bwl[i]
        )
        feet_down = SIDES if task.options.support == "both" else (task.options.support,)
        bal = balance_mod.assess(
            dict(zip(SIDES, ank[i], strict=True)),
            feet_down,
            heel[i],
            toe[i],
            half_w[i],
            cop[i],
            H[i],
        )
        share = dict(zip(SIDES, shares[i], strict=True))
        feet = {
            s: {
                "force_n": [share[s] * r for r in R[i]],
                "point_m": fpt[i][k],
                "free_moment_nm": share[s] * Tz[i],
            }
            for k, s in enumerate(SIDES)
        }
        horiz = math.hypot(R[i][0], R[i][1])
        l4_c = mi.compression_n
        l4_code = (
            -1
            if not math.isfinite(l4_c)
            else (0 if l4_c < action[i] else 1 if l4_c <= maximum[i] else 2)
        )
        out.append(
            {
                "subject": {
                    "sex": task.subject.sex,
                    "percentile": task.subject.percentile,
                    "stature_m": H[i],
                    "mass_kg": mass[i],
                },
                "joints": {
                    j: {"position_m": p, "force_n": f, "moment_nm": m}
                    for j, p, f, m in zip(JOINTS, pos[i], frc[i], mom[i], strict=True)
                },
                "low_back": {
                    "l5s1": {
                        "compression_n": L["compression_n"][i],
                        "shear_anterior_n": L["shear_anterior_n"][i],
                        "shear_lateral_n": L["shear_lateral_n"][i],
                        "erector_force_n": L["erector_force_n"][i],
                        "rectus_force_n": L["rectus_force_n"][i],
                        "abdominal_force_n": L["abdominal_force_n"][i],
                        "abdominal_pressure_pa": L["abdominal_pressure_pa"][i],
                        "extension_moment_nm": L["extension_moment_nm"][i],
                        "lateral_bending_moment_nm": L["lateral_bending_moment_nm"][i],
                        "twisting_moment_nm": L["twisting_moment_nm"][i],
                        "disc_tilt_deg": L["disc_tilt_deg"][i],
                        "verdict": VERDICTS[int(l5_code[i])],
                    },
                    "l4l5": {
                        "min_intensity": _solution(mi),
                        "min_compression": _solution(mc),
                        "verdict": VERDICTS[l4_code] if l4_code >= 0 else None,
                        "load_local": {"force_n": lF[i], "moment_nm": lM[i]},
                        "trunk": {"depth_m": depth[i], "width_m": width[i]},
                    },
                },
                "limits": {"action_n": action[i], "maximum_n": maximum[i]},
                "ground": {"reaction_n": R[i], "free_moment_nm": Tz[i], "feet": feet},
                "balance": {
                    "status": bal.status,
                    "center_of_pressure_m": cop[i],
                    "center_of_gravity_m": cog[i],
                    "support_polygon_m": [list(p) for p in bal.support_polygon_m],
                    "stability_region_m": [list(p) for p in bal.stability_region_m],
                    "margin_m": _num(bal.margin_m),
                    "load_share": share,
                    "friction_required": horiz / R[i][2],
                },
                "equilibrium": {
                    "max_force_residual_n": max(
                        res_F[i], mi.max_force_residual_n, mc.max_force_residual_n
                    ),
                    "max_moment_residual_nm": max(
                        res_M[i], mi.max_moment_residual_nm, mc.max_moment_residual_nm
                    ),
                },
                "warnings": [
                    dict(_WARNING_ITEMS[k]) for k, raised in enumerate(flags[i]) if raised
                ],
            }
        )
    return out


def analyze(task: Task) -> dict[str, Any]:
    """Analyse one task (a batch of one). Raises InvalidInput if the task is invalid."""
    (result,) = analyze_many([task])
    if isinstance(result, InvalidInput):
        raise result
    return result


def l4l5_distribution(
    force_n: Sequence[float],
    moment_nm: Sequence[float],
    depth_m: float,
    width_m: float,
    intensity_cap_n_per_cm2: float = K.INTENSITY_CAP_DEFAULT_N_PER_CM2,
) -> dict[str, Any]:
    """The Schultz L4/L5 model alone for an L4/L5 load (§1 convention) in the local frame
    (lateral, anterior, axial): ``{"min_intensity": ..., "min_compression": ...}``."""

    def components(values: Sequence[float], limit: float, name: str, unit: str) -> np.ndarray:
        return np.array(
            [check_range(v, -limit, limit, f"{name}/{k}", unit) for k, v in enumerate(values)]
        )

    F = components(force_n, K.L4L5_FORCE_LIMIT_N, "force_n", "N")
    M = components(moment_nm, K.L4L5_MOMENT_LIMIT_NM, "moment_nm", "N·m")
    if F.shape != (3,) or M.shape != (3,):
        raise InvalidInput(
            "/force_n" if F.shape != (3,) else "/moment_nm",
            "must have 3 components",
            "[lateral, anterior, axial]",
        )
    trunk = TrunkSize(depth_m, width_m)
    cap = check_range(
        intensity_cap_n_per_cm2,
        *K.INTENSITY_CAP_RANGE_N_PER_CM2,
        "intensity_cap_n_per_cm2",
        "N/cm²",
    )
    mi, mc = schultz.distribute(F, M, trunk.depth_m, trunk.width_m, cap, K.STANDALONE_BODY_WEIGHT_N)
    return {"min_intensity": _solution(mi), "min_compression": _solution(mc)}


def reference_tables() -> dict[str, Any]:
    """The population and segment tables in use (with their sources) and the muscle table."""
    from .data import table

    return {**population_table(), "muscles": table("muscles")}


def warm_up() -> None:
    """Compile this thread's programs and run one analysis (for readiness and workers)."""
    analyze(
        Task.from_dict(
            {
                "subject": {"sex": "male", "percentile": 50},
                "posture": {
                    "trunk": {"flexion_deg": 60, "lateral_bend_deg": 0, "axial_rotation_deg": 0},
                    **{
                        side: {
                            "upper_arm": {"vertical_deg": -60, "horizontal_deg": 90},
                            "forearm": {"vertical_deg": -30, "horizontal_deg": 90},
                            "upper_leg_deg": 100,
                            "lower_leg_deg": 80,
                        }
                        for side in SIDES
                    },
                },
                "hand_loads": {
                    "right": {"magnitude_n": 50, "vertical_deg": -90, "horizontal_deg": 90}
                },
            }
        )
    )
