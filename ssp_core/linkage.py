"""MODEL.md §4: the link model's points, for a batch (arrays of shape (n, 3), metres)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .anthropometry import Bodies, com_fraction
from .data import constants as K
from .posture import LEFT, RIGHT, leg_direction, limb_direction, trunk_axes
from .vec import norm, vec3

SIDES = ("right", "left")


@dataclass(frozen=True, slots=True)
class PostureArrays:
    """Posture angles of a batch (degrees, shape (n,)); sides keyed "right" / "left"."""

    flexion_deg: np.ndarray
    bend_deg: np.ndarray
    rotation_deg: np.ndarray
    upper_arm_vertical_deg: dict[str, np.ndarray]
    upper_arm_horizontal_deg: dict[str, np.ndarray]
    forearm_vertical_deg: dict[str, np.ndarray]
    forearm_horizontal_deg: dict[str, np.ndarray]
    upper_leg_deg: dict[str, np.ndarray]
    lower_leg_deg: dict[str, np.ndarray]


@dataclass(frozen=True, slots=True)
class Linkage:
    """Joint points and centres of mass (global frame, origin of §1), plus the frames used."""

    points: dict[str, np.ndarray]  # joint name -> (n, 3)
    coms: dict[str, np.ndarray]  # segment name -> (n, 3)
    trunk_axis: np.ndarray  # t, (n, 3)
    shoulder_line: np.ndarray  # l, (n, 3)
    upper_arm_dir: dict[str, np.ndarray]
    forearm_dir: dict[str, np.ndarray]
    pelvic_rotation_deg: np.ndarray  # rho, (n,)
    foot_half_length_m: np.ndarray  # (n,) half of heel-to-toe
    foot_half_width_m: np.ndarray


def pelvic_rotation_deg(flexion_deg: np.ndarray) -> np.ndarray:
    """rho = 2/3 max(0, (90 - f) - 27) (Freivalds et al. 1984)."""
    phi = 90.0 - flexion_deg
    return K.PELVIS_ROTATION_PER_FLEXION * np.maximum(0.0, phi - K.PELVIS_FREE_FLEXION_DEG)


def build(bodies: Bodies, p: PostureArrays) -> Linkage:
    n = bodies.stature_m.shape[0]
    t, line = trunk_axes(p.flexion_deg, p.bend_deg, p.rotation_deg)
    rho = pelvic_rotation_deg(p.flexion_deg)
    rr = np.radians(rho)

    hip_center = np.zeros((n, 3))
    l5s1 = hip_center + bodies.length_m("pelvis")[:, None] * vec3(0.0, np.sin(rr), np.cos(rr))
    shoulder_center = hip_center + bodies.dimension_m("trunk_axis")[:, None] * t
    half_shoulders = 0.5 * bodies.dimension_m("shoulder_width")[:, None] * line
    along = shoulder_center - l5s1
    along /= norm(along)[:, None]
    l4l5 = l5s1 + bodies.dimension_m("l4l5_above_l5s1")[:, None] * along

    pts: dict[str, np.ndarray] = {
        "hip_center": hip_center,
        "l5s1": l5s1,
        "l4l5": l4l5,
        "shoulder_center": shoulder_center,
    }
    upper_dir, fore_dir = {}, {}
    half_hips = 0.5 * bodies.dimension_m("hip_width")
    for side, sign in (("right", RIGHT), ("left", LEFT)):
        shoulder = shoulder_center + sign * half_shoulders
        upper_dir[side] = limb_direction(
            p.upper_arm_vertical_deg[side], p.upper_arm_horizontal_deg[side], sign
        )
        fore_dir[side] = limb_direction(
            p.forearm_vertical_deg[side], p.forearm_horizontal_deg[side], sign
        )
        elbow = shoulder + bodies.length_m("upper_arm")[:, None] * upper_dir[side]
        grip = elbow + bodies.length_m("hand_forearm")[:, None] * fore_dir[side]
        hip = hip_center + vec3(sign * half_hips, 0.0, 0.0)
        knee = hip - bodies.length_m("upper_leg")[:, None] * leg_direction(p.upper_leg_deg[side])
        ankle = knee - bodies.length_m("lower_leg")[:, None] * leg_direction(p.lower_leg_deg[side])
        pts.update(
            {
                f"{side}_shoulder": shoulder,
                f"{side}_elbow": elbow,
                f"{side}_hand": grip,
                f"{side}_hip": hip,
                f"{side}_knee": knee,
                f"{side}_ankle": ankle,
            }
        )

    # §4.5: floor under the lower ankle, origin midway between the ankles' projections.
    ankle_h = bodies.dimension_m("ankle_height")
    floor_z = np.minimum(pts["right_ankle"][:, 2], pts["left_ankle"][:, 2]) - ankle_h
    mid = 0.5 * (pts["right_ankle"] + pts["left_ankle"])
    shift = vec3(mid[:, 0], mid[:, 1], floor_z)
    for k in pts:
        pts[k] = pts[k] - shift

    heel = bodies.dimension_m("heel_behind_ankle")
    toe = bodies.dimension_m("toe_in_front_of_ankle")
    coms: dict[str, np.ndarray] = {}
    for side in SIDES:
        sh, el, gr = pts[f"{side}_shoulder"], pts[f"{side}_elbow"], pts[f"{side}_hand"]
        hp, kn, an = pts[f"{side}_hip"], pts[f"{side}_knee"], pts[f"{side}_ankle"]
        coms[f"{side}_hand_forearm"] = el + com_fraction("hand_forearm") * (gr - el)
        coms[f"{side}_upper_arm"] = sh + com_fraction("upper_arm") * (el - sh)
        coms[f"{side}_upper_leg"] = hp + com_fraction("upper_leg") * (kn - hp)
        coms[f"{side}_lower_leg"] = kn + com_fraction("lower_leg") * (an - kn)
        # the foot's weight acts at its rectangle's centre, at its own sole height
        coms[f"{side}_foot"] = an + vec3(0.0, 0.5 * (toe - heel), -ankle_h)
    coms["trunk"] = pts["l5s1"] + com_fraction("trunk") * (pts["shoulder_center"] - pts["l5s1"])
    coms["pelvis"] = pts["hip_center"] + com_fraction("pelvis") * (pts["l5s1"] - pts["hip_center"])
    return Linkage(
        points=pts,
        coms=coms,
        trunk_axis=t,
        shoulder_line=line,
        upper_arm_dir=upper_dir,
        forearm_dir=fore_dir,
        pelvic_rotation_deg=rho,
        foot_half_length_m=0.5 * (toe + heel),
        foot_half_width_m=0.5 * bodies.dimension_m("foot_breadth"),
    )
