"""docs/model.md §5 and §10: static equilibrium of the link model, and its audit, for a batch.

The body is a set of *items* — each segment's weight at its centre of mass, each hand
load at its grip, each foot's share of the ground reaction (with its free moment). A
joint's load (§1) is the resultant of the items beyond it: the hand side for the arms
and trunk; minus the leg chain below (foot and its reaction) for a hip, knee or ankle.
Writing that as an incidence matrix (joints x items) makes every joint load one matrix
product over the batch. The audit (§10) checks the equilibrium of the whole body and of
every segment as a free body, from the reported joint loads.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .anthropometry import LINKS, Bodies
from .data import constants as K
from .linkage import ANKLES, HANDS, JOINTS, SEGMENT_LINKS, SEGMENTS, SIDES, Linkage
from .vec import cross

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
_, _B, _A = _free_bodies()
# The audit's incidence on (reported joint loads, items) side by side, with a last row
# for the whole body (every item, no joint).
_AUDIT = np.vstack([np.hstack([_B, _A]), np.r_[np.zeros(len(JOINTS)), np.ones(len(ITEMS))]])
_N_J, _N_SEG, _N_KNOWN = len(JOINTS), len(SEGMENTS), len(SEGMENTS) + len(LOADS)
_LOAD_ITEMS = slice(_N_SEG, _N_KNOWN)
_REACTION_ITEMS = slice(_N_KNOWN, len(ITEMS))
_COP_SIGN = np.array([1.0, -1.0])
#: each segment's weight per body weight (docs/model.md §2), in SEGMENTS order
WEIGHT_FRACTION = np.array([LINKS[link]["weight_per_body_weight"] for link in SEGMENT_LINKS])


class Statics(NamedTuple):
    force_n: np.ndarray  # (n, joints, 3), order JOINTS
    moment_nm: np.ndarray  # (n, joints, 3), about each joint
    reaction_n: np.ndarray  # total ground reaction (n, 3)
    cop_m: np.ndarray  # centre of pressure (n, 2)
    free_moment_nm: np.ndarray  # T_z (n,)
    share: np.ndarray  # (n, 2): f_R, f_L = 1 - f_R
    foot_point_m: np.ndarray  # (n, 2 sides, 2): where each foot's reaction acts
    cog_m: np.ndarray  # centre of gravity of the body weights (n, 3)
    lifted: np.ndarray  # (n,) bool: R_z < 0.05 BW
    max_force_residual_n: np.ndarray  # (n,)
    max_moment_residual_nm: np.ndarray  # (n,)

    def joint(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(F, M) of one joint, each (n, 3)."""
        j = _J[name]
        return self.force_n[:, j], self.moment_nm[:, j]


def solve(
    bodies: Bodies,
    link: Linkage,
    hand_force_n: np.ndarray,
    forced_share_right: np.ndarray,
    segment_force_n: np.ndarray | None = None,
    segment_moment_nm: np.ndarray | None = None,
) -> Statics:
    """Every joint load, the ground reaction and its split, and the equilibrium audit.

    ``hand_force_n`` is the force on each hand (n, 2 sides, 3). ``forced_share_right``
    is the right foot's share of the reaction when one foot carries it all (1 or 0),
    NaN when both feet stand and the share follows from the centre of pressure.

    ``segment_force_n`` and ``segment_moment_nm`` (n, SEGMENTS, 3), if given, are loads
    added to each segment beside its weight (a motion's inertial loads, docs/model.md
    §14.4): a force (N) at its centre of mass and a pure moment (N·m). A segment's pure
    moment rides in its item's moment about the origin, so it enters every joint whose
    far side holds the segment, the whole-body moment that places the COP, and the audit.
    """
    n = bodies.stature_m.shape[0]
    P = link.points
    bw = bodies.body_weight_n
    weight = bw[:, None] * WEIGHT_FRACTION
    # X holds the reported joint loads, then the items; the audit reads all of it at once.
    # Each row is a force and its moment about the origin.
    X = np.zeros((n, _N_J + len(ITEMS), 6))
    F = X[:, _N_J:]
    r = np.empty((n, len(ITEMS), 3))  # where each item acts
    r[:, :_N_SEG] = link.coms
    F[:, :_N_SEG, 2] = -weight
    if segment_force_n is not None:
        F[:, :_N_SEG, :3] += segment_force_n
    r[:, _LOAD_ITEMS] = P[:, HANDS]
    F[:, _LOAD_ITEMS, :3] = hand_force_n

    # Whole body (§5): the reaction balances the weights and hand loads about the origin.
    known = slice(0, _N_KNOWN)
    F[:, known, 3:] = cross(r[:, known], F[:, known, :3])
    if segment_moment_nm is not None:
        F[:, :_N_SEG, 3:] += segment_moment_nm
    total = F[:, known].sum(axis=1)
    R, total_M = -total[:, :3], total[:, 3:]
    lifted = R[:, 2] < K.LIFT_OFF_FRACTION_BW * bw
    Rz = np.where(lifted, np.nan, R[:, 2])
    cop = total_M[:, 1::-1] * _COP_SIGN / Rz[:, None]  # (M_y, -M_x) / R_z
    Tz = -(total_M[:, 2] + cop[:, 0] * R[:, 1] - cop[:, 1] * R[:, 0])

    # Split between the feet: project the COP on the ankle-to-ankle segment.
    A = P[:, ANKLES, :2]  # (n, right / left, 2)
    A_R, A_L = A[:, 0], A[:, 1]
    d = A_R - A_L
    f_R = np.minimum(np.maximum(((cop - A_L) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0), 1.0)
    f_R = np.where(np.isnan(forced_share_right), f_R, forced_share_right)
    share = np.empty((n, 2))
    share[:, 0] = f_R
    share[:, 1] = 1.0 - f_R
    foot_point = A + (cop - (share[:, :1] * A_R + share[:, 1:] * A_L))[:, None, :]
    reaction = F[:, _REACTION_ITEMS]
    r[:, _REACTION_ITEMS, :2] = foot_point
    r[:, _REACTION_ITEMS, 2] = 0.0
    reaction[:, :, :3] = share[:, :, None] * R[:, None, :]
    reaction[:, :, 3:] = cross(r[:, _REACTION_ITEMS], reaction[:, :, :3])
    reaction[:, :, 5] += share * Tz[:, None]  # each foot's share of the free moment

    # Joint loads: resultants of the items beyond each joint, moved to the joint.
    joints_P = P[:, :_N_J]
    JL = BEYOND @ F  # (n, joints, force and moment about the origin)
    FJ = JL[:, :, :3]
    arm = cross(joints_P, FJ)
    MJ = JL[:, :, 3:] - arm

    # Audit (§10): every segment as a free body and the whole body, from the reported loads.
    X[:, :_N_J, :3] = FJ
    X[:, :_N_J, 3:] = MJ + arm
    body = (_AUDIT @ X).reshape(n, -1, 2, 3)  # (n, bodies, force / moment, 3)
    res = np.sqrt((body * body).sum(axis=3)).max(axis=1)  # (n, force / moment)

    cog = (weight[:, None, :] @ r[:, :_N_SEG])[:, 0] / weight.sum(axis=1)[:, None]
    return Statics(
        force_n=FJ,
        moment_nm=MJ,
        reaction_n=R,
        cop_m=cop,
        free_moment_nm=Tz,
        share=share,
        foot_point_m=foot_point,
        cog_m=cog,
        lifted=lifted,
        max_force_residual_n=res[:, 0],
        max_moment_residual_nm=res[:, 1],
    )
