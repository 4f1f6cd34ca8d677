"""The pipeline: tasks -> analyses, written once for arrays.

A single task is a batch of one. Geometry, statics, Chaffin's model and the verdicts
run vectorised over the batch; only the Schultz programs (one Clarabel solver call per
program) and the small balance polygons loop per task.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import balance as balance_mod
from . import linkage, statics
from .anthropometry import Bodies, from_percentile, population_table
from .data import constants as K
from .errors import InvalidInput
from .limits import VERDICTS, verdict_codes
from .lowback import chaffin, schultz
from .model import Task, TrunkSize, check_range
from .posture import WARNING_MESSAGES, force_direction, warning_flags
from .vec import cross

SIDES = ("right", "left")


def _num(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _vec(a: Sequence[float]) -> list[float | None]:
    return [v if math.isfinite(v) else None for v in a]


@dataclass(frozen=True, slots=True)
class _Inputs:
    bodies: Bodies
    posture: linkage.PostureArrays
    hand_force_n: dict[str, np.ndarray]
    support: np.ndarray
    depth_m: np.ndarray
    width_m: np.ndarray
    cap: np.ndarray
    action_n: np.ndarray
    maximum_n: np.ndarray


def _stack(tasks: Sequence[Task]) -> _Inputs:
    n = len(tasks)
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
    bodies = Bodies(stature, mass)

    def col(get: Any) -> np.ndarray:
        return np.fromiter((get(t) for t in tasks), float, n)

    def sides(get: Any) -> dict[str, np.ndarray]:
        return {s: col(lambda t, s=s: get(getattr(t.posture, s))) for s in SIDES}

    posture = linkage.PostureArrays(
        flexion_deg=col(lambda t: t.posture.trunk.flexion_deg),
        bend_deg=col(lambda t: t.posture.trunk.lateral_bend_deg),
        rotation_deg=col(lambda t: t.posture.trunk.axial_rotation_deg),
        upper_arm_vertical_deg=sides(lambda s: s.upper_arm.vertical_deg),
        upper_arm_horizontal_deg=sides(lambda s: s.upper_arm.horizontal_deg),
        forearm_vertical_deg=sides(lambda s: s.forearm.vertical_deg),
        forearm_horizontal_deg=sides(lambda s: s.forearm.horizontal_deg),
        upper_leg_deg=sides(lambda s: s.upper_leg_deg),
        lower_leg_deg=sides(lambda s: s.lower_leg_deg),
    )
    hand: dict[str, np.ndarray] = {}
    for side in SIDES:
        loads = [getattr(t.hand_loads, side) for t in tasks]
        mag = np.fromiter((0.0 if h is None else h.magnitude_n for h in loads), float, n)
        e = np.fromiter((0.0 if h is None else h.vertical_deg for h in loads), float, n)
        a = np.fromiter((0.0 if h is None else h.horizontal_deg for h in loads), float, n)
        hand[side] = mag[:, None] * force_direction(e, a)
    depth, width = schultz.reference_trunk(stature, mass)
    for i, t in enumerate(tasks):
        if t.options.trunk is not None:
            depth[i], width[i] = t.options.trunk.depth_m, t.options.trunk.width_m
    return _Inputs(
        bodies=bodies,
        posture=posture,
        hand_force_n=hand,
        support=np.array([t.options.support for t in tasks]),
        depth_m=depth,
        width_m=width,
        cap=col(lambda t: t.options.intensity_cap_n_per_cm2),
        action_n=col(lambda t: t.options.limits.action_n),
        maximum_n=col(lambda t: t.options.limits.maximum_n),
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
    if not tasks:
        return []
    inp = _stack(tasks)
    bodies, post = inp.bodies, inp.posture
    link = linkage.build(bodies, post)
    st = statics.solve(bodies, link, inp.hand_force_n, inp.support)
    mean_thigh = 0.5 * (post.upper_leg_deg["right"] + post.upper_leg_deg["left"])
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
    P = link.points
    n_ax = P["shoulder_center"] - P["l4l5"]
    n_ax /= np.linalg.norm(n_ax, axis=-1, keepdims=True)
    l_ax = link.shoulder_line - np.einsum("ij,ij->i", link.shoulder_line, n_ax)[:, None] * n_ax
    l_ax /= np.linalg.norm(l_ax, axis=-1, keepdims=True)
    a_ax = cross(n_ax, l_ax)
    frame = np.stack([l_ax, a_ax, n_ax], axis=1)  # (n, 3 axes, 3 comps)
    load_F = np.einsum("ikj,ij->ik", frame, F4)
    load_M = np.einsum("ikj,ij->ik", frame, M4)

    bw = bodies.body_weight_n
    flags = warning_flags(
        post.flexion_deg,
        post.bend_deg,
        post.rotation_deg,
        link.upper_arm_dir,
        link.forearm_dir,
        post.upper_leg_deg,
        post.lower_leg_deg,
    )
    l5_code = verdict_codes(l5.compression_n, inp.action_n, inp.maximum_n)

    # Plain Python lists once for the whole batch: indexing them is cheaper than numpy.
    L = {name: getattr(l5, name).tolist() for name in l5.__dataclass_fields__}
    pos = {j: P[j].tolist() for j in statics.JOINTS}
    frc = dict(zip(statics.JOINTS, st.force_n.transpose(1, 0, 2).tolist(), strict=True))
    mom = dict(zip(statics.JOINTS, st.moment_nm.transpose(1, 0, 2).tolist(), strict=True))
    R = st.reaction_n.tolist()
    cop = st.cop_m.tolist()
    cog = st.cog_m.tolist()
    Tz = st.free_moment_nm.tolist()
    fR = st.share_right.tolist()
    fpt = {s: st.foot_point_m[s].tolist() for s in SIDES}
    ank = {s: P[f"{s}_ankle"][:, :2].tolist() for s in SIDES}
    H = bodies.stature_m.tolist()
    mass = bodies.mass_kg.tolist()
    bwl = bw.tolist()
    heel = bodies.dimension_m("heel_behind_ankle").tolist()
    toe = bodies.dimension_m("toe_in_front_of_ankle").tolist()
    half_w = link.foot_half_width_m.tolist()
    lF, lM = load_F.tolist(), load_M.tolist()
    depth, width, cap = inp.depth_m.tolist(), inp.width_m.tolist(), inp.cap.tolist()
    res_F, res_M = st.max_force_residual_n.tolist(), st.max_moment_residual_nm.tolist()
    lifted = st.lifted.tolist()
    action, maximum = inp.action_n.tolist(), inp.maximum_n.tolist()
    flag_rows = [(code, ptr, mask.tolist(), thr) for code, ptr, mask, thr in flags]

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
            {s: (ank[s][i][0], ank[s][i][1]) for s in SIDES},
            feet_down,
            heel[i],
            toe[i],
            half_w[i],
            (cop[i][0], cop[i][1]),
            H[i],
        )
        share = {"right": fR[i], "left": 1.0 - fR[i]}
        feet = {
            s: {
                "force_n": [share[s] * r for r in R[i]],
                "point_m": fpt[s][i],
                "free_moment_nm": share[s] * Tz[i],
            }
            for s in SIDES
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
                    j: {"position_m": pos[j][i], "force_n": frc[j][i], "moment_nm": mom[j][i]}
                    for j in statics.JOINTS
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
                    {"code": code, "message": WARNING_MESSAGES[code].format(thr), "field": ptr}
                    for code, ptr, mask, thr in flag_rows
                    if mask[i]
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
    F = np.array(
        [
            check_range(v, -K.L4L5_FORCE_LIMIT_N, K.L4L5_FORCE_LIMIT_N, f"force_n/{k}", "N")
            for k, v in enumerate(force_n)
        ]
    )
    M = np.array(
        [
            check_range(v, -K.L4L5_MOMENT_LIMIT_NM, K.L4L5_MOMENT_LIMIT_NM, f"moment_nm/{k}", "N·m")
            for k, v in enumerate(moment_nm)
        ]
    )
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
