"""docs/model.md §15: joint strength — each joint's demand and the percent of the
population strong enough for it, for a batch (arrays of shape (n, len(ENTRIES))).

Two steps, both vectorised over the batch:

- :func:`demands` resolves the joint loads of §5 (global frame, the §1 convention) on
  anatomical axes: a signed demand per entry (the moment the muscles must supply), its
  direction and, for the legs, the joint angle;
- :func:`assess` compares each demand with the population's strength for that direction:
  the lower limbs' default curves (Anderson, Madigan & Nussbaum 2007, in
  ``data/strength.json``) or a table the request supplies (:class:`StrengthOptions`).

:func:`task_json` turns one task's row into the API's ``strength`` object.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, Any, Literal, NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError
from scipy.special import ndtr

from .data import constants as K
from .data import table
from .linkage import JOINTS
from .posture import SIDES
from .vec import cross, dot, norm, vec3

#: the API's strength entries, in its order (a tie for the weakest goes to the first)
ENTRIES = STRENGTH_ENTRIES = (
    "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle",
    "right_elbow", "left_elbow",
    "right_shoulder_sagittal", "right_shoulder_frontal",
    "left_shoulder_sagittal", "left_shoulder_frontal",
    "torso_sagittal", "torso_lateral", "torso_twist",
)  # fmt: skip
ENTRY = {name: k for k, name in enumerate(ENTRIES)}

# Each entry's joint (the first part of its table keys) and its directions: the first
# for a positive demand (and a zero one), the second for a negative demand. The torso's
# lateral bending and twisting are compared by magnitude: one direction for both signs.
_KIND_DIRECTIONS: dict[str, tuple[str, tuple[str, ...]]] = {
    "hip": ("hip", ("extension", "flexion")),
    "knee": ("knee", ("extension", "flexion")),
    "ankle": ("ankle", ("plantarflexion", "dorsiflexion")),
    "elbow": ("elbow", ("flexion", "extension")),
    "shoulder_sagittal": ("shoulder", ("flexion", "extension")),
    "shoulder_frontal": ("shoulder", ("abduction", "adduction")),
    "torso_sagittal": ("torso", ("extension", "flexion")),
    "torso_lateral": ("torso", ("lateral_bending",)),
    "torso_twist": ("torso", ("twisting",)),
}


def _kind(entry: str) -> str:
    return entry.split("_", 1)[1] if entry.startswith(SIDES) else entry


#: each entry's (positive, negative) direction names
ENTRY_DIRECTIONS: dict[str, tuple[str, str]] = {
    e: (d[0], d[-1]) for e in ENTRIES for d in (_KIND_DIRECTIONS[_kind(e)][1],)
}
#: every direction name; Strength.direction holds indices into this tuple
DIRECTIONS = tuple(dict.fromkeys(d for _, ds in _KIND_DIRECTIONS.values() for d in ds))
#: the population tables a request may give (docs/model.md §15.3), then the lower limbs'
TABLE_KEYS = (
    "elbow_flexion", "elbow_extension",
    "shoulder_flexion", "shoulder_extension", "shoulder_abduction", "shoulder_adduction",
    "torso_extension", "torso_flexion", "torso_lateral_bending", "torso_twisting",
    "hip_extension", "hip_flexion", "knee_extension", "knee_flexion",
    "ankle_plantarflexion", "ankle_dorsiflexion",
)  # fmt: skip
_TABLE = {key: k for k, key in enumerate(TABLE_KEYS)}
#: the tables without a default: the elbows', shoulders' and torso's
UPPER_BODY_TABLE_KEYS = tuple(
    k for k in TABLE_KEYS if not k.startswith(("hip_", "knee_", "ankle_"))
)
#: (entries, sign): the table key index and direction index for a positive / negative demand
_KEY = np.array(
    [[_TABLE[f"{_KIND_DIRECTIONS[_kind(e)][0]}_{d}"] for d in ENTRY_DIRECTIONS[e]] for e in ENTRIES]
)
_DIRECTION = np.array([[DIRECTIONS.index(d) for d in ENTRY_DIRECTIONS[e]] for e in ENTRIES])
_COLUMNS = np.arange(len(ENTRIES))

AGE_GROUPS = ("18-25", "55-65", "over_65")
SEXES = ("male", "female")
#: where a percent capable comes from (Strength.source indexes this; -1: no table, null)
SOURCES = ("anderson_2007", "request")
#: Strength.verdict indexes this (-1: no percent capable, null)
VERDICTS = ("above_design_limit", "between_limits", "below_upper_limit")

_DATA = table("strength")


def _default_coefficients() -> np.ndarray:
    """(sexes x age groups, TABLE_KEYS, [c1, c2, c3_rad, cv]); NaN for keys without a curve."""
    out = np.full((len(SEXES) * len(AGE_GROUPS), len(TABLE_KEYS), 4), np.nan)
    for key, by_sex in _DATA["coefficients"].items():
        for s, sex in enumerate(SEXES):
            for a, age in enumerate(AGE_GROUPS):
                c = by_sex[sex][age]
                out[s * len(AGE_GROUPS) + a, _TABLE[key]] = (
                    c["c1"],
                    c["c2"],
                    c["c3_rad"],
                    c["sd_c1"] / c["c1"],  # CV: the SD is CV times the mean curve
                )
    return out


_COEFFICIENTS = _default_coefficients()
#: NIOSH (1981) strength limits by sex, percent capable: (design, upper)
DEFAULT_LIMITS_PCT = {
    sex: (float(_DATA["limits"][sex]["design_pct"]), float(_DATA["limits"][sex]["upper_pct"]))
    for sex in SEXES
}


# -- options (the request's options.strength) ----------------------------------------------
_DEFAULT_LIMITS = np.array([DEFAULT_LIMITS_PCT[s] for s in SEXES])  # (sexes, 2)

_STRICT = ConfigDict(strict=True, extra="forbid", frozen=True, allow_inf_nan=False)
# The schema's names come from the tuples above (one list each; mypy cannot read a
# Literal built from a tuple, hence the ignores).
AgeGroup = Literal[AGE_GROUPS]  # type: ignore[valid-type]
TableKey = Literal[TABLE_KEYS]  # type: ignore[valid-type]


class StrengthTable(BaseModel):
    """A population's strength for one joint and direction, constant over the joint angle."""

    model_config = ConfigDict(
        **_STRICT, json_schema_extra={"examples": [{"mean_nm": 60.0, "sd_nm": 15.0}]}
    )

    mean_nm: Annotated[float, Field(ge=0.0, description="mean strength (N·m)", examples=[60.0])]
    sd_nm: Annotated[
        float,
        Field(gt=0.0, description="standard deviation of the strength (N·m)", examples=[15.0]),
    ]


class StrengthLimits(BaseModel):
    """The design and upper limits (percent capable) a joint's verdict is judged by."""

    model_config = ConfigDict(
        **_STRICT, json_schema_extra={"examples": [{"design_pct": 99.0, "upper_pct": 25.0}]}
    )

    design_pct: Annotated[
        float,
        Field(
            gt=0.0,
            lt=100.0,
            description="design limit: at or above it a joint is above_design_limit (%)",
            examples=[99.0],
        ),
    ]
    upper_pct: Annotated[
        float,
        Field(
            gt=0.0,
            lt=100.0,
            description="upper limit: below it a joint is below_upper_limit (%)",
            examples=[25.0],
        ),
    ]

    @model_validator(mode="after")
    def _ordered(self) -> StrengthLimits:
        if not self.upper_pct < self.design_pct:
            raise PydanticCustomError(
                "limits_order",
                "the upper limit must be below the design limit",
                {"field": "upper_pct", "accepted": "0 < upper_pct < design_pct < 100"},
            )
        return self


class StrengthOptions(BaseModel):
    """``options.strength``: the population whose strength the demands are compared with."""

    model_config = ConfigDict(
        **_STRICT,
        json_schema_extra={
            "examples": [
                {
                    "age_group": "18-25",
                    "tables": {"elbow_flexion": {"mean_nm": 60.0, "sd_nm": 15.0}},
                    "limits": {"design_pct": 99.0, "upper_pct": 25.0},
                }
            ]
        },
    )

    age_group: AgeGroup = Field(
        default="18-25",
        description="age group of the lower limbs' default strength curves "
        "(Anderson, Madigan & Nussbaum 2007)",
        examples=["18-25"],
    )
    tables: dict[TableKey, StrengthTable] = Field(
        default_factory=dict,
        description="the request's own population per joint and direction "
        "(<joint>_<direction>); for hip_, knee_ and ankle_ keys it replaces the default curve",
        examples=[{"elbow_flexion": {"mean_nm": 60.0, "sd_nm": 15.0}}],
    )
    limits: StrengthLimits | None = Field(
        default=None,
        description="design and upper limits (percent capable); default NIOSH 1981: "
        "99 / 25 % for men, 75 / 1 % for women",
        examples=[{"design_pct": 99.0, "upper_pct": 25.0}],
    )


DEFAULT_OPTIONS = StrengthOptions()


# -- demands --------------------------------------------------------------------------------
class Demands(NamedTuple):
    """Each entry's demand, shape (n, len(ENTRIES)): ``demand_nm`` signed (the moment the
    muscles supply, N·m; |demand| < 1e-6 is 0), ``angle_deg`` the joint angle of the
    legs (NaN for the other entries), ``negative`` True where the demand's sign selects
    the entry's second direction."""

    demand_nm: np.ndarray
    angle_deg: np.ndarray
    negative: np.ndarray

    @property
    def direction(self) -> np.ndarray:
        """Indices into DIRECTIONS, (n, len(ENTRIES))."""
        out: np.ndarray = _DIRECTION[_COLUMNS, self.negative.astype(np.intp)]
        return out


def disc_axes(pelvic_rotation_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The L5/S1 disc's compression axis n and anterior shear axis s (docs/model.md §6),
    each (n, 3), from the pelvic rotation rho (degrees): tilt beta = 40 deg + rho."""
    beta = np.radians(K.DISC_TILT_STANDING_DEG + pelvic_rotation_deg)
    sb, cb = np.sin(beta), np.cos(beta)
    return vec3(0.0, sb, cb), vec3(0.0, cb, -sb)


def _unit(v: np.ndarray) -> np.ndarray:
    """v / |v|; a zero vector (whose square underflowed) stays as it is: the callers
    use the fallback axis there."""
    length = norm(v)
    out: np.ndarray = v / np.where(length > 0.0, length, 1.0)[..., None]
    return out


_HINGE_COS = tuple(math.cos(math.radians(x)) for x in K.ELBOW_HINGE_INCLUDED_RANGE_DEG)


def elbow_axes(upper_arm: np.ndarray, forearm: np.ndarray) -> np.ndarray:
    """The elbow's hinge axis (docs/model.md §15.1) for unit vectors (..., 3) of the upper
    arm (shoulder -> elbow) and forearm (elbow -> grip): unit(u_upper x u_fore), turned to
    point the way of the fallback axis; the fallback itself where the included angle is
    outside 10..170 deg. The fallback is unit(u_upper x Z), or X for a vertical upper arm."""
    side = vec3(upper_arm[..., 1], -upper_arm[..., 0], 0.0)  # u_upper x Z
    vertical = norm(side) < K.ELBOW_VERTICAL_UPPER_ARM_SIN
    side[vertical] = (1.0, 0.0, 0.0)
    fallback = _unit(side)
    # included angle between elbow -> shoulder (-u_upper) and elbow -> grip (u_fore)
    cos_included = -dot(upper_arm, forearm)
    hinge = (cos_included < _HINGE_COS[0]) & (cos_included > _HINGE_COS[1])
    n = _unit(cross(upper_arm, forearm))
    n *= np.where(dot(n, fallback) < 0.0, -1.0, 1.0)[..., None]
    out: np.ndarray = np.where(hinge[..., None], n, fallback)
    return out


_J = {name: j for j, name in enumerate(JOINTS)}
# The lower limbs (the first six entries): the joints whose M_x is the demand, its sign
# (hip and ankle -M_x; the knee +M_x: the thigh lies behind the knee when the hip is
# behind it, so a weight on the hip flexes the knee), and the joint angles as
# leg_deg @ _LEG_ANGLE + flexion * _FLEXION_ANGLE + _ANGLE_OFFSET: hip alpha_u - f (the
# thigh-to-trunk angle), knee alpha_u - alpha_l, ankle 90 - alpha_l (dorsiflexion +).
_LEG_JOINTS = np.array([_J[e] for e in ENTRIES[:6]])
_LEG_SIGN = np.array([-1.0, 1.0, -1.0] * 2)
_LEG_ANGLE = np.zeros((4, 6))
for _s in range(2):
    _u, _l = 2 * _s, 2 * _s + 1  # the side's upper and lower leg columns of leg_deg
    _LEG_ANGLE[_u, 3 * _s] = 1.0
    _LEG_ANGLE[_u, 3 * _s + 1], _LEG_ANGLE[_l, 3 * _s + 1] = 1.0, -1.0
    _LEG_ANGLE[_l, 3 * _s + 2] = -1.0
_FLEXION_ANGLE = np.array([-1.0, 0.0, 0.0] * 2)
_ANGLE_OFFSET = np.array([0.0, 0.0, 90.0] * 2)
_ELBOWS = np.array([_J["right_elbow"], _J["left_elbow"]])
_SHOULDERS = np.array([_J["right_shoulder"], _J["left_shoulder"]])
# abduction is about -a on the right and +a on the left (each the other's mirror)
_ABDUCTION_SIGN = np.array([1.0, -1.0])
_L5S1 = _J["l5s1"]


def demands(
    moment_nm: np.ndarray,
    leg_deg: np.ndarray,
    flexion_deg: np.ndarray,
    arm_dir: np.ndarray,
    trunk_axis: np.ndarray,
    shoulder_line: np.ndarray,
    disc_compression_axis: np.ndarray,
    disc_shear_axis: np.ndarray,
) -> Demands:
    """Each entry's signed demand (docs/model.md §15.1) for a batch of n tasks.

    ``moment_nm`` (n, len(JOINTS), 3): every joint's load moment (§1 convention, global
    frame, N·m) in linkage.JOINTS order; ``leg_deg`` (n, 4) the leg angles in
    linkage.LEG_SEGMENTS order (degrees); ``flexion_deg`` (n,) the trunk flexion f;
    ``arm_dir`` (n, 4, 3) the arm segments' unit vectors in linkage.ARM_SEGMENTS order;
    ``trunk_axis`` t and ``shoulder_line`` l (n, 3) of §3; the L5/S1 disc axes n and s
    (n, 3) of §6 (:func:`disc_axes`).
    """
    M = moment_nm
    n_tasks = M.shape[0]
    demand = np.empty((n_tasks, len(ENTRIES)))
    angle = np.full((n_tasks, len(ENTRIES)), np.nan)
    angle[:, :6] = leg_deg @ _LEG_ANGLE + flexion_deg[:, None] * _FLEXION_ANGLE + _ANGLE_OFFSET
    demand[:, :6] = M[:, _LEG_JOINTS, 0] * _LEG_SIGN
    # elbows (right, left): flexion about the hinge axis
    axis = elbow_axes(arm_dir[:, 0::2], arm_dir[:, 1::2])  # (n, sides, 3)
    demand[:, 6:8] = -dot(M[:, _ELBOWS], axis)
    # shoulders on the trunk's axes: flexion about l, abduction about -a (right) / +a (left)
    M_sh = M[:, _SHOULDERS]  # (n, sides, 3)
    a_forward = cross(trunk_axis, shoulder_line)  # a = t x l
    shoulder = np.empty((n_tasks, 2, 2))  # (sides, sagittal / frontal): entries 8..11
    shoulder[:, :, 0] = -dot(M_sh, shoulder_line[:, None])
    shoulder[:, :, 1] = dot(M_sh, a_forward[:, None]) * _ABDUCTION_SIGN
    demand[:, 8:12] = shoulder.reshape(n_tasks, 4)
    # torso on §6's disc axes: extension E = -M_x, lateral bending about s, twisting about n
    M5 = M[:, _L5S1]
    demand[:, 12] = -M5[:, 0]
    demand[:, 13] = -dot(M5, disc_shear_axis)
    demand[:, 14] = -dot(M5, disc_compression_axis)
    demand[np.abs(demand) < K.STRENGTH_ZERO_DEMAND_NM] = 0.0
    return Demands(demand_nm=demand, angle_deg=angle, negative=demand < 0.0)


# -- percent capable ------------------------------------------------------------------------
class Strength(NamedTuple):
    """Each entry of each task, arrays (n, len(ENTRIES)) unless said otherwise.

    ``direction`` indexes DIRECTIONS; ``mean_nm``, ``sd_nm``, ``percent_capable`` are NaN
    where no table applies; ``verdict`` indexes VERDICTS and ``source`` SOURCES (-1:
    none); ``out_of_range`` marks a default curve that has fallen to zero (the warning
    ``strength_out_of_range``); ``design_pct`` and ``upper_pct`` (n,) the limits used.
    """

    direction: np.ndarray
    angle_deg: np.ndarray
    demand_nm: np.ndarray
    mean_nm: np.ndarray
    sd_nm: np.ndarray
    percent_capable: np.ndarray
    verdict: np.ndarray
    source: np.ndarray
    out_of_range: np.ndarray
    design_pct: np.ndarray
    upper_pct: np.ndarray

    @property
    def any_out_of_range(self) -> np.ndarray:
        """(n,) True where some entry's default curve has fallen to zero."""
        return np.asarray(self.out_of_range.any(axis=1), dtype=bool)


def verdict_codes(
    percent_capable: np.ndarray, design_pct: np.ndarray, upper_pct: np.ndarray
) -> np.ndarray:
    """Indices into VERDICTS: 0 at or above the design limit, 1 between the limits (the
    upper one included), 2 below the upper limit; -1 where the percent is NaN. The limits
    broadcast against ``percent_capable``."""
    code = np.where(percent_capable >= design_pct, 0, np.where(percent_capable >= upper_pct, 1, 2))
    out: np.ndarray = np.where(np.isnan(percent_capable), -1, code).astype(np.int8)
    return out


def assess(
    d: Demands,
    sex: Sequence[str],
    mass_kg: np.ndarray,
    stature_m: np.ndarray,
    options: Sequence[StrengthOptions] | StrengthOptions = DEFAULT_OPTIONS,
) -> Strength:
    """Percent capable (docs/model.md §15.2–5) of every entry of n tasks.

    ``sex`` is "male" or "female" per task; ``mass_kg`` and ``stature_m`` (n,) the
    subject's; ``options`` one StrengthOptions per task (or one for all).
    """
    n = d.demand_nm.shape[0]
    opts = [options] * n if isinstance(options, StrengthOptions) else list(options)
    if len(opts) != n or len(sex) != n:
        raise ValueError(f"{n} tasks, {len(sex)} sexes and {len(opts)} options")
    sex_i = np.array([SEXES.index(s) for s in sex], dtype=np.intp).reshape(n)
    age_i = np.array([AGE_GROUPS.index(o.age_group) for o in opts], dtype=np.intp).reshape(n)
    sign = d.negative.astype(np.intp)
    key = _KEY[_COLUMNS, sign]  # (n, entries): the table each demand is compared with
    coef = _COEFFICIENTS[(sex_i * len(AGE_GROUPS) + age_i)[:, None], key]  # (n, entries, 4)
    c1, c2, c3, cv = coef[..., 0], coef[..., 1], coef[..., 2], coef[..., 3]

    # The default curves: T = c1 m g H cos(c2 (theta - c3)), zero past a quarter period.
    phase = c2 * (np.radians(d.angle_deg) - c3)
    scale = (mass_kg * K.G_M_PER_S2 * stature_m)[:, None]
    has_curve = ~np.isnan(c1)
    with np.errstate(invalid="ignore"):
        in_range = np.abs(phase) < 0.5 * math.pi
    mean = np.where(in_range, c1 * scale * np.cos(phase), np.where(has_curve, 0.0, np.nan))
    sd = cv * mean

    # The request's tables replace the default for their joint and direction.
    if any(o.tables for o in opts):
        requested = np.full((n, len(TABLE_KEYS), 2), np.nan)
        for i, o in enumerate(opts):
            for name, t in o.tables.items():
                requested[i, _TABLE[name]] = (t.mean_nm, t.sd_nm)
        req = requested[np.arange(n)[:, None], key]  # (n, entries, 2)
        from_request = ~np.isnan(req[..., 0])
        mean = np.where(from_request, req[..., 0], mean)
        sd = np.where(from_request, req[..., 1], sd)
        out_of_range = has_curve & ~in_range & ~from_request
        source = np.where(from_request, 1, np.where(has_curve, 0, -1)).astype(np.int8)
    else:  # no tables given (the common case): the defaults throughout
        out_of_range = has_curve & ~in_range
        source = np.where(has_curve, 0, -1).astype(np.int8)

    # a tiny published SD (or a request's) makes the ratio overflow to ±inf: Φ is 0 or 1
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        percent = 100.0 * ndtr((mean - np.abs(d.demand_nm)) / sd)
    percent = np.where(out_of_range, 0.0, percent)  # a fallen curve: nobody is capable

    limits = _DEFAULT_LIMITS[sex_i]
    if any(o.limits is not None for o in opts):
        limits = np.array(
            [
                (o.limits.design_pct, o.limits.upper_pct)
                if o.limits is not None
                else DEFAULT_LIMITS_PCT[s]
                for o, s in zip(opts, sex, strict=True)
            ]
        ).reshape(n, 2)
    design, upper = limits[:, 0], limits[:, 1]
    return Strength(
        direction=d.direction,
        angle_deg=d.angle_deg,
        demand_nm=d.demand_nm,
        mean_nm=mean,
        sd_nm=sd,
        percent_capable=percent,
        verdict=verdict_codes(percent, design[:, None], upper[:, None]),
        source=source,
        out_of_range=out_of_range,
        design_pct=design,
        upper_pct=upper,
    )


# -- the API's shapes -----------------------------------------------------------------------
_VERDICT_NAMES = (*VERDICTS, None)  # index -1 (no percent capable) reads None
_SOURCE_NAMES = (*SOURCES, None)


def _nulls(a: np.ndarray) -> list[list[float | None]]:
    """Rows of floats with NaN as None (the API's null)."""
    rows: list[list[float | None]] = a.tolist()
    if np.isnan(a).any():
        rows = [[None if v != v else v for v in row] for row in rows]  # v != v: NaN
    return rows


def batch_json(s: Strength) -> list[dict[str, dict[str, Any]]]:
    """Every task's ``strength`` object (see :func:`task_json`), converted in one pass."""
    names = [[DIRECTIONS[k] for k in row] for row in s.direction.tolist()]
    angle, mean, sd, pct = (_nulls(a) for a in (s.angle_deg, s.mean_nm, s.sd_nm, s.percent_capable))
    demand = s.demand_nm.tolist()
    verdict = [[_VERDICT_NAMES[k] for k in row] for row in s.verdict.tolist()]
    source = [[_SOURCE_NAMES[k] for k in row] for row in s.source.tolist()]
    return [
        {
            e: {
                "direction": r[0],
                "angle_deg": r[1],
                "demand_nm": r[2],
                "mean_nm": r[3],
                "sd_nm": r[4],
                "percent_capable": r[5],
                "verdict": r[6],
                "source": r[7],
            }
            for e, r in zip(ENTRIES, zip(*row, strict=True), strict=True)
        }
        for row in zip(names, angle, demand, mean, sd, pct, verdict, source, strict=True)
    ]


def task_json(s: Strength, i: int) -> dict[str, dict[str, Any]]:
    """Task ``i``'s ``strength`` object: {entry: {direction, angle_deg, demand_nm, mean_nm,
    sd_nm, percent_capable, verdict, source}}, null where no value applies."""
    return batch_json(Strength(*(a[i : i + 1] for a in s)))[0]


#: the posture field each lower-limb entry's angle comes from (the warning's JSON pointer)
OUT_OF_RANGE_FIELDS = {
    f"{side}_{joint}": f"/posture/{side}/{field}"
    for side in SIDES
    for joint, field in (("hip", "upper_leg_deg"), ("knee", "lower_leg_deg"),
                         ("ankle", "lower_leg_deg"))
}  # fmt: skip
OUT_OF_RANGE_MESSAGE = (
    "the {entry} angle ({angle_deg:.4g} deg) is past the end of the {direction} strength "
    "curve: mean strength 0, percent capable 0"
)


def out_of_range_warnings(s: Strength, i: int) -> list[dict[str, str]]:
    """Task ``i``'s ``strength_out_of_range`` warnings, one per entry, {code, message, field}."""
    return [
        {
            "code": "strength_out_of_range",
            "message": OUT_OF_RANGE_MESSAGE.format(
                entry=ENTRIES[k],
                angle_deg=float(s.angle_deg[i, k]),
                direction=DIRECTIONS[int(s.direction[i, k])],
            ),
            "field": OUT_OF_RANGE_FIELDS[ENTRIES[k]],
        }
        for k in np.flatnonzero(s.out_of_range[i]).tolist()
    ]
