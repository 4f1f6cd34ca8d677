"""MODEL.md §5 and §10: static equilibrium of the link model, and its audit, for a batch.

The body is a set of *items* — each segment's weight at its centre of mass, each hand
load at its grip, each foot's share of the ground reaction (with its free moment). A
joint's load (§1) is the resultant of the items beyond it: the hand side for the arms
and trunk; minus the leg chain below (foot and its reaction) for a hip, knee or ankle.
Writing that as an incidence matrix (joints x items) makes every joint load one matrix
product over the batch. The audit (§10) checks the equilibrium of the whole body and of
every segment as a free body, from the reported joint loads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .anthropometry import Bodies
from .data import constants as K
from .linkage import SIDES, Linkage
from .vec import cross, dot

#: the order in which joints are reported
JOINTS = (
    "right_hand", "right_elbow", "right_shoulder",
    "left_hand", "left_elbow", "left_shoulder",
    "l4l5", "l5s1", "hip_center",
    "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle",
)  # fmt: skip

_LIMBS = ("hand_forearm", "upper_arm", "upper_leg", "lower_leg", "foot")
#: segments with weight, keyed as the linkage's centres of mass and the segment table
SEGMENTS = (*(f"{s}_{limb}" for s in SIDES for limb in _LIMBS), "trunk", "pelvis")
_SEGMENT_LINKS = tuple(seg.split("_", 1)[1] if seg.startswith(SIDES) else seg for seg in SEGMENTS)
LOADS = ("right_load", "left_load")
REACTIONS = ("right_reaction", "left_reaction")
ITEMS = (*SEGMENTS, *LOADS, *REACTIONS)
_I = {name: k for k, name in enumerate(ITEMS)}
_J = {name: j for j, name in enumerate(JOINTS)}


def _beyond() -> np.ndarray:
    """Incidence (joints x items): +1 for items beyond a joint, -1 for a leg chain below it."""
    S = np.zeros((len(JOINTS), len(ITEMS)))
    upper: list[str] = ["trunk"]
    for s in SIDES:
        arm = [f"{s}_load"]
        for joint, seg in (("hand", None), ("elbow", "hand_forearm"), ("shoulder", "upper_arm")):
            if seg:
                arm.append(f"{s}_{seg}")
            S[_J[f"{s}_{joint}"], [_I[k] for k in arm]] = 1.0
        upper += arm
        leg = [f"{s}_reaction", f"{s}_foot"]
        for joint, seg in (("ankle", None), ("knee", "lower_leg"), ("hip", "upper_leg")):
            if seg:
                leg.append(f"{s}_{seg}")
            S[_J[f"{s}_{joint}"], [_I[k] for k in leg]] = -1.0
    for joint, extra in (("l4l5", []), ("l5s1", []), ("hip_center", ["pelvis"])):
        S[_J[joint], [_I[k] for k in upper + extra]] = 1.0
    return S


def _free_bodies() -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Each segment as a free body: (names, joints incidence, items incidence).

    At a joint the far part acts on the near part with +load; the near part on the far
    part with -load. So a body gets +load at the joints where it is the near part and
    -load where it is the far part, plus its own items.
    """
    bodies: list[tuple[str, dict[str, float], list[str]]] = []
    for s in SIDES:
        bodies += [
            (f"{s}_forearm", {f"{s}_hand": 1, f"{s}_elbow": -1}, [f"{s}_hand_forearm"]),
            (f"{s}_upper_arm", {f"{s}_elbow": 1, f"{s}_shoulder": -1}, [f"{s}_upper_arm"]),
            (f"{s}_thigh", {f"{s}_hip": 1, f"{s}_knee": -1}, [f"{s}_upper_leg"]),
            (f"{s}_shank", {f"{s}_knee": 1, f"{s}_ankle": -1}, [f"{s}_lower_leg"]),
            (f"{s}_foot", {f"{s}_ankle": 1}, [f"{s}_foot", f"{s}_reaction"]),
        ]
    bodies += [
        ("trunk", {"right_shoulder": 1, "left_shoulder": 1, "l4l5": -1}, ["trunk"]),
        ("lumbar", {"l4l5": 1, "l5s1": -1}, []),
        ("pelvis", {"l5s1": 1, "hip_center": -1}, ["pelvis"]),
        ("hips", {"hip_center": 1, "right_hip": -1, "left_hip": -1}, []),
    ]
    B = np.zeros((len(bodies), len(JOINTS)))
    A = np.zeros((len(bodies), len(ITEMS)))
    for b, (_, joints, items) in enumerate(bodies):
        for j, sign in joints.items():
            B[b, _J[j]] = sign
        A[b, [_I[k] for k in items]] = 1.0
    # hand loads act on the hands, which are the forearms' far ends: the hand "joint"
    # load is the hand load itself, so each forearm also carries its load item through
    # the hand joint; nothing more is needed.
    return tuple(b[0] for b in bodies), B, A


BEYOND = _beyond()
FREE_BODIES, _B, _A = _free_bodies()


@dataclass(frozen=True, slots=True)
class Statics:
    force_n: np.ndarray  # (n, joints, 3), order JOINTS
    moment_nm: np.ndarray  # (n, joints, 3), about each joint
    reaction_n: np.ndarray  # total ground reaction (n, 3)
    cop_m: np.ndarray  # centre of pressure (n, 2)
    free_moment_nm: np.ndarray  # T_z (n,)
    share_right: np.ndarray  # f_R (n,)
    foot_point_m: dict[str, np.ndarray]  # side -> (n, 2), where that foot's reaction acts
    cog_m: np.ndarray  # centre of gravity of the body weights (n, 3)
    lifted: np.ndarray  # (n,) bool: R_z < 0.05 BW
    max_force_residual_n: np.ndarray  # (n,)
    max_moment_residual_nm: np.ndarray  # (n,)

    def joint(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(F, M) of one joint, each (n, 3)."""
        j = _J[name]
        return self.force_n[:, j], self.moment_nm[:, j]


def solve(
    bodies: Bodies, link: Linkage, hand_force_n: dict[str, np.ndarray], support: np.ndarray
) -> Statics:
    """Every joint load, the ground reaction and its split, and the equilibrium audit.

    ``hand_force_n`` maps a side to the force on that hand (n, 3); ``support`` holds
    "both", "right" or "left" per task.
    """
    n = bodies.stature_m.shape[0]
    P = link.points
    weight = np.stack([bodies.weight_n(link) for link in _SEGMENT_LINKS], axis=1)
    r = np.empty((n, len(ITEMS), 3))
    F = np.zeros((n, len(ITEMS), 3))
    tau = np.zeros((n, len(ITEMS), 3))
    for k, seg in enumerate(SEGMENTS):
        r[:, k] = link.coms[seg]
    F[:, : len(SEGMENTS), 2] = -weight
    for s in SIDES:
        r[:, _I[f"{s}_load"]] = P[f"{s}_hand"]
        F[:, _I[f"{s}_load"]] = hand_force_n[s]

    # Whole body (§5): the reaction balances the weights and hand loads about the origin.
    known = slice(0, len(SEGMENTS) + len(LOADS))
    total_F = F[:, known].sum(axis=1)
    total_M = cross(r[:, known], F[:, known]).sum(axis=1)
    R = -total_F
    lifted = R[:, 2] < K.LIFT_OFF_FRACTION_BW * bodies.body_weight_n
    Rz = np.where(lifted, np.nan, R[:, 2])
    cop = np.column_stack([total_M[:, 1] / Rz, -total_M[:, 0] / Rz])
    Tz = -(total_M[:, 2] + cop[:, 0] * R[:, 1] - cop[:, 1] * R[:, 0])

    # Split between the feet: project the COP on the ankle-to-ankle segment.
    A_R, A_L = P["right_ankle"][:, :2], P["left_ankle"][:, :2]
    d = A_R - A_L
    f_R = np.clip(((cop - A_L) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    f_R = np.where(support == "right", 1.0, np.where(support == "left", 0.0, f_R))
    share = {"right": f_R, "left": 1.0 - f_R}
    delta = cop - (f_R[:, None] * A_R + (1.0 - f_R)[:, None] * A_L)
    foot_point = {"right": A_R + delta, "left": A_L + delta}
    for s, A in (("right", A_R), ("left", A_L)):
        k = _I[f"{s}_reaction"]
        r[:, k, :2] = A + delta
        r[:, k, 2] = 0.0
        F[:, k] = share[s][:, None] * R
        tau[:, k, 2] = share[s] * Tz

    # Joint loads: resultants of the items beyond each joint.
    m_origin = cross(r, F) + tau  # each item's moment about the origin
    joints_P = np.stack([P[j] for j in JOINTS], axis=1)
    FJ = np.einsum("jk,nkc->njc", BEYOND, F)
    MJ = np.einsum("jk,nkc->njc", BEYOND, m_origin) - cross(joints_P, FJ)

    # Audit (§10): the whole body, and every segment as a free body, from the reported loads.
    MJ_origin = MJ + cross(joints_P, FJ)
    body_F = np.einsum("bj,njc->nbc", _B, FJ) + np.einsum("bk,nkc->nbc", _A, F)
    body_M = np.einsum("bj,njc->nbc", _B, MJ_origin) + np.einsum("bk,nkc->nbc", _A, m_origin)
    whole_F = F.sum(axis=1)
    whole_M = m_origin.sum(axis=1)
    res_F = np.maximum(np.sqrt((body_F**2).sum(axis=2)).max(axis=1), np.sqrt(dot(whole_F, whole_F)))
    res_M = np.maximum(np.sqrt((body_M**2).sum(axis=2)).max(axis=1), np.sqrt(dot(whole_M, whole_M)))

    w = weight.sum(axis=1)
    cog = np.einsum("nk,nkc->nc", weight, r[:, : len(SEGMENTS)]) / w[:, None]
    return Statics(
        force_n=FJ,
        moment_nm=MJ,
        reaction_n=R,
        cop_m=cop,
        free_moment_nm=Tz,
        share_right=f_R,
        foot_point_m=foot_point,
        cog_m=cog,
        lifted=lifted,
        max_force_residual_n=res_F,
        max_moment_residual_nm=res_M,
    )
