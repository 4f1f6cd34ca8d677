"""docs/model.md §6: Chaffin's sagittal L5/S1 model, for a batch.

One erector spinae equivalent 5 cm behind the disc, the abdominal pressure force
(Chaffin's regression on the hip moment and hip angle, Freivalds et al. 1984) and,
for loads that extend the trunk, the rectus abdominis 10 cm in front. The disc is
tilted 40 deg plus the pelvic rotation from the horizontal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..data import constants as K


@dataclass(frozen=True, slots=True)
class L5S1:
    """Chaffin's L5/S1 model of n tasks, each (n,): forces N, pressure Pa, moments N·m."""

    compression_n: np.ndarray
    shear_anterior_n: np.ndarray
    shear_lateral_n: np.ndarray
    erector_force_n: np.ndarray
    rectus_force_n: np.ndarray
    abdominal_force_n: np.ndarray
    abdominal_pressure_pa: np.ndarray
    extension_moment_nm: np.ndarray
    lateral_bending_moment_nm: np.ndarray
    twisting_moment_nm: np.ndarray
    disc_tilt_deg: np.ndarray


def hip_flexion_deg(mean_upper_leg_deg: np.ndarray, trunk_flexion_deg: np.ndarray) -> np.ndarray:
    """theta_H = clamp(mean(alpha_u) - f, 0, 180): 0 standing erect."""
    return np.clip(mean_upper_leg_deg - trunk_flexion_deg, 0.0, 180.0)


def solve(
    force_n: np.ndarray,
    moment_nm: np.ndarray,
    disc_tilt_rad: np.ndarray,
    disc_compression_axis: np.ndarray,
    hip_moment_x_nm: np.ndarray,
    hip_flexion: np.ndarray,
) -> L5S1:
    """Chaffin's model from the L5/S1 load (F, M: §1 convention, (n, 3)), the disc's tilt
    beta (radians) and compression axis n = (0, sin beta, cos beta) (linkage.disc_axes:
    the link model derives them once, for this model and the torso's strength) and the
    hip-centre load's X moment (N·m); the hip flexion in degrees."""
    # disc axes in the sagittal plane: compression n = (0, sin, cos) (up and forward),
    # anterior shear s = (0, cos, -sin)
    sb, cb = disc_compression_axis[:, 1], disc_compression_axis[:, 2]
    Fy, Fz, My, Mz = force_n[:, 1], force_n[:, 2], moment_nm[:, 1], moment_nm[:, 2]
    E = -moment_nm[:, 0]  # extension demand

    m_hip = np.maximum(0.0, -hip_moment_x_nm)
    pressure = np.minimum(
        np.maximum(
            K.ABDOMINAL_COEFF_PA
            * (K.ABDOMINAL_INTERCEPT - K.ABDOMINAL_HIP_SLOPE_PER_DEG * hip_flexion)
            * m_hip**K.ABDOMINAL_EXPONENT,
            0.0,
        ),
        K.ABDOMINAL_PRESSURE_MAX_PA,
    )
    arm_a = K.ABDOMINAL_ARM_BASE_M + K.ABDOMINAL_ARM_SLOPE_M * np.sin(np.radians(hip_flexion))
    # Extending (E >= 0): the abdominal force, never more than the demand (pressure >= 0
    # makes it 0 when E < 0), then the erectors for the rest; flexing (E < 0): the rectus.
    # (Written with max instead of where: f_a <= E / d_A makes E - f_a d_A >= 0.)
    f_a = np.minimum(pressure * K.ABDOMINAL_AREA_M2, np.maximum(E, 0.0) / arm_a)
    f_m = np.maximum(E - f_a * arm_a, 0.0) / K.ERECTOR_ARM_M
    f_r = np.maximum(-E, 0.0) / K.RECTUS_ARM_M
    compression = f_m + f_r - f_a - (Fy * sb + Fz * cb)
    return L5S1(
        compression_n=compression,
        shear_anterior_n=Fy * cb - Fz * sb,
        shear_lateral_n=force_n[:, 0].copy(),
        erector_force_n=f_m,
        rectus_force_n=f_r,
        abdominal_force_n=f_a,
        abdominal_pressure_pa=f_a / K.ABDOMINAL_AREA_M2,
        extension_moment_nm=E,
        lateral_bending_moment_nm=My * cb - Mz * sb,
        twisting_moment_nm=My * sb + Mz * cb,
        disc_tilt_deg=np.degrees(disc_tilt_rad),
    )
