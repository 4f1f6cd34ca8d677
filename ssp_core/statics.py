"""MODEL.md §5: static equilibrium of the link model, for a batch.

Joint loads follow the convention of §1: the resultant force F and moment M (about the
joint centre) of everything on the far side of the joint from the ground. Arms and trunk
accumulate from the hands inward; the legs from each foot upward, starting from that
foot's share of the ground reaction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .anthropometry import Bodies
from .data import constants as K
from .linkage import SIDES, Linkage

Z = np.array([0.0, 0.0, 1.0])

#: the order in which joints are reported
JOINTS = (
    "right_hand", "right_elbow", "right_shoulder",
    "left_hand", "left_elbow", "left_shoulder",
    "l4l5", "l5s1", "hip_center",
    "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle",
)


@dataclass(frozen=True, slots=True)
class Statics:
    force_n: dict[str, np.ndarray]  # joint -> (n, 3)
    moment_nm: dict[str, np.ndarray]  # joint -> (n, 3), about the joint
    reaction_n: np.ndarray  # total ground reaction (n, 3)
    cop_m: np.ndarray  # centre of pressure (n, 2)
    free_moment_nm: np.ndarray  # T_z (n,)
    share_right: np.ndarray  # f_R (n,)
    foot_point_m: dict[str, np.ndarray]  # side -> (n, 2), where that foot's reaction acts
    cog_m: np.ndarray  # centre of gravity of the body weights (n, 3)
    lifted: np.ndarray  # (n,) bool: R_z < 0.05 BW
    max_force_residual_n: np.ndarray  # (n,)
    max_moment_residual_nm: np.ndarray  # (n,)


def _weights(bodies: Bodies) -> dict[str, np.ndarray]:
    """Gravity force (n, 3) of each segment, keyed as the linkage's centres of mass."""
    out = {}
    for side in SIDES:
        for link in ("hand_forearm", "upper_arm", "upper_leg", "lower_leg", "foot"):
            out[f"{side}_{link}"] = -bodies.weight_n(link)[:, None] * Z
    out["trunk"] = -bodies.weight_n("trunk")[:, None] * Z
    out["pelvis"] = -bodies.weight_n("pelvis")[:, None] * Z
    return out


def _about(point: np.ndarray, items: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Resultant (F, M about ``point``) of forces given as (application point, force)."""
    F = sum(f for _, f in items)
    M = sum(np.cross(r - point, f) for r, f in items)
    return F, M  # type: ignore[return-value]


def solve(bodies: Bodies, link: Linkage, hand_force_n: dict[str, np.ndarray], support: np.ndarray) -> Statics:
    """Every joint load, the ground reaction and its split.

    ``hand_force_n`` maps a side to the force on that hand (n, 3); ``support`` holds
    "both", "right" or "left" per task.
    """
    P, C = link.points, link.coms
    W = _weights(bodies)
    F: dict[str, np.ndarray] = {}
    M: dict[str, np.ndarray] = {}

    # Arms, from the grip inward.
    for side in SIDES:
        grip, elbow, shoulder = P[f"{side}_hand"], P[f"{side}_elbow"], P[f"{side}_shoulder"]
        F[f"{side}_hand"] = hand_force_n[side]
        M[f"{side}_hand"] = np.zeros_like(grip)
        fa, ua = f"{side}_hand_forearm", f"{side}_upper_arm"
        F[f"{side}_elbow"] = F[f"{side}_hand"] + W[fa]
        M[f"{side}_elbow"] = np.cross(grip - elbow, F[f"{side}_hand"]) + np.cross(C[fa] - elbow, W[fa])
        F[f"{side}_shoulder"] = F[f"{side}_elbow"] + W[ua]
        M[f"{side}_shoulder"] = (
            M[f"{side}_elbow"] + np.cross(elbow - shoulder, F[f"{side}_elbow"]) + np.cross(C[ua] - shoulder, W[ua])
        )

    # Trunk: everything above L4/L5 is both arms and the whole trunk segment.
    l4, l5, hc = P["l4l5"], P["l5s1"], P["hip_center"]
    F["l4l5"] = F["right_shoulder"] + F["left_shoulder"] + W["trunk"]
    M["l4l5"] = np.cross(C["trunk"] - l4, W["trunk"])
    for side in SIDES:
        M["l4l5"] = M["l4l5"] + M[f"{side}_shoulder"] + np.cross(P[f"{side}_shoulder"] - l4, F[f"{side}_shoulder"])
    F["l5s1"] = F["l4l5"]
    M["l5s1"] = M["l4l5"] + np.cross(l4 - l5, F["l4l5"])
    F["hip_center"] = F["l5s1"] + W["pelvis"]
    M["hip_center"] = M["l5s1"] + np.cross(l5 - hc, F["l5s1"]) + np.cross(C["pelvis"] - hc, W["pelvis"])

    # Whole body: weights and hand loads about the origin.
    external = [(C[k], W[k]) for k in W] + [(P[f"{s}_hand"], hand_force_n[s]) for s in SIDES]
    origin = np.zeros_like(hc)
    total_F, total_M = _about(origin, external)
    R = -total_F
    bw = bodies.body_weight_n
    lifted = R[:, 2] < K.LIFT_OFF_FRACTION_BW * bw
    with np.errstate(divide="ignore", invalid="ignore"):
        Rz = np.where(lifted, np.nan, R[:, 2])
        cop = np.stack([total_M[:, 1] / Rz, -total_M[:, 0] / Rz], axis=-1)
    Tz = -(total_M[:, 2] + cop[:, 0] * R[:, 1] - cop[:, 1] * R[:, 0])

    # Split between the feet (§5): project the COP on the ankle-to-ankle segment.
    A_R, A_L = P["right_ankle"][:, :2], P["left_ankle"][:, :2]
    d = A_R - A_L
    with np.errstate(invalid="ignore"):
        f_R = np.clip(np.einsum("ij,ij->i", cop - A_L, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    f_R = np.where(support == "right", 1.0, np.where(support == "left", 0.0, f_R))
    share = {"right": f_R, "left": 1.0 - f_R}
    delta = cop - (f_R[:, None] * A_R + (1.0 - f_R)[:, None] * A_L)
    foot_point = {"right": A_R + delta, "left": A_L + delta}
    zeros = np.zeros_like(f_R)

    # Legs, from each foot upward; the load is minus the chain below (foot + its reaction).
    grf_items: list[tuple[np.ndarray, np.ndarray]] = []
    free_moments = []
    for side in SIDES:
        fp = np.column_stack([foot_point[side], zeros])
        Rf = share[side][:, None] * R
        Tf = (share[side] * Tz)[:, None] * Z
        grf_items.append((fp, Rf))
        free_moments.append(Tf)
        below: list[tuple[np.ndarray, np.ndarray]] = [(fp, Rf), (C[f"{side}_foot"], W[f"{side}_foot"])]
        extra = Tf
        for joint, seg in (("ankle", "lower_leg"), ("knee", "upper_leg"), ("hip", None)):
            J = P[f"{side}_{joint}"]
            Fb, Mb = _about(J, below)
            F[f"{side}_{joint}"] = -Fb
            M[f"{side}_{joint}"] = -(Mb + extra)
            if seg is not None:
                below.append((C[f"{side}_{seg}"], W[f"{side}_{seg}"]))

    # §10 audit. Whole body: weights, hand loads, both reactions and free moments.
    wb_F, wb_M = _about(origin, external + grf_items)
    wb_M = wb_M + free_moments[0] + free_moments[1]
    # The pelvis junction: the hip-centre load from above against both hips from below.
    jF = F["hip_center"] - F["right_hip"] - F["left_hip"]
    jM = M["hip_center"] - sum(M[f"{s}_hip"] + np.cross(P[f"{s}_hip"] - hc, F[f"{s}_hip"]) for s in SIDES)
    # Each upper joint's accumulated load against a direct sum over everything beyond it.
    beyond: dict[str, list[str]] = {}
    for side in SIDES:
        beyond[f"{side}_hand"] = [f"{side}_load"]
        beyond[f"{side}_elbow"] = [f"{side}_load", f"{side}_hand_forearm"]
        beyond[f"{side}_shoulder"] = [*beyond[f"{side}_elbow"], f"{side}_upper_arm"]
    upper = ["trunk", *beyond["right_shoulder"], *beyond["left_shoulder"]]
    beyond["l4l5"] = beyond["l5s1"] = upper
    beyond["hip_center"] = [*upper, "pelvis"]
    source = {k: (C[k], W[k]) for k in W} | {f"{s}_load": (P[f"{s}_hand"], hand_force_n[s]) for s in SIDES}
    res_F = [np.linalg.norm(wb_F, axis=-1), np.linalg.norm(jF, axis=-1)]
    res_M = [np.linalg.norm(wb_M, axis=-1), np.linalg.norm(jM, axis=-1)]
    for joint, names in beyond.items():
        dF, dM = _about(P[joint], [source[k] for k in names])
        res_F.append(np.linalg.norm(F[joint] - dF, axis=-1))
        res_M.append(np.linalg.norm(M[joint] - dM, axis=-1))

    body_w = [W[k] for k in W]
    cog = sum(C[k] * w[:, 2:3] for k, w in W.items()) / sum(w[:, 2:3] for w in body_w)
    return Statics(
        force_n=F,
        moment_nm=M,
        reaction_n=R,
        cop_m=cop,
        free_moment_nm=Tz,
        share_right=f_R,
        foot_point_m=foot_point,
        cog_m=cog,
        lifted=lifted,
        max_force_residual_n=np.max(res_F, axis=0),
        max_moment_residual_nm=np.max(res_M, axis=0),
    )
