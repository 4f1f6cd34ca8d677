"""docs/model.md §4: the link model's points, for a batch (arrays of shape (n, points, 3), metres).

Every point is the hip centre plus a sum of link vectors (a length times a unit vector):
the elbow is the shoulder centre, half the shoulder line and the upper arm; the ankle
is the hip, less the thigh and the shank. So the points are one constant incidence
matrix (points x link vectors) applied to the batch's link vectors, and the centres of
mass one constant matrix applied to the points: a few array operations for any batch,
which is what makes a single task cheap.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .anthropometry import DIMS, LINKS, Bodies
from .data import constants as K
from .posture import LEFT, RIGHT, SIDES, trunk_axes
from .vec import norm

#: the joints reported, in order; the link model's points are these and the shoulder centre
JOINTS = (
    "right_hand", "right_elbow", "right_shoulder",
    "left_hand", "left_elbow", "left_shoulder",
    "l4l5", "l5s1", "hip_center",
    "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle",
)  # fmt: skip
POINTS = (*JOINTS, "shoulder_center")
POINT = {name: k for k, name in enumerate(POINTS)}


def pair(first: int, second: int) -> slice:
    """A slice picking indices ``first`` and ``second`` (basic slicing makes a view, which
    costs a tenth of a fancy index on a single task's arrays)."""
    return slice(first, second + 1, second - first)


#: (right, left) pairs of points
HANDS = pair(POINT["right_hand"], POINT["left_hand"])
ANKLES = pair(POINT["right_ankle"], POINT["left_ankle"])

#: arm segments in the columns of PostureArrays.arm_*_deg
ARM_SEGMENTS = ("right_upper_arm", "right_forearm", "left_upper_arm", "left_forearm")
#: leg angles in the columns of PostureArrays.leg_deg
LEG_SEGMENTS = ("right_upper_leg", "right_lower_leg", "left_upper_leg", "left_lower_leg")

#: segments with weight, in the order of Linkage.coms
_LIMBS = ("hand_forearm", "upper_arm", "upper_leg", "lower_leg", "foot")
SEGMENTS = (*(f"{s}_{limb}" for s in SIDES for limb in _LIMBS), "trunk", "pelvis")
#: each segment's row of the segment table
SEGMENT_LINKS = tuple(seg.split("_", 1)[1] if seg.startswith(SIDES) else seg for seg in SEGMENTS)


class PostureArrays(NamedTuple):
    """The posture of a batch: ``trunk_deg`` (n, 3) flexion, lateral bend, axial rotation,
    with their sines and cosines; ``arm_dir`` (n, 4, 3) the arm segments' unit vectors
    (posture.limb_direction) in ARM_SEGMENTS order; ``leg_deg`` (n, 4) in LEG_SEGMENTS
    order and ``leg_dir`` (n, 4, 3) their unit vectors (posture.leg_direction)."""

    trunk_deg: np.ndarray
    trunk_sin: np.ndarray
    trunk_cos: np.ndarray
    arm_dir: np.ndarray
    leg_deg: np.ndarray
    leg_dir: np.ndarray

    @property
    def flexion_deg(self) -> np.ndarray:
        return self.trunk_deg[:, 0]


# -- the link vectors and their incidence ---------------------------------------------------
# Link vectors, each a unit vector per task times a length per stature:
_VECTORS = (
    ("pelvis", LINKS["pelvis"]["length_per_stature"]),  # hip centre -> L5/S1
    ("trunk", DIMS["trunk_axis"]),  # hip centre -> shoulder centre (the trunk axis t)
    ("lumbar", DIMS["l4l5_above_l5s1"]),  # L5/S1 -> L4/L5, along L5/S1 -> shoulder centre
    ("half_shoulders", 0.5 * DIMS["shoulder_width"]),  # shoulder centre -> right shoulder
    ("right_upper_arm", LINKS["upper_arm"]["length_per_stature"]),  # shoulder -> elbow
    ("right_forearm", LINKS["hand_forearm"]["length_per_stature"]),  # elbow -> grip
    ("left_upper_arm", LINKS["upper_arm"]["length_per_stature"]),
    ("left_forearm", LINKS["hand_forearm"]["length_per_stature"]),
    ("half_hips", 0.5 * DIMS["hip_width"]),  # hip centre -> right hip, along +X
    # knee -> hip and ankle -> knee: the leg angles give distal -> proximal directions
    *((seg, LINKS[seg.split("_", 1)[1]]["length_per_stature"]) for seg in LEG_SEGMENTS),
)
_V = {name: k for k, name in enumerate(v[0] for v in _VECTORS)}
_LENGTH_PER_STATURE = np.array([v[1] for v in _VECTORS])


def _incidence() -> np.ndarray:
    """(points x link vectors): each point as the hip centre plus signed link vectors."""
    paths: dict[str, dict[str, float]] = {
        "hip_center": {},
        "l5s1": {"pelvis": 1},
        "l4l5": {"pelvis": 1, "lumbar": 1},
        "shoulder_center": {"trunk": 1},
    }
    for side, sign in (("right", RIGHT), ("left", LEFT)):
        shoulder = {"trunk": 1, "half_shoulders": sign}
        elbow = {**shoulder, f"{side}_upper_arm": 1}
        paths[f"{side}_shoulder"] = shoulder
        paths[f"{side}_elbow"] = elbow
        paths[f"{side}_hand"] = {**elbow, f"{side}_forearm": 1}
        hip = {"half_hips": sign}
        knee = {**hip, f"{side}_upper_leg": -1}  # leg vectors point distal -> proximal
        paths[f"{side}_hip"] = hip
        paths[f"{side}_knee"] = knee
        paths[f"{side}_ankle"] = {**knee, f"{side}_lower_leg": -1}
    S = np.zeros((len(POINTS), len(_VECTORS)))
    for point, path in paths.items():
        for vec, sign in path.items():
            S[POINT[point], _V[vec]] = sign
    return S


def _com_matrix() -> np.ndarray:
    """(segments x points): each centre of mass on its link, at its fraction from the
    proximal end (docs/model.md §2); a foot's centre is placed from its ankle afterwards."""
    ends = {
        "hand_forearm": ("elbow", "hand"),
        "upper_arm": ("shoulder", "elbow"),
        "upper_leg": ("hip", "knee"),
        "lower_leg": ("knee", "ankle"),
        "foot": ("ankle", "ankle"),
    }
    C = np.zeros((len(SEGMENTS), len(POINTS)))
    for k, (seg, link) in enumerate(zip(SEGMENTS, SEGMENT_LINKS, strict=True)):
        if link in ends:
            side = seg.split("_", 1)[0]
            near, far = (f"{side}_{e}" for e in ends[link])
        else:
            near, far = {"trunk": ("l5s1", "shoulder_center"), "pelvis": ("hip_center", "l5s1")}[
                link
            ]
        c = LINKS[link]["com_fraction"] or 0.0
        C[k, POINT[near]] += 1.0 - c
        C[k, POINT[far]] += c
    return C


INCIDENCE = _incidence()
COM_MATRIX = _com_matrix()
_FEET = pair(SEGMENTS.index("right_foot"), SEGMENTS.index("left_foot"))
# the foot's weight acts at its rectangle's centre, at its own sole height (per stature)
_FOOT_OFFSET = np.array(
    [0.0, 0.5 * (DIMS["toe_in_front_of_ankle"] - DIMS["heel_behind_ankle"]), -DIMS["ankle_height"]]
)


class Linkage(NamedTuple):
    """Joint points and centres of mass (global frame, origin of §1), plus the frames used."""

    points: np.ndarray  # (n, POINTS, 3)
    coms: np.ndarray  # (n, SEGMENTS, 3)
    trunk_axis: np.ndarray  # t, (n, 3)
    shoulder_line: np.ndarray  # l, (n, 3)
    pelvic_rotation_deg: np.ndarray  # rho, (n,)
    # the L5/S1 disc (docs/model.md §6), for the back model and the torso's strength
    disc_tilt_rad: np.ndarray  # beta = 40 deg + rho, (n,)
    disc_compression_axis: np.ndarray  # n = (0, sin beta, cos beta), (n, 3)
    disc_shear_axis: np.ndarray  # s = (0, cos beta, -sin beta), (n, 3)

    def point(self, name: str) -> np.ndarray:
        """One point of every task, (n, 3)."""
        return self.points[:, POINT[name]]


def smooth_ramp(x: np.ndarray, half_width: float) -> np.ndarray:
    """g_w(x): 0 for x <= -w, (x + w)^2 / (4w) for |x| < w, x for x >= w (C1 max(0, x))."""
    x = np.asarray(x, dtype=float)
    w = half_width
    inner = (x + w) ** 2 / (4.0 * w)
    return np.where(x >= w, x, np.where(x <= -w, 0.0, inner))


def pelvic_rotation_deg(flexion_deg: np.ndarray) -> np.ndarray:
    """rho = 2/3 g_w((90 - f) - 27), w = 3 deg: Freivalds et al.'s 2/3 max(0, .) with its kink
    rounded (docs/model.md §4 step 1, the project's deviation)."""
    phi = 90.0 - np.asarray(flexion_deg, dtype=float)
    return K.PELVIS_ROTATION_PER_FLEXION * smooth_ramp(
        phi - K.PELVIS_FREE_FLEXION_DEG, K.PELVIS_BLEND_HALF_WIDTH_DEG
    )


def disc_axes(pelvic_rotation_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The L5/S1 disc's tilt beta = 40 deg + rho (radians, (n,)), its compression axis n
    and anterior shear axis s (docs/model.md §6), each (n, 3), from the pelvic rotation
    rho (degrees)."""
    beta = np.radians(K.DISC_TILT_STANDING_DEG + pelvic_rotation_deg)
    sb, cb = np.sin(beta), np.cos(beta)
    axes = np.zeros((2, *beta.shape, 3))  # n = (0, sin, cos), s = (0, cos, -sin)
    axes[0, ..., 1] = axes[1, ..., 2] = sb
    axes[0, ..., 2] = axes[1, ..., 1] = cb
    axes[1, ..., 2] *= -1.0
    return beta, axes[0], axes[1]


def build(bodies: Bodies, p: PostureArrays) -> Linkage:
    n = bodies.stature_m.shape[0]
    H = bodies.stature_m
    t, line = trunk_axes(p.trunk_sin, p.trunk_cos)
    rho = pelvic_rotation_deg(p.flexion_deg)
    rr = np.radians(rho)

    unit = np.zeros((n, len(_VECTORS), 3))
    unit[:, _V["pelvis"], 1] = np.sin(rr)
    unit[:, _V["pelvis"], 2] = np.cos(rr)
    unit[:, _V["trunk"]] = t
    # L4/L5 lies on the line from L5/S1 to the shoulder centre
    along = DIMS["trunk_axis"] * t - LINKS["pelvis"]["length_per_stature"] * unit[:, 0]
    unit[:, _V["lumbar"]] = along / norm(along)[:, None]
    unit[:, _V["half_shoulders"]] = line
    unit[:, _V["right_upper_arm"] : _V["left_forearm"] + 1] = p.arm_dir
    unit[:, _V["half_hips"], 0] = 1.0
    unit[:, _V["right_upper_leg"] :] = p.leg_dir
    unit *= (H[:, None] * _LENGTH_PER_STATURE)[:, :, None]
    pts = INCIDENCE @ unit  # (n, points, 3)

    # §4.5: floor under the lower ankle, origin midway between the ankles' projections.
    ankles = pts[:, ANKLES]
    shift = np.empty((n, 1, 3))
    shift[:, 0, :2] = 0.5 * (ankles[:, 0, :2] + ankles[:, 1, :2])
    shift[:, 0, 2] = np.minimum(ankles[:, 0, 2], ankles[:, 1, 2]) - DIMS["ankle_height"] * H
    pts -= shift

    coms = COM_MATRIX @ pts
    coms[:, _FEET] += (H[:, None] * _FOOT_OFFSET)[:, None, :]
    beta, disc_n, disc_s = disc_axes(rho)
    return Linkage(
        points=pts,
        coms=coms,
        trunk_axis=t,
        shoulder_line=line,
        pelvic_rotation_deg=rho,
        disc_tilt_rad=beta,
        disc_compression_axis=disc_n,
        disc_shear_axis=disc_s,
    )
