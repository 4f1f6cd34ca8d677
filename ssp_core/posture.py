"""MODEL.md §3: the Michigan posture angles as unit vectors, and the posture warnings.

All functions take arrays of angles in degrees of shape (n,) and return arrays of
shape (n, 3) in the global frame (+X right, +Y forward, +Z up).
"""

from __future__ import annotations

import numpy as np

from .data import constants as K
from .vec import cross, norm, vec3

RIGHT, LEFT = 1.0, -1.0


def trunk_axes(
    flexion_deg: np.ndarray, bend_deg: np.ndarray, rotation_deg: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(t, l): the trunk axis (hip centre -> shoulder centre) and the shoulder line (to the right).

    t = (sin b, cos b cos f, cos b sin f); l0 = X minus its t component, normalised
    (|l0| = cos b >= 0.5 within the limits); l = cos r l0 + sin r (t x l0).
    """
    f = np.radians(flexion_deg)
    b = np.radians(bend_deg)
    r = np.radians(rotation_deg)
    cb = np.cos(b)
    t = vec3(np.sin(b), cb * np.cos(f), cb * np.sin(f))
    l0 = np.zeros_like(t)
    l0[:, 0] = 1.0
    l0 -= t[:, :1] * t
    l0 /= norm(l0)[:, None]
    a0 = cross(t, l0)
    shoulder_line = np.cos(r)[:, None] * l0 + np.sin(r)[:, None] * a0
    return t, shoulder_line


def limb_direction(
    vertical_deg: np.ndarray, horizontal_deg: np.ndarray, side: float | np.ndarray
) -> np.ndarray:
    """An arm segment's unit vector: right (cos e cos a, cos e sin a, sin e); left mirrors x."""
    e = np.radians(vertical_deg)
    a = np.radians(horizontal_deg)
    ce = np.cos(e)
    return vec3(side * ce * np.cos(a), ce * np.sin(a), np.sin(e))


def force_direction(vertical_deg: np.ndarray, horizontal_deg: np.ndarray) -> np.ndarray:
    """A hand load's unit vector, the same formula for both hands (a measured from +X)."""
    return limb_direction(vertical_deg, horizontal_deg, RIGHT)


def leg_direction(angle_deg: np.ndarray) -> np.ndarray:
    """u(alpha) = (0, cos alpha, sin alpha): distal -> proximal, seen from the right."""
    a = np.radians(angle_deg)
    return vec3(0.0, np.cos(a), np.sin(a))


WARNING_MESSAGES = {
    "elbow_angle_small": "the included elbow angle is under {:g} deg",
    "knee_flexion_large": "knee flexion (upper_leg_deg - lower_leg_deg) is over {:g} deg",
    "knee_hyperextended": "knee flexion (upper_leg_deg - lower_leg_deg) is under {:g} deg",
    "lateral_bend_large": "lateral bend is beyond ±{:g} deg",
    "axial_rotation_large": "axial rotation is beyond ±{:g} deg",
    "trunk_flexion_large": "trunk flexion is over {:g} deg (leaning far back)",
}


def warning_flags(
    flexion_deg: np.ndarray,
    bend_deg: np.ndarray,
    rotation_deg: np.ndarray,
    upper_arm: dict[str, np.ndarray],
    forearm: dict[str, np.ndarray],
    upper_leg_deg: dict[str, np.ndarray],
    lower_leg_deg: dict[str, np.ndarray],
) -> list[tuple[str, str, np.ndarray, float]]:
    """Every warning of §3 as (code, JSON pointer, boolean mask over the batch, threshold).

    ``upper_arm`` and ``forearm`` map a side to the segment's unit vectors (n, 3); the
    leg dictionaries map a side to its angles.
    """
    flags: list[tuple[str, str, np.ndarray, float]] = []
    cos_min = np.cos(np.radians(K.WARN_ELBOW_INCLUDED_MIN_DEG))
    for side in ("right", "left"):
        # included angle between elbow -> shoulder (-upper) and elbow -> grip (forearm)
        cos_incl = -np.einsum("ij,ij->i", upper_arm[side], forearm[side])
        flags.append(
            (
                "elbow_angle_small",
                f"/posture/{side}/forearm",
                cos_incl > cos_min,
                K.WARN_ELBOW_INCLUDED_MIN_DEG,
            )
        )
        kappa = upper_leg_deg[side] - lower_leg_deg[side]
        ptr = f"/posture/{side}/lower_leg_deg"
        flags.append(
            (
                "knee_flexion_large",
                ptr,
                kappa > K.WARN_KNEE_FLEXION_MAX_DEG,
                K.WARN_KNEE_FLEXION_MAX_DEG,
            )
        )
        flags.append(
            (
                "knee_hyperextended",
                ptr,
                kappa < K.WARN_KNEE_HYPEREXTENSION_DEG,
                K.WARN_KNEE_HYPEREXTENSION_DEG,
            )
        )
    flags.append(
        (
            "lateral_bend_large",
            "/posture/trunk/lateral_bend_deg",
            np.abs(bend_deg) > K.WARN_LATERAL_BEND_DEG,
            K.WARN_LATERAL_BEND_DEG,
        )
    )
    flags.append(
        (
            "axial_rotation_large",
            "/posture/trunk/axial_rotation_deg",
            np.abs(rotation_deg) > K.WARN_AXIAL_ROTATION_DEG,
            K.WARN_AXIAL_ROTATION_DEG,
        )
    )
    flags.append(
        (
            "trunk_flexion_large",
            "/posture/trunk/flexion_deg",
            flexion_deg > K.WARN_TRUNK_FLEXION_DEG,
            K.WARN_TRUNK_FLEXION_DEG,
        )
    )
    return flags
