"""docs/model.md §3: the Michigan posture angles as unit vectors, and the posture warnings.

The directions take the sines and cosines of their angles (a batch's angles go through
one ``sin`` and one ``cos`` together) and return arrays of shape (..., 3) in the global
frame (+X right, +Y forward, +Z up); the warnings take the angles in degrees.
"""

from __future__ import annotations

import numpy as np

from .data import constants as K
from .vec import vec3

SIDES = ("right", "left")  # every per-side list of the model is in this order
RIGHT, LEFT = 1.0, -1.0


def trunk_axes(sin: np.ndarray, cos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(t, l): the trunk axis (hip centre -> shoulder centre) and the shoulder line (to the right).

    ``sin`` and ``cos`` hold the sines and cosines of flexion f, lateral bend b and axial
    rotation r, shape (n, 3). t = (sin b, cos b cos f, cos b sin f); l0 = X minus its t
    component, normalised, which is (cos b, -sin b cos f, -sin b sin f) (|X - (X.t) t| =
    cos b >= 0.5 within the limits); t x l0 = (0, sin f, -cos f); l = cos r l0 + sin r (t x l0).
    """
    sf, sb, sr = sin[:, 0], sin[:, 1], sin[:, 2]
    cf, cb, cr = cos[:, 0], cos[:, 1], cos[:, 2]
    t = vec3(sb, cb * cf, cb * sf)
    shoulder_line = vec3(cr * cb, sr * sf - cr * sb * cf, -(cr * sb * sf + sr * cf))
    return t, shoulder_line


def limb_direction(
    sin_e: np.ndarray,
    cos_e: np.ndarray,
    sin_a: np.ndarray,
    cos_a: np.ndarray,
    side: float | np.ndarray,
) -> np.ndarray:
    """An arm segment's unit vector from the sines and cosines of its vertical angle e and
    horizontal angle a: right (cos e cos a, cos e sin a, sin e); left mirrors x.

    A hand load's direction is the same formula with ``side`` RIGHT for both hands (its
    a is measured from +X on either side).
    """
    return vec3(side * cos_e * cos_a, cos_e * sin_a, sin_e)


def leg_direction(sin: np.ndarray, cos: np.ndarray) -> np.ndarray:
    """u(alpha) = (0, cos alpha, sin alpha): distal -> proximal, seen from the right."""
    return vec3(0.0, cos, sin)


WARNING_MESSAGES = {
    "elbow_angle_small": "the included elbow angle is under {:g} deg",
    "knee_flexion_large": "knee flexion (upper_leg_deg - lower_leg_deg) is over {:g} deg",
    "knee_hyperextended": "knee flexion (upper_leg_deg - lower_leg_deg) is under {:g} deg",
    "lateral_bend_large": "lateral bend is beyond ±{:g} deg",
    "axial_rotation_large": "axial rotation is beyond ±{:g} deg",
    "trunk_flexion_large": "trunk flexion is over {:g} deg (leaning far back)",
}


#: the warnings of §3, in the order of the columns of :func:`warning_flags`:
#: (code, JSON pointer of the field to look at, threshold)
WARNINGS: tuple[tuple[str, str, float], ...] = (
    *(
        row
        for side in SIDES
        for row in (
            ("elbow_angle_small", f"/posture/{side}/forearm", K.WARN_ELBOW_INCLUDED_MIN_DEG),
            ("knee_flexion_large", f"/posture/{side}/lower_leg_deg", K.WARN_KNEE_FLEXION_MAX_DEG),
            (
                "knee_hyperextended",
                f"/posture/{side}/lower_leg_deg",
                K.WARN_KNEE_HYPEREXTENSION_DEG,
            ),
        )
    ),
    ("lateral_bend_large", "/posture/trunk/lateral_bend_deg", K.WARN_LATERAL_BEND_DEG),
    ("axial_rotation_large", "/posture/trunk/axial_rotation_deg", K.WARN_AXIAL_ROTATION_DEG),
    ("trunk_flexion_large", "/posture/trunk/flexion_deg", K.WARN_TRUNK_FLEXION_DEG),
)
_COS_ELBOW_MIN = float(np.cos(np.radians(K.WARN_ELBOW_INCLUDED_MIN_DEG)))


def warning_flags(trunk_deg: np.ndarray, arm_dir: np.ndarray, leg_deg: np.ndarray) -> np.ndarray:
    """Every warning of §3 as a boolean matrix (n, len(WARNINGS)), columns as WARNINGS.

    ``trunk_deg`` is (n, 3) flexion, bend, rotation; ``arm_dir`` the arm segments' unit
    vectors (n, 4, 3: right upper arm, right forearm, left upper arm, left forearm);
    ``leg_deg`` (n, 4: right upper leg, right lower leg, left upper leg, left lower leg).
    """
    n = trunk_deg.shape[0]
    out = np.empty((n, len(WARNINGS)), dtype=bool)
    # columns 0-2 are the right side's, 3-5 the left's: a step of 3 picks one warning
    # for both sides. The included angle is between elbow -> shoulder (-upper arm) and
    # elbow -> grip (forearm).
    out[:, 0:6:3] = -(arm_dir[:, 0::2] * arm_dir[:, 1::2]).sum(axis=2) > _COS_ELBOW_MIN
    kappa = leg_deg[:, 0::2] - leg_deg[:, 1::2]  # knee flexion, per side
    out[:, 1:6:3] = kappa > K.WARN_KNEE_FLEXION_MAX_DEG
    out[:, 2:6:3] = kappa < K.WARN_KNEE_HYPEREXTENSION_DEG
    out[:, 6] = np.abs(trunk_deg[:, 1]) > K.WARN_LATERAL_BEND_DEG
    out[:, 7] = np.abs(trunk_deg[:, 2]) > K.WARN_AXIAL_ROTATION_DEG
    out[:, 8] = trunk_deg[:, 0] > K.WARN_TRUNK_FLEXION_DEG
    return out
