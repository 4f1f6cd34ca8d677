"""docs/model.md §18: a sagittal, symmetric lifting motion predicted from its end conditions.

The motion that loads the ankle, knee, hip, shoulder and elbow least for their strength
over the lift (∫ Σ (D/S)² dt, after Bernard, Ayoub & Lin 1999), on this project's body
(§2–§5, §14) and strengths (§15):

1. :func:`segment_angles` / :func:`posture_of`: a §3 posture <-> the five segment angles
   q = (α_l, α_u, f, φ_u, φ_f).
2. :class:`Basis`: q(s) = q⁰ + Δq p(s) + Σ c_k b_k(s), rest to rest (C³), with its
   analytic s-derivatives.
3-4. :func:`pointwise`: the planar body of §2–§5 with §14's inertial loads from analytic
   q̇, q̈; the per-side demands, their strengths, the ground reaction and COP, the grip.
5-6. :class:`Problem`: J, the smoothness R and the constraint margins of a batch of
   coefficient sets at once (all arrays, no loop per point), and of one set with their
   exact derivatives with respect to c (:meth:`Problem.linearise`, forward mode).
7. :func:`solve`: SLSQP from c = 0, the scaled second start, and the acceptance rule.
8. :func:`posture_from_grip`: the static posture that holds the grip at a target.
9. :func:`predict`: the motion body of ``POST /v1/motions``, and the prediction's numbers.

The analysis of the motion is not computed here: it is whatever ``POST /v1/motions``
(``ssp_core.analyze_motion``) gives for :attr:`Prediction.motion`.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Annotated, Any, Literal

import numpy as np
import scipy.optimize
from numpy.polynomial import Legendre, Polynomial
from pydantic import BeforeValidator, Field, model_validator
from pydantic_core import PydanticCustomError
from threadpoolctl import ThreadpoolController

from . import dual as ad
from .anthropometry import DIMS, LINKS, from_percentile
from .data import constants as K
from .data import table
from .errors import FieldError, InvalidInput
from .landmarks import ANGLES, posture_dict
from .linkage import pelvic_rotation_deg
from .posture import SIDES
from .task import Options, Posture, RequestModel, Subject, integral, quantity
from .validation import field_error, validate

_P = table("prediction")
_INERTIA = table("inertia")
_STRENGTH = table("strength")

JOINTS = ("ankle", "knee", "hip", "shoulder", "elbow")
ROWS = ("lower_leg", "upper_leg", "trunk", "upper_arm", "forearm")
# each joint's (positive-demand, negative-demand) strength entry, §15's signs
DIRECTIONS = {
    "ankle": ("ankle_plantarflexion", "ankle_dorsiflexion"),
    "knee": ("knee_extension", "knee_flexion"),
    "hip": ("hip_extension", "hip_flexion"),
    "shoulder": ("shoulder_flexion", "shoulder_extension"),
    "elbow": ("elbow_flexion", "elbow_extension"),
}
RANGE_KEYS = (
    "ankle_dorsiflexion_deg",
    "knee_flexion_deg",
    "hip_flexion_deg",
    "shoulder_flexion_deg",
    "elbow_flexion_deg",
    "trunk_flexion_deg",
    "upper_leg_deg",
)
RANGES_RAD = np.radians(np.array([_P["ranges"][k] for k in RANGE_KEYS]))  # (7, 2)

G = K.G_M_PER_S2
BALANCE_INSET_M = float(_P["balance_inset_m"]["value"])
SHELF_BLEND_M = float(_P["box_shelf_blend_m"]["value"])
FLOOR_FRACTION = float(_P["strength_floor_fraction"]["value"])
BLEND_NM = float(_P["direction_blend_nm"]["value"])
LEAST_CALLER_STRENGTH_NM = float(_P["least_caller_strength_nm"]["value"])
N_NODES = int(_P["quadrature_nodes"]["value"])
N_SPLIT = int(_P["constraint_points"]["value"])
N_REPORT = int(_P["report_points"]["value"])
_HEEL = DIMS["heel_behind_ankle"]
_TOE = DIMS["toe_in_front_of_ankle"]
SUPPORT_PER_H = (-_HEEL, _TOE)
_MID = 0.5 * (_TOE - _HEEL)
STABILITY_PER_H = tuple(_MID + K.STABILITY_REGION_FACTOR * (v - _MID) for v in SUPPORT_PER_H)

# solver settings (docs/model.md §18 step 7)
MAXITER = 200
FTOL = 1e-6
FD_STEP_RAD = 1e-6
VIOLATION_TOL = 1e-6
SHORTFALL_REPORT = 1e-4
SCALE_SIGMA = 1e-3
# the check that a least-shortfall result short by more than SHORTFALL_REPORT is not
# simply held there by its effort term (docs/model.md §18.7, project)
FEASIBILITY_CHECK_MAXITER = 10

# --- input models --------------------------------------------------------------------------

Balance = Literal["stability_region", "support_polygon", "none"]
GRIP_RANGE_M = (-2.5, 2.5)
COEFF_RANGE_RAD = (-50.0, 50.0)


class Boundary(RequestModel):
    """Where the lift starts or ends: a sagittal, symmetric posture or a grip target."""

    posture: Posture | None = Field(
        default=None,
        description="A §3 posture that is sagittal and symmetric: lateral bend and axial "
        "rotation 0, left equal to right, every arm horizontal_deg 90 or -90; or grip_m.",
    )
    grip_m: list[float] | None = Field(
        default=None,
        min_length=2,
        max_length=2,
        description="[y, z] (m) of the centre of grip in the frame of docs/model.md §1 "
        "(forward, up; origin on the floor between the ankles); the posture is predicted. "
        f"Each from {GRIP_RANGE_M[0]:g} to {GRIP_RANGE_M[1]:g} m.",
    )

    @model_validator(mode="after")
    def _one_form(self) -> Boundary:
        if (self.posture is None) == (self.grip_m is None):
            both = self.posture is not None
            raise PydanticCustomError(
                "boundary_form",
                "give posture or grip_m, not both" if both else "give posture or grip_m",
                {"field": "posture", "accepted": "exactly one of posture and grip_m"},
            )
        if self.grip_m is not None:
            for i, v in enumerate(self.grip_m):
                if not GRIP_RANGE_M[0] <= v <= GRIP_RANGE_M[1]:
                    raise PydanticCustomError(
                        "grip_range",
                        f"{v:g} m is out of range",
                        {
                            "field": ("grip_m", i),
                            "accepted": f"a number from {GRIP_RANGE_M[0]:g} to "
                            f"{GRIP_RANGE_M[1]:g} m",
                        },
                    )
        return self


class Box(RequestModel):
    """The box held at its sides, midway: a rectangle in the sagittal plane at the grip."""

    depth_m: float = quantity((0.05, 1.0), "m", "Front-to-back size of the box.")
    height_m: float = quantity((0.05, 1.0), "m", "Height of the box.")


class Load(RequestModel):
    """The load: its mass (half in each hand) and the box it is in."""

    mass_kg: float = quantity((0.0, 50.0), "kg", "Mass of the box and its contents.")
    box: Box


class Shelf(RequestModel):
    """A shelf: the solid in front of front_edge_m and below height_m."""

    height_m: float = quantity((0.0, 2.5), "m", "Height of the shelf's top surface.")
    front_edge_m: float = quantity((-0.5, 1.5), "m", "Y of the shelf's front edge.")


class Lift(RequestModel):
    """The lift: duration, start and end, load, an optional shelf."""

    duration_s: float = quantity((0.3, 10.0), "s", "Duration T of the lift (without holds).")
    start: Boundary
    end: Boundary
    load: Load
    shelf: Shelf | None = Field(default=None, description="A shelf; absent = none.")


class Coefficients(RequestModel):
    """Trajectory coefficients (rad), K per segment (docs/model.md §18 step 2)."""

    lower_leg: list[float] = Field(description="K coefficients of the lower leg angle (rad).")
    upper_leg: list[float] = Field(description="K coefficients of the upper leg angle (rad).")
    trunk: list[float] = Field(description="K coefficients of the trunk flexion (rad).")
    upper_arm: list[float] = Field(description="K coefficients of the upper arm angle (rad).")
    forearm: list[float] = Field(description="K coefficients of the forearm angle (rad).")


class PredictionOptions(RequestModel):
    """How the motion is predicted; every field has a default."""

    terms: Annotated[
        int,
        Field(ge=1, le=8, description="K, basis terms per segment, 1 to 8."),
        BeforeValidator(integral),  # 4.0 is 4, as JSON Schema reads an integer
    ] = 4
    smoothness_weight: float = quantity(
        (0.0, 1.0),
        "",
        "λ, the weight of the smoothness term (0 = the source model's form).",
        default=1e-4,
    )
    min_ground_reaction_bw: float = quantity(
        (0.1, 1.0), "BW", "Least vertical ground reaction, in body weights.", default=0.5
    )
    clearance_m: float = quantity(
        (0.0, 0.2),
        "m",
        "Least distance of the box's rear face in front of the knees.",
        default=0.02,
    )
    balance: Balance = Field(
        default="stability_region",
        description="Where the centre of pressure must stay: the stability region "
        "(default), the support polygon, or none.",
    )
    coefficients_rad: Coefficients | None = Field(
        default=None,
        description="Evaluate this trajectory instead of solving (all zeros: the baseline).",
    )


class PredictRequest(RequestModel):
    """A lift from its end conditions. `POST /v1/motions:predict`."""

    subject: Subject
    options: Options | None = Field(
        default=None, description="A task's options (support must be both); absent = defaults."
    )
    lift: Lift
    rate_hz: float = quantity((10.0, 200.0), "Hz", "Frame rate of the motion.", default=50.0)
    hold_s: float = quantity(
        (0.0, 1.0), "s", "Still time before and after the lift, in the motion.", default=0.1
    )
    prediction: PredictionOptions | None = Field(
        default=None, description="How to predict; absent = defaults."
    )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | PredictRequest) -> PredictRequest:
        """The request from its JSON shape; InvalidInput lists every bad field."""
        return validate(cls, data)


# --- 1. coordinates -----------------------------------------------------------------------


def _wrap_deg(x: float) -> float:
    """x wrapped into (-180, 180]."""
    y = math.fmod(x + 180.0, 360.0)
    if y <= 0.0:
        y += 360.0
    return y - 180.0


def _theta_deg(e: float, a: float) -> float:
    er, ar = math.radians(e), math.radians(a)
    return math.degrees(math.atan2(math.sin(er), math.cos(er) * math.sin(ar)))


def segment_angles(p: Posture) -> np.ndarray:
    """q = (α_l, α_u, f, φ_u, φ_f) in degrees of a sagittal posture (step 1)."""
    s = p.right
    f = p.trunk.flexion_deg
    th_u = _theta_deg(s.upper_arm.vertical_deg, s.upper_arm.horizontal_deg)
    th_f = _theta_deg(s.forearm.vertical_deg, s.forearm.horizontal_deg)
    phi_u = f - 180.0 + _wrap_deg(th_u - f + 180.0)
    phi_f = phi_u + _wrap_deg(th_f - phi_u)
    return np.array([s.lower_leg_deg, s.upper_leg_deg, f, phi_u, phi_f])


def _segment(phi_deg: float) -> dict[str, float]:
    """§3's (vertical, horizontal) of a sagittal segment at angle φ from the forward
    horizontal, in degrees without a round trip through sin and cos (which turned a given
    -60 into -59.99999999999999): forward (|φ| <= 90, wrapped) φ itself at horizontal 90,
    else its reflection ±180 - φ at horizontal -90."""
    w = phi_deg if -180.0 < phi_deg <= 180.0 else _wrap_deg(phi_deg)  # (wrapping rounds)
    if abs(w) <= 90.0:
        return {"vertical_deg": w, "horizontal_deg": 90.0}
    return {"vertical_deg": math.copysign(180.0, w) - w, "horizontal_deg": -90.0}


def _clamp(x: float, rng: tuple[float, float]) -> float:
    return min(max(x, rng[0]), rng[1])


def posture_of(q_deg: np.ndarray) -> dict[str, Any]:
    """The §3 posture (JSON shape, by landmarks.posture_dict: the one builder of a task's
    posture object) of segment angles q (degrees), both sides alike; the trunk and leg
    angles clamped to §3's ranges (a trajectory can pass them by round-off between its
    points)."""
    a_l, a_u, f, p_u, p_f = (float(v) for v in q_deg)
    value = {
        "/trunk/flexion_deg": _clamp(f, K.TRUNK_FLEXION_RANGE_DEG),
        "/trunk/lateral_bend_deg": 0.0,
        "/trunk/axial_rotation_deg": 0.0,
    }
    for side in SIDES:
        for seg, phi in (("upper_arm", p_u), ("forearm", p_f)):
            for key, angle in _segment(phi).items():
                value[f"/{side}/{seg}/{key}"] = angle
        value[f"/{side}/upper_leg_deg"] = _clamp(a_u, K.LEG_RANGE_DEG)
        value[f"/{side}/lower_leg_deg"] = _clamp(a_l, K.LEG_RANGE_DEG)
    return posture_dict(np.array([value[ptr] for ptr in ANGLES]))


def check_sagittal(p: Posture, pointer: str) -> list[FieldError]:
    """The reasons (if any) that ``p`` is not a sagittal, symmetric posture."""
    errs: list[FieldError] = []
    for name in ("lateral_bend_deg", "axial_rotation_deg"):
        if getattr(p.trunk, name) != 0.0:
            errs.append(field_error(f"{pointer}/trunk/{name}", "is not 0", "0 (a sagittal lift)"))
    r, left = p.right.model_dump(), p.left.model_dump()
    for key in ("upper_leg_deg", "lower_leg_deg"):
        if r[key] != left[key]:
            errs.append(field_error(f"{pointer}/left/{key}", "differs from right", "right's value"))
    for seg in ("upper_arm", "forearm"):
        for key in ("vertical_deg", "horizontal_deg"):
            if r[seg][key] != left[seg][key]:
                errs.append(
                    field_error(
                        f"{pointer}/left/{seg}/{key}", "differs from right", "right's value"
                    )
                )
        for side, vals in (("right", r), ("left", left)):
            if vals[seg]["horizontal_deg"] not in (90.0, -90.0):
                errs.append(
                    field_error(
                        f"{pointer}/{side}/{seg}/horizontal_deg",
                        "is not 90 or -90",
                        "90 or -90 (the arm in the sagittal plane)",
                    )
                )
    return errs


# --- 2. the trajectory basis ----------------------------------------------------------------

_STEP = Polynomial([0, 0, 0, 0, 35, -84, 70, -20])
_BUMP = 256 * Polynomial([0, 1]) ** 4 * Polynomial([1, -1]) ** 4


def _basis_polys(k: int) -> Polynomial:
    legendre = Legendre.basis(k).convert(kind=Polynomial)
    return _BUMP * legendre(Polynomial([-1, 2]))


@dataclass(frozen=True)
class Basis:
    """p(s) and b_k(s) with their first three s-derivatives at the points ``s``."""

    s: np.ndarray
    p: np.ndarray  # (4, n): p, p', p'', p'''
    b: np.ndarray  # (4, n, K)

    @classmethod
    def at(cls, s: np.ndarray, terms: int) -> Basis:
        p = np.stack([_STEP.deriv(d)(s) if d else _STEP(s) for d in range(4)])
        polys = [_basis_polys(k) for k in range(terms)]
        b = np.stack(
            [np.stack([(bk.deriv(d) if d else bk)(s) for bk in polys], axis=-1) for d in range(4)]
        )
        return cls(s, p, b)


# --- 3-4. the planar body -----------------------------------------------------------------


@dataclass(frozen=True)
class Body:
    """The subject's sagittal body (both sides together) and the load."""

    sex: str
    stature_m: float
    mass_kg: float
    load_kg: float
    lengths_m: np.ndarray  # (6,): lower leg, upper leg, trunk axis, pelvis, upper arm, forearm
    masses_kg: (
        np.ndarray
    )  # (8,): load, forearms, upper arms, trunk, pelvis, upper legs, lower legs, feet
    gyration: np.ndarray  # (5,): k of forearm, upper arm, trunk, upper leg, lower leg
    strength: Strengths

    @property
    def body_weight_n(self) -> float:
        return self.mass_kg * G

    @property
    def ankle_m(self) -> np.ndarray:
        return np.array([0.0, DIMS["ankle_height"] * self.stature_m])


_CF = LINKS["hand_forearm"]["com_fraction"]
_CU = LINKS["upper_arm"]["com_fraction"]
_CT = LINKS["trunk"]["com_fraction"]
_CP = LINKS["pelvis"]["com_fraction"]
_CUL = LINKS["upper_leg"]["com_fraction"]
_CLL = LINKS["lower_leg"]["com_fraction"]


def _places(v: Any, ankle: Any) -> tuple[Any, tuple[Any, Any, Any, Any, Any]]:
    """One coordinate of the centres of mass (…, 7: load, forearms, upper arms, trunk,
    pelvis, upper legs, lower legs) and of the elbow, shoulder centre, hip centre, knee and
    grip, from the link vectors v (…, 6: lower leg, upper leg, trunk axis, pelvis, upper
    arm, forearm) and the ankle's; elementwise, so the same bits for any array size."""
    knee = ankle + v[..., 0]
    hip = knee + v[..., 1]
    shoulder = hip + v[..., 2]
    l5s1 = hip + v[..., 3]
    elbow = shoulder + v[..., 4]
    grip = elbow + v[..., 5]
    coms = ad.stack(
        [
            grip,
            elbow + _CF * v[..., 5],
            shoulder + _CU * v[..., 4],
            l5s1 + _CT * (shoulder - l5s1),
            hip + _CP * v[..., 3],
            hip + _CUL * (knee - hip),
            knee + _CLL * (ankle - knee),
        ],
        axis=-1,
    )
    return coms, (elbow, shoulder, hip, knee, grip)


@dataclass(frozen=True)
class Strengths:
    """Per side: each joint's strength curve for its positive and negative direction."""

    anderson: dict[str, tuple[float, float, float]]  # entry -> (c1 m g H, c2, c3)
    constant_nm: dict[str, float]  # entry -> constant strength
    sources: dict[str, str]

    @functools.cached_property
    def _by_direction(self) -> tuple[np.ndarray, ...]:
        """(constant?, constant, c1 m g H, c2, c3), each (2, 5): the positive and the
        negative direction of the five joints."""
        rows = []
        for d in range(2):
            entries = [DIRECTIONS[j][d] for j in JOINTS]
            const = np.array([e in self.constant_nm for e in entries])
            par = np.array([self.anderson.get(e, (1.0, 0.0, 0.0)) for e in entries]).T
            val = np.array([self.constant_nm.get(e, 0.0) for e in entries])
            rows.append((const, val, par[0], par[1], par[2]))
        return tuple(np.stack([rows[0][i], rows[1][i]]) for i in range(5))

    def joints(self, angle_rad: Any) -> Any:
        """The strengths (N·m, (..., 2, 5)) of the five joints' positive and negative
        direction at their angles (..., 5), an array or a :class:`dual.Dual`: a caller's
        constant, or Anderson's curve floored smoothly, S_f ln(1 + exp(T(θ) / S_f)) (both
        directions at once: elementwise, the same bits as one by one)."""
        const, val, scale, c2, c3 = self._by_direction
        t = scale * ad.cos(c2 * (angle_rad[..., None, :] - c3))
        floor = FLOOR_FRACTION * scale
        curve = floor * ad.softplus(t / floor)
        if not const.any():
            return curve
        return ad.where(np.broadcast_to(const, np.shape(ad.value(curve))), val, curve)


def strengths(req: PredictRequest, stature_m: float, mass_kg: float) -> Strengths:
    opts = req.options.strength if req.options is not None else None
    tables = opts.tables if opts is not None else {}
    age = opts.age_group if opts is not None else "18-25"
    sex = req.subject.sex
    prov = _P["provisional_upper_body_strength"]
    scale = (mass_kg * stature_m) / (prov["reference_mass_kg"] * prov["reference_stature_m"])
    anderson: dict[str, tuple[float, float, float]] = {}
    constant: dict[str, float] = {}
    sources: dict[str, str] = {}
    for joint in JOINTS:
        for entry in DIRECTIONS[joint]:
            if entry in tables:
                constant[entry] = float(tables[entry].mean_nm)  # type: ignore[index]
                sources[entry] = "caller_table"
            elif joint in ("shoulder", "elbow"):
                constant[entry] = float(prov[f"{entry}_nm"]) * scale
                sources[entry] = "provisional"
            else:
                c = _STRENGTH["coefficients"][entry][sex][age]
                anderson[entry] = (c["c1"] * mass_kg * G * stature_m, c["c2"], c["c3_rad"])
                sources[entry] = "anderson_2007"
    return Strengths(anderson, constant, sources)


def body_of(req: PredictRequest) -> Body:
    subj = req.subject
    if subj.percentile is not None:
        h_arr, m_arr = from_percentile(subj.sex, subj.percentile)
        h, m = float(h_arr), float(m_arr)
    else:
        assert subj.stature_m is not None and subj.mass_kg is not None
        h, m = subj.stature_m, subj.mass_kg
    lengths = h * np.array(
        [
            LINKS["lower_leg"]["length_per_stature"],
            LINKS["upper_leg"]["length_per_stature"],
            DIMS["trunk_axis"],
            LINKS["pelvis"]["length_per_stature"],
            LINKS["upper_arm"]["length_per_stature"],
            LINKS["hand_forearm"]["length_per_stature"],
        ]
    )
    w = {k: LINKS[k]["weight_per_body_weight"] for k in LINKS}
    masses = np.array(
        [
            req.lift.load.mass_kg,
            2 * w["hand_forearm"] * m,
            2 * w["upper_arm"] * m,
            w["trunk"] * m,
            w["pelvis"] * m,
            2 * w["upper_leg"] * m,
            2 * w["lower_leg"] * m,
            2 * w["foot"] * m,
        ]
    )
    k = _INERTIA["transverse_per_length"][subj.sex]
    gyr = np.array([k["hand_forearm"], k["upper_arm"], k["trunk"], k["upper_leg"], k["lower_leg"]])
    return Body(subj.sex, h, m, req.lift.load.mass_kg, lengths, masses, gyr, strengths(req, h, m))


@dataclass
class Point:
    """The pointwise quantities of step 3-4 (arrays of shape (..., …))."""

    demand_nm: np.ndarray  # (..., 5), per side
    strength_nm: np.ndarray  # (..., 5)
    joint_rad: np.ndarray  # (..., 7): θ_A, κ, θ_H, θ_S, θ_E, f, α_u
    ground_n: np.ndarray  # (...,) R_z
    cop_y_m: np.ndarray  # (...,)
    grip_m: np.ndarray  # (..., 2)
    knee_m: np.ndarray  # (..., 2)


def _rho_terms(f: Any, fd: Any, fdd: Any) -> tuple[Any, ...]:
    """ψ = π/2 − ρ(f) (the pelvis link's angle) and its first two time derivatives (arrays,
    or :class:`dual.Dual` s with their exact derivatives: dρ/df = −(2/3) g′, dg′/df = −g″)."""
    fv = ad.value(f)
    rho: Any = np.radians(pelvic_rotation_deg(np.degrees(fv)))
    w = math.radians(K.PELVIS_BLEND_HALF_WIDTH_DEG)
    x = math.radians(90.0 - K.PELVIS_FREE_FLEXION_DEG) - fv
    inside = np.abs(x) < w
    g1: Any = np.where(x >= w, 1.0, np.where(inside, (x + w) / (2 * w), 0.0))
    g2 = np.where(inside, 1.0 / (2 * w), 0.0)
    k = K.PELVIS_ROTATION_PER_FLEXION
    if isinstance(f, ad.Dual):
        rho = ad.Dual(rho, f.d * (-k * g1)[..., None])
        g1 = ad.Dual(g1, f.d * (-g2)[..., None])
    if fd is None:  # at rest: ψ only
        return 0.5 * math.pi - rho, None, None
    rho_d = -k * g1 * fd
    rho_dd = k * (g2 * fd**2 - g1 * fdd)
    return 0.5 * math.pi - rho, -rho_d, -rho_dd


def _mm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b by numpy's own loops, not BLAS, whose kernels can round differently."""
    if b.ndim == 1:
        return np.einsum("...j,j->...", a, b, optimize=False)
    return np.einsum("...j,jk->...k", a, b, optimize=False)


# §15's signs of the demands from the moments about the ankle, knee, hip, shoulder, elbow
_DEMAND_SIGN = np.array([-1.0, 1.0, -1.0, -1.0, -1.0])


def pointwise(body: Body, q: Any, qd: Any, qdd: Any) -> Point:
    """Step 3-4 at every point: q, q̇, q̈ of shape (..., 5) in rad, rad/s, rad/s² (arrays,
    or :class:`dual.Dual` s: then every field is a Dual with its exact derivatives).

    q̇ = q̈ = None is the body at rest (step 8): the terms that vanish there (the
    accelerations, the inertial forces and moments) are left out, which gives the values
    of q̇ = q̈ = 0 bit for bit (those terms only add zeros)."""
    if qd is None:
        psi = _rho_terms(q[..., 2], None, None)[0]
    else:
        psi, psid, psidd = _rho_terms(q[..., 2], qd[..., 2], qdd[..., 2])
    # link angles v0..v5: lower leg, upper leg, trunk axis, pelvis, upper arm, forearm
    th = ad.stack([q[..., 0], q[..., 1], q[..., 2], psi, q[..., 3], q[..., 4]], axis=-1)
    c, s = ad.cos(th), ad.sin(th)
    L = body.lengths_m
    vy, vz = L * c, L * s
    A = body.ankle_m
    m = body.masses_kg
    c_fy: Any = None
    if qd is None:
        lead = (2,) + (1,) * (np.ndim(ad.value(vy)) - 1)
        sums, joints4 = _places(ad.stack_first([vy, vz]), np.array([A[0], A[1]]).reshape(lead))
        ry = sums[0]
        fz = np.broadcast_to(m[:7] * -G, np.shape(ad.value(ry)))
        own = ry * fz
    else:
        thd = ad.stack([qd[..., 0], qd[..., 1], qd[..., 2], psid, qd[..., 3], qd[..., 4]], -1)
        thdd = ad.stack(
            [qdd[..., 0], qdd[..., 1], qdd[..., 2], psidd, qdd[..., 3], qdd[..., 4]], axis=-1
        )
        ay = L * (-thdd * s - thd**2 * c)
        az = L * (thdd * c - thd**2 * s)
        # centres of mass (load, forearms, upper arms, trunk, pelvis, upper legs, lower
        # legs) and the joints, and their accelerations (the ankles are fixed): the four
        # coordinates' sums at once (elementwise, the same bits as one by one)
        lead = (4,) + (1,) * (np.ndim(ad.value(vy)) - 1)
        origin = np.array([A[0], A[1], 0.0, 0.0]).reshape(lead)
        sums, joints4 = _places(ad.stack_first([vy, vz, ay, az]), origin)
        ry, rz, aiy, aiz = sums[0], sums[1], sums[2], sums[3]
        fy = -m[:7] * aiy
        fz = m[:7] * (-G - aiz)
        # inertial moments of the rotating segments (forearm, upper arm, trunk, upper leg,
        # lower leg)
        trunk_len = ad.hypot(vy[..., 2] - vy[..., 3], vz[..., 2] - vz[..., 3])
        seg_len = ad.stack(
            [
                L[5] + 0 * trunk_len,
                L[4] + 0 * trunk_len,
                trunk_len,
                L[1] + 0 * trunk_len,
                L[0] + 0 * trunk_len,
            ],
            axis=-1,
        )
        rot_acc = ad.stack(
            [qdd[..., 4], qdd[..., 3], qdd[..., 2], qdd[..., 1], qdd[..., 0]], axis=-1
        )
        tau = -m[[1, 2, 3, 5, 6]] * (body.gyration * seg_len) ** 2 * rot_acc
        none = 0.0 * fy[..., 0]  # the load and the pelvis have no inertial moment
        tau_b = ad.stack(
            [none, tau[..., 0], tau[..., 1], tau[..., 2], none, tau[..., 3], tau[..., 4]]
        )
        own = ry * fz - rz * fy + tau_b
        c_fy = ad.cumsum(fy)
    # cumulative sums over the bodies from the load outward
    c_own, c_fz = ad.cumsum(own), ad.cumsum(fz)
    joints_y = tuple(j[0] for j in joints4)
    joints_z = tuple(j[1] for j in joints4)

    # the five joints' moments at once: about the ankle, knee, hip centre, shoulder centre
    # and elbow, of the bodies beyond each (the first 7, 6, 5, 3 and 2 of the sums)
    (e_y, s_y, h_y, k_y, g_y), (e_z, s_z, h_z, k_z, g_z) = joints_y, joints_z
    p_y = ad.stack([A[0] + 0.0 * e_y, k_y, h_y, s_y, e_y])
    p_z = ad.stack([A[1] + 0.0 * e_z, k_z, h_z, s_z, e_z])
    beyond = [6, 5, 4, 2, 1]
    moment = c_own[..., beyond] - p_y * c_fz[..., beyond]
    if c_fy is not None:
        moment = moment + p_z * c_fy[..., beyond]
    demand = 0.5 * (_DEMAND_SIGN * moment)
    # ground: the feet at rest at their rectangle's centre, on the floor
    foot_y = _MID * body.stature_m
    feet_w = m[7] * G
    r_z = -c_fz[..., 6] + feet_w
    m_all = c_own[..., 6] + foot_y * (-feet_w)
    cop = -m_all / r_z
    f = q[..., 2]
    joint = ad.stack(
        [
            0.5 * math.pi - q[..., 0],
            q[..., 1] - q[..., 0],
            q[..., 1] - f,
            q[..., 3] - f + math.pi,
            q[..., 4] - q[..., 3],
            f,
            q[..., 1],
        ],
        axis=-1,
    )
    st = body.strength
    ang = joint[..., :5]
    sig = ad.expit(demand / BLEND_NM)
    both = st.joints(ang)
    strength = sig * both[..., 0, :] + (1 - sig) * both[..., 1, :]
    grip = ad.stack([g_y, g_z], axis=-1)
    knee = ad.stack([k_y, k_z], axis=-1)
    return Point(demand, strength, joint, r_z, cop, grip, knee)


# --- 5-6. objective and constraints over a batch of coefficient sets ----------------------


def _smax(a: Any, b: Any, v: float) -> Any:
    x = a - b
    inner = (x + v) ** 2 / (4 * v)
    xv = ad.value(x)
    return b + ad.where(xv >= v, x, ad.where(xv <= -v, 0.0, inner))


@dataclass(frozen=True)
class Setting:
    """The workplace and the prediction's options, as numbers."""

    duration_s: float
    box_depth_m: float
    box_height_m: float
    shelf: tuple[float, float] | None  # (height, front edge)
    clearance_m: float
    r_min_bw: float
    balance: tuple[float, float] | None  # (lo, hi) bounds of the COP incl. the inset
    smoothness_weight: float
    terms: int


def box_margins(grip: Any, knee: Any, st: Setting, smooth_shelf: bool = True) -> Any:
    """Knee clearance, floor and (with a shelf) shelf margins (m), (..., 2 or 3)."""
    d, h = st.box_depth_m, st.box_height_m
    clear = grip[..., 0] - 0.5 * d - knee[..., 0] - st.clearance_m
    floor = grip[..., 1] - 0.5 * h
    out = [clear, floor]
    if st.shelf is not None:
        sh, edge = st.shelf
        a = edge - (grip[..., 0] + 0.5 * d)
        b = grip[..., 1] - 0.5 * h - sh
        out.append(_smax(a, b, SHELF_BLEND_M) if smooth_shelf else np.maximum(a, b))
    return ad.stack(out)


@dataclass
class Evaluation:
    """A batch of coefficient sets evaluated: J, R (weight 1), margins, residuals."""

    objective: np.ndarray  # (nb,)
    smooth_unit: np.ndarray  # (nb,) R at weight 1
    ranges: np.ndarray  # (nb, 41, 14) rad
    balance: np.ndarray  # (nb, 41, 2 or 0) m, incl. the inset
    ground: np.ndarray  # (nb, 41) BW
    box: np.ndarray  # (nb, 41, 2 or 3) m
    residuals: np.ndarray  # (nb, 30, 5)
    by_joint: np.ndarray  # (nb, 5)


class Problem:
    """J, R and the constraints of step 5-6 for coefficient sets c, (nb, 5, K) rad."""

    def __init__(self, body: Body, q0: np.ndarray, q1: np.ndarray, st: Setting) -> None:
        self.body, self.st = body, st
        self.q0, self.dq = q0, q1 - q0
        x, w = np.polynomial.legendre.leggauss(N_NODES)
        self.weights = w / 2.0
        s_nodes = (x + 1.0) / 2.0
        s_con = np.arange(1, N_SPLIT) / N_SPLIT
        self.n_nodes = s_nodes.size
        self.basis = Basis.at(np.concatenate([s_nodes, s_con]), st.terms)
        self.n_var = 5 * st.terms
        # the smoothness's exact Hessian at weight 1 (block diagonal over the segments)
        b3 = self.basis.b[3, : self.n_nodes]
        block = 2.0 * st.duration_s * (b3.T * self.weights) @ b3
        self.smooth_hessian = np.kron(np.eye(5), block)
        # b_k, b_k′ / T, b_k″ / T² at every point: d(q, q̇, q̈)/dc (3, points, K)
        T = st.duration_s
        self.order_basis = np.stack([self.basis.b[0], self.basis.b[1] / T, self.basis.b[2] / T**2])

    def trajectory(
        self, c: np.ndarray, basis: Basis | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """q, q̇, q̈ (rad, /s, /s²) and q‴ (rad, s-derivative) of c (nb, 5, K) at ``basis``."""
        bs = self.basis if basis is None else basis
        T = self.st.duration_s
        out = []
        for d in range(4):
            val = self.dq * bs.p[d][:, None] + np.einsum("nk,bjk->bnj", bs.b[d], c)
            if d == 0:
                val = val + self.q0
            out.append(val)
        return out[0], out[1] / T, out[2] / T**2, out[3]

    def evaluate(self, c: np.ndarray) -> Evaluation:
        q, qd, qdd, q3 = self.trajectory(c)
        return self._assemble(pointwise(self.body, q, qd, qdd), q3)

    def linearise(self, c_flat: np.ndarray) -> tuple[Evaluation, Derivatives]:
        """The evaluation of one coefficient set (the same bits as :meth:`evaluate`) and
        its exact derivatives with respect to c (forward mode, :mod:`dual`).

        q, q̇, q̈ are linear in c, each segment's angle in its own row only: every
        pointwise quantity Y is differentiated with respect to the 15 point values
        (q_j, q̇_j, q̈_j), dY/dc_jk = ∂Y/∂q_j b_k + ∂Y/∂q̇_j b_k′ / T + ∂Y/∂q̈_j b_k″ / T²."""
        st, n = self.st, self.n_nodes
        c = np.asarray(c_flat, dtype=float).reshape(1, 5, st.terms)
        q, qd, qdd, q3 = self.trajectory(c)
        pts = q.shape[1]
        seeds = [
            ad.Dual(x, np.broadcast_to(_SEEDS[o], (1, pts, 5, 15)))
            for o, x in enumerate((q, qd, qdd))
        ]
        pt = pointwise(self.body, *seeds)
        values = Point(*(ad.value(getattr(pt, f)) for f in _POINT_FIELDS))
        ev = self._assemble(values, q3)
        T = st.duration_s

        def by_c(y: Any, sl: slice) -> np.ndarray:
            """dY/dc (points, …, 5K) of a pointwise Dual Y at the points ``sl``."""
            d = y.d[0, sl]
            d = d.reshape(*d.shape[:-1], 3, 5)
            out = np.einsum("p...oj,opk->p...jk", d, self.order_basis[:, sl], optimize=False)
            return out.reshape(*out.shape[:-2], self.n_var)

        nodes, con = slice(0, n), slice(n, None)
        ratio = pt.demand_nm / pt.strength_nm
        d_ratio = by_c(ratio, nodes)  # (30, 5, n_var)
        w = self.weights
        d_obj = 2.0 * T * np.einsum("n,nj,njc->c", w, ratio.v[0, nodes], d_ratio, optimize=False)
        b3 = self.basis.b[3, :n]
        d_smooth = 2.0 * T * np.einsum("n,nj,nk->jk", w, q3[0, :n], b3, optimize=False)
        d_resid = np.sqrt(2.0 * T * w)[:, None, None] * d_ratio
        d_jr = by_c(pt.joint_rad, con)
        d_cop = by_c(pt.cop_y_m, con)
        d_bal = np.stack([d_cop, -d_cop], axis=1) if st.balance is not None else None
        d_ground = by_c(pt.ground_n, con) / self.body.body_weight_n
        d_box = by_c(box_margins(pt.grip_m, pt.knee_m, st), con)
        return ev, Derivatives(
            objective=d_obj,
            smooth_unit=d_smooth.ravel(),
            ranges=np.concatenate([d_jr, -d_jr], axis=1),
            balance=d_bal if d_bal is not None else np.zeros((d_cop.shape[0], 0, self.n_var)),
            ground=d_ground,
            box=d_box,
            residuals=d_resid,
        )

    def _assemble(self, pt: Point, q3: np.ndarray) -> Evaluation:
        st, body = self.st, self.body
        n = self.n_nodes
        T = st.duration_s
        ratio = pt.demand_nm[:, :n] / pt.strength_nm[:, :n]
        by_joint = T * np.einsum("n,bnj->bj", self.weights, ratio**2)
        smooth = T * np.einsum("n,bnj->b", self.weights, q3[:, :n] ** 2)
        resid = np.sqrt(2.0 * T * self.weights)[None, :, None] * ratio
        jr = pt.joint_rad[:, n:]
        ranges = np.concatenate([jr - RANGES_RAD[:, 0], RANGES_RAD[:, 1] - jr], axis=-1)
        cop = pt.cop_y_m[:, n:]
        if st.balance is not None:
            lo, hi = st.balance
            bal = np.stack([cop - lo, hi - cop], axis=-1)
        else:
            bal = np.zeros((*cop.shape, 0))
        ground = pt.ground_n[:, n:] / body.body_weight_n - st.r_min_bw
        box = box_margins(pt.grip_m[:, n:], pt.knee_m[:, n:], st)
        return Evaluation(by_joint.sum(-1), smooth, ranges, bal, ground, box, resid, by_joint)


@dataclass
class Derivatives:
    """The exact derivatives with respect to c (the last axis, 5K) of one set's
    :class:`Evaluation` fields."""

    objective: np.ndarray  # (5K,)
    smooth_unit: np.ndarray  # (5K,)
    ranges: np.ndarray  # (41, 14, 5K)
    balance: np.ndarray  # (41, 2 or 0, 5K)
    ground: np.ndarray  # (41, 5K)
    box: np.ndarray  # (41, 2 or 3, 5K)
    residuals: np.ndarray  # (30, 5, 5K)

    def flat(self) -> np.ndarray:
        """The Jacobian of :func:`_flat`'s margins (any widening is a constant)."""
        n = self.objective.shape[0]
        return np.concatenate(
            [
                self.ranges.reshape(-1, n),
                self.balance.reshape(-1, n),
                self.ground,
                self.box.reshape(-1, n),
            ]
        )


# d(q, q̇, q̈)_j / d(q_i, q̇_i, q̈_i) (the 15 point values, in that order): one identity each
_SEEDS = np.eye(15).reshape(3, 5, 15)
_POINT_FIELDS = ("demand_nm", "strength_nm", "joint_rad", "ground_n", "cop_y_m", "grip_m", "knee_m")


def _flat(ev: Evaluation, i: int, sigma_b: float = 0.0, sigma_g: float = 0.0) -> np.ndarray:
    """All constraint margins of set i, with the balance and ground bounds widened."""
    return np.concatenate(
        [
            ev.ranges[i].ravel(),
            (ev.balance[i] + sigma_b).ravel(),
            ev.ground[i] + sigma_g,
            ev.box[i].ravel(),
        ]
    )


def _flat_parts(ev: Evaluation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(other constraints, balance, ground) margins of every set, (nb, m_·)."""
    nb = ev.objective.shape[0]
    other = np.concatenate([ev.ranges.reshape(nb, -1), ev.box.reshape(nb, -1)], axis=1)
    return other, ev.balance.reshape(nb, -1), ev.ground.reshape(nb, -1)


@dataclass
class Candidate:
    c: np.ndarray  # (5, K)
    objective: float
    smoothness: float
    shortfall_b: float
    shortfall_g: float
    violation: float
    success: bool


class _Differenced:
    """The values and central-difference derivatives (one batch) at a point c."""

    def __init__(self, prob: Problem) -> None:
        self.prob = prob
        self._key: bytes | None = None
        self.ev: Evaluation | None = None

    def at(self, c_flat: np.ndarray) -> Evaluation:
        c_flat = np.asarray(c_flat, dtype=float).ravel()
        key = c_flat.tobytes()
        if key != self._key:
            n = c_flat.size
            eye = np.eye(n) * FD_STEP_RAD
            sets = np.concatenate([c_flat[None], c_flat + eye, c_flat - eye])
            self.ev = self.prob.evaluate(sets.reshape(-1, 5, self.prob.st.terms))
            self._key = key
        assert self.ev is not None
        return self.ev

    def grad(self, values: np.ndarray) -> np.ndarray:
        """d values / dc from a batch's values (2n+1, ...) -> (..., n)."""
        n = (values.shape[0] - 1) // 2
        d = (values[1 : n + 1] - values[n + 1 :]) / (2 * FD_STEP_RAD)
        return np.moveaxis(d, 0, -1)


class _Exact:
    """The values (:meth:`Problem.evaluate`) and exact derivatives
    (:meth:`Problem.linearise`, the same values with them) at a point c, each kept for
    SLSQP's separate calls; the derivatives only where SLSQP asks for them (not at the
    line search's trial points)."""

    def __init__(self, prob: Problem) -> None:
        self.prob = prob
        self._key: bytes | None = None
        self._ev: Evaluation | None = None
        self._dkey: bytes | None = None
        self._dv: Derivatives | None = None

    def value(self, c_flat: np.ndarray) -> Evaluation:
        c_flat = np.asarray(c_flat, dtype=float).ravel()
        key = c_flat.tobytes()
        if key != self._key:
            self._ev = self.prob.evaluate(c_flat.reshape(1, 5, self.prob.st.terms))
            self._key = key
        assert self._ev is not None
        return self._ev

    def derivatives(self, c_flat: np.ndarray) -> Derivatives:
        c_flat = np.asarray(c_flat, dtype=float).ravel()
        key = c_flat.tobytes()
        if key != self._dkey:
            self._ev, self._dv = self.prob.linearise(c_flat)
            self._key = self._dkey = key
        assert self._dv is not None
        return self._dv


def _candidate(prob: Problem, c: np.ndarray, success: bool) -> Candidate:
    c = np.asarray(c, dtype=float).reshape(5, prob.st.terms)
    ev = prob.evaluate(c[None])
    other, bal, ground = _flat_parts(ev)
    return Candidate(
        c=c,
        objective=float(ev.objective[0]),
        smoothness=prob.st.smoothness_weight * float(ev.smooth_unit[0]),
        shortfall_b=max(0.0, -float(bal.min())) if bal.size else 0.0,
        shortfall_g=max(0.0, -float(ground.min())),
        violation=max(0.0, -float(other.min())),
        success=success,
    )


def _run_p(
    prob: Problem, c_start: np.ndarray, P: np.ndarray | None, sigma_b: float, sigma_g: float
) -> tuple[np.ndarray, bool, int]:
    """P(σ): minimise J + R subject to step 6 widened by σ, in c (P None) or c_start + P y."""
    lam = prob.st.smoothness_weight
    ex = _Exact(prob)
    n = prob.n_var
    to_c = (lambda y: c_start + _mm(P, y)) if P is not None else (lambda y: y)

    def fun(y: np.ndarray) -> float:
        ev = ex.value(to_c(y))
        return float(ev.objective[0] + lam * ev.smooth_unit[0])

    def jac(y: np.ndarray) -> np.ndarray:
        dv = ex.derivatives(to_c(y))
        g = dv.objective + lam * dv.smooth_unit
        return g if P is None else _mm(g, P)

    def cons(y: np.ndarray) -> np.ndarray:
        ev = ex.value(to_c(y))
        return _flat(ev, 0, sigma_b, sigma_g)

    def cons_jac(y: np.ndarray) -> np.ndarray:
        dv = ex.derivatives(to_c(y))
        return dv.flat() if P is None else _mm(dv.flat(), P)

    x0 = np.zeros(n) if P is not None else c_start.copy()
    res = scipy.optimize.minimize(
        fun,
        x0,
        jac=jac,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
        options={"maxiter": MAXITER, "ftol": FTOL},
    )
    return to_c(res.x), res.status == 0, int(res.nit)


def _scaling(prob: Problem, c_start: np.ndarray, weight: float) -> np.ndarray:
    """P = (H + μ I)^(-1/2) at c_start (step 7b)."""
    fd = _Differenced(prob)
    ev = fd.at(c_start)
    jr = fd.grad(ev.residuals).reshape(-1, prob.n_var)
    H = 2.0 * _mm(jr.T, jr) + weight * prob.smooth_hessian
    mu = 1e-3 * np.trace(H) / prob.n_var
    vals, vecs = np.linalg.eigh(H + mu * np.eye(prob.n_var))
    return _mm(vecs / np.sqrt(vals), vecs.T)


def _least_shortfall(
    prob: Problem,
    P: np.ndarray,
    z0: tuple[float, float],
    c_start: np.ndarray | None = None,
    effort: float = 1e-3,
    maxiter: int = MAXITER,
) -> tuple[np.ndarray, bool, int]:
    """Step 7b (i): minimise σ_b/0.001 + σ_g/0.001 + 1e-3 (J + R₁) from c = 0; with
    ``effort`` 0 from ``c_start`` (c = c_start + P y), the shortfalls alone."""
    lam1 = max(prob.st.smoothness_weight, 1e-2)
    ex = _Exact(prob)
    n = prob.n_var
    has_bal = prob.st.balance is not None

    def split(x: np.ndarray) -> tuple[np.ndarray, float, float]:
        c = _mm(P, x[:n]) if c_start is None else c_start + _mm(P, x[:n])
        return c, x[n], x[n + 1]

    def fun(x: np.ndarray) -> float:
        c, zb, zg = split(x)
        ev = ex.value(c)
        return float(zb + zg + effort * (ev.objective[0] + lam1 * ev.smooth_unit[0]))

    def jac(x: np.ndarray) -> np.ndarray:
        c, _, _ = split(x)
        dv = ex.derivatives(c)
        g = effort * _mm(dv.objective + lam1 * dv.smooth_unit, P)
        return np.concatenate([g, [1.0, 1.0]])

    def cons(x: np.ndarray) -> np.ndarray:
        c, zb, zg = split(x)
        ev = ex.value(c)
        return np.concatenate([_flat(ev, 0, SCALE_SIGMA * zb, SCALE_SIGMA * zg), [zb, zg]])

    def cons_jac(x: np.ndarray) -> np.ndarray:
        c, _, _ = split(x)
        ev, dv = ex.value(c), ex.derivatives(c)
        dc = _mm(dv.flat(), P)
        m = dc.shape[0]
        dz = np.zeros((m, 2))
        n_rng = ev.ranges[0].size
        n_bal = ev.balance[0].size
        n_gr = ev.ground[0].size
        if has_bal:
            dz[n_rng : n_rng + n_bal, 0] = SCALE_SIGMA
        dz[n_rng + n_bal : n_rng + n_bal + n_gr, 1] = SCALE_SIGMA
        top = np.concatenate([dc, dz], axis=1)
        bottom = np.concatenate([np.zeros((2, n)), np.eye(2)], axis=1)
        return np.concatenate([top, bottom])

    x0 = np.concatenate([np.zeros(n), z0])
    res = scipy.optimize.minimize(
        fun,
        x0,
        jac=jac,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
        options={"maxiter": maxiter, "ftol": FTOL},
    )
    c, _, _ = split(res.x)
    return c, res.status == 0, int(res.nit)


def _stage_one(prob: Problem, base: Candidate) -> tuple[Candidate, int]:
    """Step 7b (i) from c = 0, σ = the baseline's shortfalls + 0.001: its result (its
    ``success`` SLSQP's) and iterations."""
    P0 = _scaling(prob, np.zeros(prob.n_var), max(prob.st.smoothness_weight, 1e-2))
    c_i, ok_i, it_i = _least_shortfall(prob, P0, _shortfall_start(base))
    return _candidate(prob, c_i, ok_i), it_i


def _shortfall_start(cand: Candidate) -> tuple[float, float]:
    """(i)'s scaled shortfall variables at ``cand``: its shortfalls + 0.001, per 0.001."""
    return (
        (cand.shortfall_b + SCALE_SIGMA) / SCALE_SIGMA,
        (cand.shortfall_g + SCALE_SIGMA) / SCALE_SIGMA,
    )


@dataclass
class Solution:
    chosen: Candidate
    name: str  # first_start | second_start | baseline | given
    status: str  # converged | not_converged | not_run
    iterations: int
    starts: int


def _ok(cand: Candidate) -> bool:
    return cand.success and cand.violation <= VIOLATION_TOL


def solve(prob: Problem) -> Solution:
    """Step 7: the first start, the second when the first does not succeed, the answer.

    The first start runs in scaled variables like the second's, c = P y from y = 0 with
    P = (H + μ I)^(-1/2) at c = 0 and the problem's weight λ (docs/model.md §18.7). When
    the baseline is short of balance or ground reaction, step 7b (i)'s least shortfall
    runs first. The first start, which succeeds only with the shortfalls within 1e-6, is
    left out where (i) converged short by more than the reporting tolerance (1e-4) and
    a short run from its result on the shortfalls alone (no effort term) does not bring
    them within 1e-6 either. Otherwise the runs and their results are step 7's: (i) is
    the same computation whichever comes first."""
    n = prob.n_var
    zero = np.zeros(n)
    lam = prob.st.smoothness_weight
    base = _candidate(prob, zero, False)
    iterations, starts = 0, 0
    cands: list[tuple[str, Candidate]] = []
    least: tuple[Candidate, int] | None = None
    P1: np.ndarray | None = None  # the second start's scaling at (i)'s result
    hopeless = False
    if base.shortfall_b + base.shortfall_g > VIOLATION_TOL:
        least = _stage_one(prob, base)
        mid, it_i, ok_i = least[0], least[1], least[0].success
        iterations += it_i
        if ok_i and max(mid.shortfall_b, mid.shortfall_g) > SHORTFALL_REPORT:
            P1 = _scaling(prob, mid.c.ravel(), lam)
            c_f, _, it_f = _least_shortfall(
                prob,
                P1,
                _shortfall_start(mid),
                mid.c.ravel(),
                effort=0.0,
                maxiter=FEASIBILITY_CHECK_MAXITER,
            )
            iterations += it_f
            check = _candidate(prob, c_f, False)
            hopeless = check.shortfall_b + check.shortfall_g > VIOLATION_TOL
    first_ok = False
    if not hopeless:
        # in the second start's scaled variables at c = 0 with the problem's own weight:
        # the same problem, better conditioned (WE10's first start took 128 iterations in
        # c, 46 so)
        P_first = _scaling(prob, zero, lam)
        c1, ok1, it1 = _run_p(prob, zero, P_first, 0.0, 0.0)
        first = _candidate(prob, c1, ok1)
        iterations += it1
        starts += 1
        first_ok = _ok(first) and first.shortfall_b + first.shortfall_g <= VIOLATION_TOL
        cands.append(("first_start", first))
    if not first_ok:
        starts += 1
        if least is None:
            least = _stage_one(prob, base)
            iterations += least[1]
        mid = least[0]
        sb = mid.shortfall_b + SHORTFALL_REPORT if mid.shortfall_b > VIOLATION_TOL else 0.0
        sg = mid.shortfall_g + SHORTFALL_REPORT if mid.shortfall_g > VIOLATION_TOL else 0.0
        if P1 is None:
            P1 = _scaling(prob, mid.c.ravel(), lam)
        c2, ok2, it2 = _run_p(prob, mid.c.ravel(), P1, sb, sg)
        iterations += it2
        cands.append(("second_start", _candidate(prob, c2, ok2)))
    base.success = first_ok
    cands.append(("baseline", base))
    feasible = [(nm, cd) for nm, cd in cands if cd.violation <= VIOLATION_TOL]
    if feasible:
        name, best = min(
            feasible,
            key=lambda t: (
                t[1].objective + t[1].smoothness + 1e6 * (t[1].shortfall_b + t[1].shortfall_g)
            ),
        )
    else:
        name, best = min(cands, key=lambda t: t[1].violation)
    status = "converged" if _ok(best) else "not_converged"
    return Solution(best, name, status, iterations, starts)


# --- 8. posture from a grip target ---------------------------------------------------------


def _static(body: Body, q: Any) -> Point:
    return pointwise(body, q, None, None)


def _grid_axis(key: str) -> np.ndarray:
    lo, hi, step = _P["grid_deg"][key]
    return lo + step * np.arange(round((hi - lo) / step) + 1)


def _static_margins(body: Body, q: Any, st: Setting, pt: Point) -> Any:
    """Step 8's constraints of static postures q (rad): ranges (rad), balance (m), box (m)
    (arrays, or Duals when ``pt``'s fields are)."""
    jr = pt.joint_rad
    parts = [jr - RANGES_RAD[:, 0], RANGES_RAD[:, 1] - jr]
    if st.balance is not None:
        lo, hi = st.balance
        parts.append(ad.stack([pt.cop_y_m - lo, hi - pt.cop_y_m], axis=-1))
    parts.append(box_margins(pt.grip_m, pt.knee_m, st))
    return ad.concatenate(parts)


def _criterion(pt: Point) -> Any:
    return ad.sum_last((pt.demand_nm / pt.strength_nm) ** 2)


def posture_from_grip(
    body: Body, target: tuple[float, float], st: Setting
) -> tuple[np.ndarray, float] | None:
    """Step 8: the least-effort static posture (q in degrees) with its grip at ``target``,
    and its criterion; None when no grid posture reaches it within the constraints."""
    al, au, f = np.meshgrid(
        np.radians(_grid_axis("lower_leg")),
        np.radians(_grid_axis("upper_leg")),
        np.radians(_grid_axis("trunk")),
        indexing="ij",
    )
    al, au, f = al.ravel(), au.ravel(), f.ravel()
    L = body.lengths_m
    A = body.ankle_m
    sy = A[0] + L[0] * np.cos(al) + L[1] * np.cos(au) + L[2] * np.cos(f)
    sz = A[1] + L[0] * np.sin(al) + L[1] * np.sin(au) + L[2] * np.sin(f)
    dy, dz = target[0] - sy, target[1] - sz
    d = np.hypot(dy, dz)
    lu, lf = L[4], L[5]
    # only the grid points whose shoulder reaches the target are evaluated (the others
    # are infeasible whatever their criterion): the same answer, a fraction of the work
    keep = np.flatnonzero((d >= abs(lu - lf)) & (d <= lu + lf) & (d > 0))
    if keep.size == 0:
        return None
    al, au, f, dy, dz, dd = al[keep], au[keep], f[keep], dy[keep], dz[keep], d[keep]
    cos_e = np.clip((lu**2 + lf**2 - dd**2) / (2 * lu * lf), -1, 1)
    th_e = math.pi - np.arccos(cos_e)
    cos_u = np.clip((lu**2 + dd**2 - lf**2) / (2 * lu * dd), -1, 1)
    phi_u = np.arctan2(dz, dy) - np.arccos(cos_u)
    phi_u = f - math.pi + _wrap_rad(phi_u - f + math.pi)
    phi_f = phi_u + th_e
    q = np.stack([al, au, f, phi_u, phi_f], axis=-1)
    pt = _static(body, q)
    crit = _criterion(pt)
    ok = np.all(_static_margins(body, q, st, pt) >= -1e-9, axis=-1)
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    order = idx[np.argsort(crit[idx], kind="stable")][:5]
    tgt = np.asarray(target, dtype=float)
    polished = [_polish(body, st, tgt, np.degrees(q[i]), float(crit[i])) for i in order]
    return min(polished, key=lambda t: t[1])  # the first of the least


def _polish(
    body: Body, st: Setting, tgt: np.ndarray, x0: np.ndarray, c0: float
) -> tuple[np.ndarray, float]:
    """Step 8 (iii): SLSQP from a grid posture (degrees), the grip held at ``tgt``; the
    grid posture itself when the polish breaks a constraint or raises the criterion.

    The derivatives are exact (:mod:`dual`, the five angles seeded; the values with them
    are the plain evaluation's bit for bit) and computed only where SLSQP asks for them,
    the values alone at the line search's trial points (docs/model.md §18.8)."""

    val = _Memo(functools.partial(_grip_values, body, st, tgt))
    der = _Memo(functools.partial(_grip_derivatives, body, st, tgt))
    res = scipy.optimize.minimize(
        lambda x: float(val(x)[0]),
        x0,
        jac=lambda x: der(x)[0],
        method="SLSQP",
        constraints=[
            {"type": "eq", "fun": lambda x: val(x)[2], "jac": lambda x: der(x)[2]},
            {"type": "ineq", "fun": lambda x: val(x)[1], "jac": lambda x: der(x)[1]},
        ],
        options={"maxiter": MAXITER, "ftol": 1e-12},
    )
    xr = np.asarray(res.x, dtype=float)
    cr, mr, er = _grip_values(body, st, tgt, xr)
    if np.all(mr >= -1e-6) and np.all(np.abs(er) <= 1e-6) and cr <= c0:
        return xr, float(cr)
    return x0, c0


def _grip_values(
    body: Body, st: Setting, tgt: np.ndarray, x_deg: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Step 8's criterion, constraint margins and grip error (m) of the posture x (deg)."""
    xs = np.radians(x_deg)[None]
    p = _static(body, xs)
    return _criterion(p)[0], _static_margins(body, xs, st, p)[0], p.grip_m[0] - tgt


_DEG_SEEDS = np.broadcast_to(np.eye(5) * (math.pi / 180.0), (1, 5, 5))


def _grip_derivatives(
    body: Body, st: Setting, tgt: np.ndarray, x_deg: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The exact derivatives of :func:`_grip_values` with respect to x (per degree)."""
    q = ad.Dual(np.radians(x_deg)[None], _DEG_SEEDS)
    p = _static(body, q)
    grip: Any = p.grip_m  # a Dual, as every field of p
    return _criterion(p).d[0], _static_margins(body, q, st, p).d[0], grip.d[0]


class _Memo:
    """The last value of ``fn``, so that SLSQP's separate calls share one evaluation."""

    def __init__(self, fn: Any) -> None:
        self.fn = fn
        self.key: bytes | None = None
        self.value: Any = None

    def __call__(self, x: np.ndarray) -> Any:
        k = np.asarray(x, dtype=float).tobytes()
        if k != self.key:
            self.value, self.key = self.fn(x), k
        return self.value


def _wrap_rad(x: np.ndarray) -> np.ndarray:
    """x wrapped into (-π, π]."""
    return -(np.mod(-x + math.pi, 2 * math.pi) - math.pi)


# --- 9. the prediction ---------------------------------------------------------------------


@dataclass
class BoundaryResult:
    q_deg: np.ndarray
    #: the §3 posture (JSON shape): a given one exactly as the request gave it, a predicted
    #: one from q_deg
    posture: dict[str, Any]
    source: str
    grip_m: tuple[float, float]
    static_criterion: float


@dataclass
class Prediction:
    """The predicted motion (a ``POST /v1/motions`` body) and the prediction's numbers."""

    motion: dict[str, Any]
    prediction: dict[str, Any]
    warnings: list[dict[str, str]] = field(default_factory=list)


def _setting(req: PredictRequest, body: Body) -> Setting:
    po = req.prediction if req.prediction is not None else PredictionOptions()
    H = body.stature_m
    if po.balance == "none":
        bal = None
    else:
        lo, hi = STABILITY_PER_H if po.balance == "stability_region" else SUPPORT_PER_H
        bal = (lo * H + BALANCE_INSET_M, hi * H - BALANCE_INSET_M)
    shelf = req.lift.shelf
    return Setting(
        duration_s=req.lift.duration_s,
        box_depth_m=req.lift.load.box.depth_m,
        box_height_m=req.lift.load.box.height_m,
        shelf=(shelf.height_m, shelf.front_edge_m) if shelf is not None else None,
        clearance_m=po.clearance_m,
        r_min_bw=po.min_ground_reaction_bw,
        balance=bal,
        smoothness_weight=po.smoothness_weight,
        terms=po.terms,
    )


def _check_boundary(body: Body, q_deg: np.ndarray, st: Setting, pointer: str, tol: float) -> None:
    """Step 8's last rule: a boundary posture's ranges, balance, clearance, floor, shelf."""
    q = np.radians(q_deg)[None]
    pt = _static(body, q)
    jr = np.degrees(pt.joint_rad[0])
    lo, hi = np.degrees(RANGES_RAD[:, 0]), np.degrees(RANGES_RAD[:, 1])
    errs: list[FieldError] = []
    for i, key in enumerate(RANGE_KEYS):
        if jr[i] < lo[i] - tol or jr[i] > hi[i] + tol:
            errs.append(
                field_error(
                    pointer,
                    f"its {key.removesuffix('_deg').replace('_', ' ')} is {jr[i]:.6g} deg",
                    f"{lo[i]:g} to {hi[i]:g} deg (docs/model.md §18 step 6)",
                )
            )
    H = body.stature_m
    cop = float(pt.cop_y_m[0])
    if not SUPPORT_PER_H[0] * H - tol <= cop <= SUPPORT_PER_H[1] * H + tol:
        errs.append(
            field_error(
                pointer,
                f"its static centre of pressure is at y = {cop:.4g} m",
                f"inside the support polygon, {SUPPORT_PER_H[0] * H:.4g} to "
                f"{SUPPORT_PER_H[1] * H:.4g} m",
            )
        )
    bm = box_margins(pt.grip_m, pt.knee_m, st, smooth_shelf=False)[0]
    if bm[0] < -tol:
        errs.append(
            field_error(
                pointer,
                "the box's rear face is not in front of the knees by clearance_m",
                f"a posture whose box clears the knees by {st.clearance_m:g} m",
            )
        )
    if bm[1] < -tol:
        errs.append(field_error(pointer, "the box is below the floor", "the box above the floor"))
    if errs:
        raise InvalidInput.of(errs, kind="task")
    if st.shelf is not None and bm[2] < -tol:
        raise InvalidInput.of(
            [
                field_error(
                    "/lift/shelf",
                    f"the box is inside the shelf at the {pointer.split('/')[2]}",
                    "a box whose front is at or behind front_edge_m or whose bottom is at or "
                    "above height_m",
                )
            ],
            kind="task",
        )


def _boundary_setting(body: Body, st: Setting) -> Setting:
    """The setting a boundary posture is searched in: the motion's, except that with
    ``balance: none`` the static COP is still held in the support polygon, as
    :func:`_check_boundary` requires of every boundary posture (§18.8): without it the
    search picked postures the check then refused, blaming a reachable grip target."""
    if st.balance is not None:
        return st
    H = body.stature_m
    return replace(st, balance=(SUPPORT_PER_H[0] * H, SUPPORT_PER_H[1] * H))


def _boundary(
    req: PredictRequest, body: Body, st: Setting, which: Literal["start", "end"]
) -> BoundaryResult:
    spec: Boundary = getattr(req.lift, which)
    if spec.posture is not None:
        errs = check_sagittal(spec.posture, f"/lift/{which}/posture")
        if errs:
            raise InvalidInput.of(errs)
        q_deg = segment_angles(spec.posture)
        _check_boundary(body, q_deg, st, f"/lift/{which}/posture", 1e-9)
        source = "given"
        posture = spec.posture.model_dump(mode="json")
    else:
        assert spec.grip_m is not None
        y, z = spec.grip_m
        pointer = f"/lift/{which}/grip_m"
        if z < 0.5 * st.box_height_m:
            raise InvalidInput.of(
                [
                    field_error(
                        pointer,
                        f"z = {z:g} m puts the box into the floor",
                        f"at least half the box's height, {0.5 * st.box_height_m:g} m",
                    )
                ]
            )
        found = posture_from_grip(body, (y, z), _boundary_setting(body, st))
        if found is None:
            raise InvalidInput.of(
                [
                    field_error(
                        pointer,
                        "no posture reaches it within the joint ranges, balance and clearance",
                        "a grip target the subject can reach (docs/model.md §18 step 8)",
                    )
                ],
                kind="task",
            )
        q_deg = found[0]
        _check_boundary(body, q_deg, st, pointer, 1e-6)
        source = "predicted"
        posture = posture_of(q_deg)
    pt = _static(body, np.radians(q_deg)[None])
    return BoundaryResult(
        q_deg=q_deg,
        posture=posture,
        source=source,
        grip_m=(float(pt.grip_m[0, 0]), float(pt.grip_m[0, 1])),
        static_criterion=float(_criterion(pt)[0]),
    )


def frame_points(req: PredictRequest) -> tuple[int, int, np.ndarray]:
    """(n_h, n, s of every frame) of step 9."""
    rate, T = req.rate_hz, req.lift.duration_s
    n_h = math.floor(req.hold_s * rate + 0.5 + 1e-9)
    n = math.ceil(T * rate - 1e-9)
    i = np.arange(n + 1 + 2 * n_h)
    return n_h, n, np.clip((i - n_h) / (rate * T), 0.0, 1.0)


def _given_coefficients(po: PredictionOptions) -> np.ndarray | None:
    cr = po.coefficients_rad
    if cr is None:
        return None
    errs: list[FieldError] = []
    rows = []
    for name in ROWS:
        row = getattr(cr, name)
        if len(row) != po.terms:
            errs.append(
                field_error(
                    f"/prediction/coefficients_rad/{name}",
                    f"has {len(row)} values",
                    f"{po.terms} values (prediction.terms)",
                )
            )
        for k, v in enumerate(row):
            if not COEFF_RANGE_RAD[0] <= v <= COEFF_RANGE_RAD[1]:
                errs.append(
                    field_error(
                        f"/prediction/coefficients_rad/{name}/{k}",
                        f"{v:g} is out of range",
                        f"a number from {COEFF_RANGE_RAD[0]:g} to {COEFF_RANGE_RAD[1]:g} rad",
                    )
                )
        rows.append(row)
    if errs:
        raise InvalidInput.of(errs)
    return np.array(rows, dtype=float)


def check_request(req: PredictRequest) -> None:
    """The rules beyond the schema that need no computation (support, fatigue, frames)."""
    errs: list[FieldError] = []
    opts = req.options
    if opts is not None and opts.support != "both":
        errs.append(
            field_error("/options/support", f"is {opts.support}", "both (a symmetric lift)")
        )
    if opts is not None and getattr(opts, "fatigue", None) is not None:
        errs.append(field_error("/options/fatigue", "is given", "none: a motion takes no fatigue"))
    s = frame_points(req)[2]
    if s.size < K.MOTION_FRAMES_RANGE[0]:
        errs.append(
            field_error(
                "/rate_hz",
                f"gives {s.size} frames",
                f"a rate that gives at least {K.MOTION_FRAMES_RANGE[0]} frames",
            )
        )
    for which in ("start", "end"):
        p = getattr(req.lift, which).posture
        if p is not None:
            errs.extend(check_sagittal(p, f"/lift/{which}/posture"))
    errs.extend(_caller_strength_errors(req))
    po = req.prediction if req.prediction is not None else PredictionOptions()
    if errs:
        raise InvalidInput.of(errs)
    _given_coefficients(po)


def _caller_strength_errors(req: PredictRequest) -> list[FieldError]:
    """A caller's constant strength of a predicted joint under LEAST_CALLER_STRENGTH_NM
    (§18.4: the objective divides by it; 0 would make every motion infinitely costly)."""
    opts = req.options.strength if req.options is not None else None
    tables = opts.tables if opts is not None else {}
    return [
        field_error(
            f"/options/strength/tables/{entry}/mean_nm",
            f"is {tables[entry].mean_nm:g} N·m",  # type: ignore[index]
            f"at least {LEAST_CALLER_STRENGTH_NM:g} N·m for a prediction, which divides "
            "each joint's demand by its strength",
        )
        for joint in JOINTS
        for entry in DIRECTIONS[joint]
        if entry in tables and tables[entry].mean_nm < LEAST_CALLER_STRENGTH_NM  # type: ignore[index]
    ]


def _work_and_peaks(
    prob: Problem, c: np.ndarray
) -> tuple[float, float, dict[str, dict[str, float]]]:
    """W (J), the grip path's length (m) and the peak demands on the report grid."""
    s = np.arange(N_REPORT + 1) / N_REPORT
    bs = Basis.at(s, prob.st.terms)
    q, qd, qdd, _ = prob.trajectory(c[None], bs)
    pt = pointwise(prob.body, q, qd, qdd)
    d = pt.demand_nm[0]
    rates = np.stack(
        [
            -qd[0, :, 0],
            qd[0, :, 1] - qd[0, :, 0],
            qd[0, :, 1] - qd[0, :, 2],
            qd[0, :, 3] - qd[0, :, 2],
            qd[0, :, 4] - qd[0, :, 3],
        ],
        axis=-1,
    )
    power = np.sum(np.abs(d * rates), axis=-1)
    work = prob.st.duration_s * float(np.trapezoid(power, s))
    g = pt.grip_m[0]
    travel = float(np.sum(np.hypot(np.diff(g[:, 0]), np.diff(g[:, 1]))))
    peaks = {}
    for j, name in enumerate(JOINTS):
        a = np.abs(d[:, j])
        i = int(np.argmax(a))
        peaks[name] = {"value_nm": float(a[i]), "fraction_of_lift": float(s[i])}
    return work, travel, peaks


def predict(request: PredictRequest | Mapping[str, Any]) -> Prediction:
    """docs/model.md §18: the predicted lift of ``request`` (validated first when a dict).

    Raises :class:`InvalidInput` for the cases of §18 that cannot be predicted (boundary
    postures outside the ranges, unreachable grip targets, a box in the shelf, …)."""
    req = request if isinstance(request, PredictRequest) else PredictRequest.from_dict(request)
    check_request(req)
    # one BLAS thread: SLSQP's linear algebra rounds the same way whatever the machine's
    # thread settings (the same request gives the same bytes), and on problems this small
    # threads only cost (they are the process's setting again afterwards)
    with _threads().limit(limits=1):
        return _predict(req)


@functools.cache
def _threads() -> ThreadpoolController:
    """The process's BLAS pools (found once: the search costs about 0.1 s)."""
    return ThreadpoolController()


def _predict(req: PredictRequest) -> Prediction:
    po = req.prediction if req.prediction is not None else PredictionOptions()
    body = body_of(req)
    st = _setting(req, body)
    start = _boundary(req, body, st, "start")
    end = _boundary(req, body, st, "end")
    prob = Problem(body, np.radians(start.q_deg), np.radians(end.q_deg), st)
    given = _given_coefficients(po)
    if given is not None:
        cand = _candidate(prob, given, False)
        sol = Solution(cand, "given", "not_run", 0, 0)
    else:
        sol = solve(prob)
    best = sol.chosen
    c = best.c.reshape(5, st.terms)
    ev = prob.evaluate(c[None])
    base = prob.evaluate(np.zeros((1, 5, st.terms)))
    work, travel, peaks = _work_and_peaks(prob, c)
    # the motion
    n_h, n, s_frames = frame_points(req)
    bs = Basis.at(s_frames, st.terms)
    q_frames = np.degrees(prob.trajectory(c[None], bs)[0][0])
    # the boundary frames are the boundary postures exactly (p, b_k vanish there): a given
    # one as the request gave it
    half = req.lift.load.mass_kg / 2.0
    ends = {0.0: start.posture, 1.0: end.posture}  # copied: several frames hold each
    frames = [
        {
            "posture": copy.deepcopy(ends[s]) if s in ends else posture_of(qf),
            "held_mass_kg": {"right": half, "left": half},
        }
        for s, qf in zip(s_frames.tolist(), q_frames, strict=True)
    ]
    motion: dict[str, Any] = {"subject": req.subject.model_dump(mode="json", exclude_none=True)}
    if req.options is not None:
        motion["options"] = req.options.model_dump(mode="json", exclude_unset=True)
    motion.update(rate_hz=req.rate_hz, smoothing={"method": "none"}, frames=frames)
    margins: dict[str, float | None] = {
        "joint_ranges_deg": math.degrees(float(ev.ranges[0].min())),
        "balance_m": float(ev.balance[0].min()) if ev.balance[0].size else None,
        "ground_reaction_bw": float(ev.ground[0].min()),
        "knee_clearance_m": float(ev.box[0][:, 0].min()),
        "floor_m": float(ev.box[0][:, 1].min()),
        "shelf_m": float(ev.box[0][:, 2].min()) if st.shelf is not None else None,
    }
    warnings: list[dict[str, str]] = []
    if sol.status == "not_converged":
        warnings.append(
            {
                "code": "prediction_not_converged",
                "message": "the solver did not converge; the answer is the best motion found",
                "field": "/prediction",
            }
        )
    if best.shortfall_b > SHORTFALL_REPORT:
        warnings.append(
            {
                "code": "balance_not_kept",
                "message": f"no motion found keeps the centre of pressure in bounds: it leaves "
                f"them by {best.shortfall_b:.4g} m",
                "field": "/prediction/balance",
            }
        )
    if best.shortfall_g > SHORTFALL_REPORT:
        warnings.append(
            {
                "code": "ground_reaction_not_kept",
                "message": f"the vertical ground reaction falls {best.shortfall_g:.4g} BW short "
                "of min_ground_reaction_bw",
                "field": "/prediction/min_ground_reaction_bw",
            }
        )
    # A solved motion that breaks its constraints is said so; a given trajectory is only
    # evaluated, its margins reported as they are (the worked examples' baselines, WE10's
    # through the shelf, carry no such warning: docs/model.md §18.7)
    broken = _broken_constraints(margins) if sol.status != "not_run" else []
    if broken:
        warnings.append(
            {
                "code": "constraints_not_kept",
                "message": "the motion breaks its constraints: " + "; ".join(broken),
                "field": "/prediction",
            }
        )
    prov = sorted(k for k, v in body.strength.sources.items() if v == "provisional")
    if prov:
        warnings.append(
            {
                "code": "upper_body_strength_provisional",
                "message": "provisional strengths (not a population) for "
                + ", ".join(prov)
                + "; give options.strength.tables for them",
                "field": "/options/strength/tables",
            }
        )

    def bound(b: BoundaryResult) -> dict[str, Any]:
        return {
            "posture": copy.deepcopy(b.posture),
            "source": b.source,
            "grip_m": list(b.grip_m),
            "q_deg": [float(v) for v in b.q_deg],
            "static_criterion": b.static_criterion,
        }

    prediction = {
        "boundaries": {"start": bound(start), "end": bound(end)},
        "lift_frames": [n_h, n_h + n],
        "coefficients_rad": {name: [float(v) for v in c[j]] for j, name in enumerate(ROWS)},
        "objective": best.objective,
        "smoothness": best.smoothness,
        "baseline_objective": float(base.objective[0]),
        "objective_by_joint": {name: float(ev.by_joint[0, j]) for j, name in enumerate(JOINTS)},
        "load_travel_m": travel,
        "work_j": work,
        "peak_demand_nm": peaks,
        "strength_sources": dict(body.strength.sources),
        "constraint_margins": margins,
        "balance_shortfall_m": best.shortfall_b,
        "ground_reaction_shortfall_bw": best.shortfall_g,
        "solver": {
            "status": sol.status,
            "chosen": sol.name,
            "iterations": sol.iterations,
            "starts": sol.starts,
            "max_violation": best.violation,
        },
    }
    return Prediction(motion, prediction, warnings)


# constraint_margins' entries that are the motion's geometry and ranges, by what they
# say (the balance and the ground reaction have warnings of their own)
_MARGIN_WORDS = {
    "joint_ranges_deg": ("the joint ranges", "deg", math.degrees(VIOLATION_TOL)),
    "knee_clearance_m": ("the knee clearance", "m", VIOLATION_TOL),
    "floor_m": ("the floor (the box below it)", "m", VIOLATION_TOL),
    "shelf_m": ("the shelf (the box inside it)", "m", VIOLATION_TOL),
}


def _broken_constraints(margins: Mapping[str, float | None]) -> list[str]:
    """Each of the motion's range and box constraints it breaks, by how much."""
    return [
        f"{words} by {-value:.4g} {unit}"
        for key, (words, unit, tol) in _MARGIN_WORDS.items()
        if (value := margins.get(key)) is not None and value < -tol
    ]


def lift_off_error(exc: InvalidInput, given: bool = False) -> InvalidInput:
    """The motion analysis's rejection of a frame, as the prediction's: too fast a lift;
    ``given``: the request gave the trajectory (``prediction.coefficients_rad``), which is
    then what to change."""
    why = f"the predicted motion cannot be analysed ({exc.pointer}: {exc.message})"
    if given:
        return InvalidInput.of(
            [
                field_error(
                    "/prediction/coefficients_rad",
                    why.replace("predicted", "given"),
                    "a gentler trajectory, a longer duration or a lighter load (these "
                    "coefficients lift the subject off)",
                )
            ],
            kind="task",
        )
    return InvalidInput.of(
        [
            field_error(
                "/lift/duration_s",
                why,
                "a longer duration or a lighter load (the motion lifts the subject off)",
            )
        ],
        kind="task",
    )


def given_trajectory(pred: Prediction) -> bool:
    """Whether ``pred`` evaluated a trajectory the request gave (nothing was solved) other
    than the baseline (all zeros: its lift is the duration's and the load's doing)."""
    given = pred.prediction["solver"]["status"] == "not_run"
    rows = pred.prediction["coefficients_rad"].values()
    return bool(given and any(c != 0.0 for row in rows for c in row))


def answer(pred: Prediction, analysis: dict[str, Any]) -> dict[str, Any]:
    """The ``POST /v1/motions:predict`` answer from the prediction and its motion's
    analysis (the ``POST /v1/motions`` answer for ``pred.motion``)."""
    peaks = analysis["static"]["peaks"]["l5s1_compression_n"]["value"]
    peaks_d = analysis["dynamic"]["peaks"]["l5s1_compression_n"]["value"]
    prediction: dict[str, Any] = {}
    for key, value in pred.prediction.items():
        prediction[key] = value
        if key == "work_j":
            prediction["peak_l5s1_compression_n"] = {"static": peaks, "dynamic": peaks_d}
    return {
        "motion": pred.motion,
        "analysis": analysis,
        "prediction": prediction,
        "warnings": pred.warnings,
    }


def predict_lift(request: PredictRequest | Mapping[str, Any]) -> dict[str, Any]:
    """:func:`predict` with the motion's analysis (``ssp_core.analyze_motion``): the whole
    answer of ``POST /v1/motions:predict`` in its JSON shape."""
    from . import encode
    from .motion import analyze_motion

    pred = predict(request)
    try:
        analysis = encode.motion(analyze_motion(pred.motion))
    except InvalidInput as exc:
        raise lift_off_error(exc, given_trajectory(pred)) from None
    return answer(pred, analysis)


__all__ = [
    "Basis",
    "Body",
    "PredictRequest",
    "Prediction",
    "Problem",
    "body_of",
    "pointwise",
    "posture_from_grip",
    "predict",
    "predict_lift",
    "segment_angles",
    "solve",
]
