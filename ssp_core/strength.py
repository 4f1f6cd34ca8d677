"""docs/model.md §15: joint strength — each joint's demand and the percent of the
population strong enough for it, for a batch (arrays of shape (n, len(ENTRIES))).

Two steps, both vectorised over the batch:

- :func:`demands` resolves the joint loads of §5 (global frame, the §1 convention) on
  anatomical axes: a signed demand per entry (the moment the muscles must supply), its
  direction and, for the legs, the joint angle;
- :func:`assess` compares each demand with the population's strength for that direction:
  the lower limbs' default curves (Anderson, Madigan & Nussbaum 2007, in
  ``data/strength.json``) or a table the request supplies (``options.strength``, the
  input model :class:`ssp_core.task.StrengthOptions`).

The result is a :class:`~ssp_core.results.Strength`; its JSON shape is built by
:mod:`ssp_core.encode`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.special import ndtr

from .data import constants as K
from .data import table
from .limits import level_codes
from .linkage import JOINTS
from .posture import SIDES
from .results import Strength
from .vec import cross, norm

if TYPE_CHECKING:  # the input model lives with the task's (task imports this module)
    from .task import StrengthOptions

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
DEFAULT_AGE_GROUP = AGE_GROUPS[0]  # of Anderson's curves, when a task does not say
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
# (groups, entries, sign, 6): each entry's curve for a positive / negative demand, where
# its percent capable comes from without a request's table (SOURCES, -1: none) and its
# direction (DIRECTIONS), gathered at once
_SIGNED_COEFFICIENTS = np.concatenate(
    [
        _COEFFICIENTS[:, _KEY],
        np.where(np.isnan(_COEFFICIENTS[:, _KEY, :1]), -1.0, SOURCES.index("anderson_2007")),
        np.broadcast_to(_DIRECTION[None, ..., None], (len(_COEFFICIENTS), *_DIRECTION.shape, 1)),
    ],
    axis=-1,
)


def _group(sex: str, age_group: str) -> int:
    """The row of _COEFFICIENTS of a sex and age group."""
    return SEXES.index(sex) * len(AGE_GROUPS) + AGE_GROUPS.index(age_group)


#: each sex's row of _COEFFICIENTS without options (StrengthOptions' default age group)
_DEFAULT_GROUP = {sex: _group(sex, DEFAULT_AGE_GROUP) for sex in SEXES}
#: NIOSH (1981) strength limits by sex, percent capable: (design, upper)
DEFAULT_LIMITS_PCT = {
    sex: (float(_DATA["limits"][sex]["design_pct"]), float(_DATA["limits"][sex]["upper_pct"]))
    for sex in SEXES
}


# -- demands --------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Demands:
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


_HINGE_LOW, _HINGE_HIGH = K.ELBOW_HINGE_INCLUDED_RANGE_DEG
if _HINGE_LOW + _HINGE_HIGH != 180.0:  # elbow_axes tests |cos| against one bound
    raise ValueError(f"the elbow's hinge band {K.ELBOW_HINGE_INCLUDED_RANGE_DEG} deg must be "
                     "symmetric about 90 deg")  # fmt: skip
_HINGE_COS = math.cos(math.radians(_HINGE_LOW))


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot products over the last axis, broadcasting: one numpy call (vec.dot takes eleven;
    einsum costs twice as much on a single task's arrays)."""
    out: np.ndarray = np.vecdot(a, b)
    return out


def _perpendicular(axis: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``axis`` (n, 1 or sides, 3) made perpendicular to the unit vectors u (n, sides, 3),
    and its length (n, sides)."""
    v = axis - _dot(u, axis)[..., None] * u
    return v, np.sqrt(_dot(v, v))


# the forward axis's sign per side in the elbow's second fallback: +a on the right, -a on
# the left, its mirror image (docs/model.md §12: a mirrored task mirrors every output)
_FORWARD_SIGN = np.array([1.0, -1.0])[:, None]


def elbow_axes(
    upper_arm: np.ndarray, forearm: np.ndarray, lateral: np.ndarray, forward: np.ndarray
) -> np.ndarray:
    """The elbows' flexion axes (docs/model.md §15.1), (n, sides, 3), for unit vectors
    (n, sides, 3) of the upper arms (shoulder -> elbow) and forearms (elbow -> grip),
    right then left, and the trunk's lateral axis l and forward axis a = t x l (n, 3) of §3.

    The hinge axis unit(u_upper x u_fore) where the included angle is within 10..170 deg;
    elsewhere the fallback unit(l - (l . u_upper) u_upper), l made perpendicular to the
    upper arm, or, for an upper arm within 5.7 deg of the line of l (that vector shorter
    than 0.1), +a (right) / -a (left) made perpendicular to it. The first fallback is
    continuous in the arm's direction."""
    # included angle between elbow -> shoulder (-u_upper) and elbow -> grip (u_fore) within
    # 10..170 deg: its cosine -u_upper . u_fore strictly between cos 170 = -cos 10 and cos 10
    # (the range is symmetric, so |u_upper . u_fore| < cos 10; NaN compares False)
    hinge = np.abs(_dot(upper_arm, forearm)) < _HINGE_COS
    bent = np.count_nonzero(hinge)  # (count_nonzero costs a third of .all() on two elbows)
    if bent == hinge.size:  # every elbow bent (the usual case): no fallback to compute
        n = cross(upper_arm, forearm)  # |n| = sin(included) >= sin(10 deg)
        n /= norm(n)[..., None]
        return n
    fallback, length = _perpendicular(lateral[:, None], upper_arm)
    along_l = length < K.ELBOW_FALLBACK_MIN_LENGTH
    if np.count_nonzero(along_l):  # an arm held out along the shoulder line: rare
        alt, alt_length = _perpendicular(forward[:, None] * _FORWARD_SIGN, upper_arm)
        fallback = np.where(along_l[..., None], alt, fallback)
        length = np.where(along_l, alt_length, length)
    fallback /= length[..., None]
    if not bent:
        return fallback
    n = cross(upper_arm, forearm)  # |n| = sin(included) >= sin(10 deg) where it is used
    n /= np.where(hinge, norm(n), 1.0)[..., None]
    out: np.ndarray = np.where(hinge[..., None], n, fallback)
    return out


_J = {name: j for j, name in enumerate(JOINTS)}
# Every demand is one joint's load moment M on an axis: demand = M[joint] . axis, each axis
# a signed column of the basis (X, l, a, s, n, right elbow, left elbow) built per task:
# legs +-M_x (hip and ankle -M_x; the knee +M_x: the thigh lies behind the knee when the
# hip is behind it, so a weight on the hip flexes the knee); elbows -M . n_elbow;
# shoulders -M . l (flexion) and -M . (-a) right, -M . (+a) left (abduction); torso
# -M_x (E), -M . s, -M . n on §6's disc axes.
_BASIS = ("x", "lateral", "forward", "disc_shear", "disc_compression", "right_elbow", "left_elbow")
_ENTRY_AXES: dict[str, tuple[str, str, float]] = {  # entry: (joint, basis axis, sign)
    **{
        f"{side}_{j}": (f"{side}_{j}", "x", sign)
        for side in SIDES
        for j, sign in (("hip", -1.0), ("knee", 1.0), ("ankle", -1.0))
    },
    **{f"{side}_elbow": (f"{side}_elbow", f"{side}_elbow", -1.0) for side in SIDES},
    **{
        f"{side}_shoulder_{plane}": (f"{side}_shoulder", axis, sign)
        for side, abduction in (("right", 1.0), ("left", -1.0))
        for plane, axis, sign in (("sagittal", "lateral", -1.0), ("frontal", "forward", abduction))
    },
    "torso_sagittal": ("l5s1", "x", -1.0),
    "torso_lateral": ("l5s1", "disc_shear", -1.0),
    "torso_twist": ("l5s1", "disc_compression", -1.0),
}
_ENTRY_JOINT = np.array([_J[_ENTRY_AXES[e][0]] for e in ENTRIES])
_ENTRY_AXIS = np.array([_BASIS.index(_ENTRY_AXES[e][1]) for e in ENTRIES])
_ENTRY_SIGN = np.array([_ENTRY_AXES[e][2] for e in ENTRIES])
_X_AXIS = np.array([1.0, 0.0, 0.0])
_LEGS = 6  # the lower limbs are the first six entries, the only ones with an angle
# the entries' joint angles: leg_deg @ _LEG_ANGLE + flexion * _FLEXION_ANGLE + _ANGLE_OFFSET:
# hip alpha_u - f (the thigh-to-trunk angle), knee alpha_u - alpha_l, ankle 90 - alpha_l;
# NaN for the entries past the legs (their offset)
_LEG_ANGLE = np.zeros((4, len(ENTRIES)))
for _s in range(2):
    _u, _l = 2 * _s, 2 * _s + 1  # the side's upper and lower leg columns of leg_deg
    _LEG_ANGLE[_u, 3 * _s] = 1.0
    _LEG_ANGLE[_u, 3 * _s + 1], _LEG_ANGLE[_l, 3 * _s + 1] = 1.0, -1.0
    _LEG_ANGLE[_l, 3 * _s + 2] = -1.0
_FLEXION_ANGLE = np.array([-1.0, 0.0, 0.0] * 2 + [0.0] * (len(ENTRIES) - _LEGS))
_ANGLE_OFFSET = np.array([0.0, 0.0, 90.0] * 2 + [np.nan] * (len(ENTRIES) - _LEGS))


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
    (n, 3) of §6 (linkage.disc_axes).
    """
    basis = np.empty((moment_nm.shape[0], len(_BASIS), 3))
    basis[:, 0] = _X_AXIS
    basis[:, 1] = shoulder_line
    basis[:, 2] = forward = cross(trunk_axis, shoulder_line)  # a = t x l
    basis[:, 3] = disc_shear_axis
    basis[:, 4] = disc_compression_axis
    basis[:, 5:] = elbow_axes(arm_dir[:, 0::2], arm_dir[:, 1::2], shoulder_line, forward)
    # M . axis summed x + y + z, in that order, as vec.dot does (np.vecdot), then signed
    # (exactly: a sign commutes with the rounding)
    demand = np.vecdot(moment_nm[:, _ENTRY_JOINT], basis[:, _ENTRY_AXIS]) * _ENTRY_SIGN
    demand[np.abs(demand) < K.STRENGTH_ZERO_DEMAND_NM] = 0.0
    # the offsets' NaN makes every entry past the legs' NaN
    angle = leg_deg @ _LEG_ANGLE + flexion_deg[:, None] * _FLEXION_ANGLE + _ANGLE_OFFSET
    return Demands(demand_nm=demand, angle_deg=angle, negative=demand < 0.0)


# -- percent capable ------------------------------------------------------------------------
def verdict_codes(
    percent_capable: np.ndarray, design_pct: np.ndarray, upper_pct: np.ndarray
) -> np.ndarray:
    """Indices into VERDICTS (int8): 0 at or above the design limit, 1 between the limits
    (the upper one included), 2 below the upper limit; -1 where the percent is NaN. The
    limits broadcast against ``percent_capable``."""
    return level_codes(percent_capable < design_pct, percent_capable < upper_pct, percent_capable)


def _defaults(sex: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Every task's default curves' row of _COEFFICIENTS (n,) and its limits (n, 2)."""
    group = np.array([_DEFAULT_GROUP[s] for s in sex], dtype=np.intp).reshape(len(sex))
    limits = np.array([DEFAULT_LIMITS_PCT[s] for s in sex], dtype=float).reshape(len(sex), 2)
    return group, limits


def _option_arrays(
    opts: Sequence[StrengthOptions | None], sex: Sequence[str], n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Per task: the curves' row of _COEFFICIENTS (sex x age group), the limits (n, 2)
    and the request's tables (n, TABLE_KEYS, 2) or None when no task gives one: the
    defaults (:func:`_defaults`) where a task's options do not say."""
    group, limits = _defaults(sex)
    requested = None
    for i, (s, o) in enumerate(zip(sex, opts, strict=True)):
        if o is None:
            continue
        group[i] = _group(s, o.age_group)
        if o.limits is not None:
            limits[i] = (o.limits.design_pct, o.limits.upper_pct)
        for name, t in o.tables.items():
            if requested is None:
                requested = np.full((n, len(TABLE_KEYS), 2), np.nan)
            requested[i, _TABLE[name]] = (t.mean_nm, t.sd_nm)
    return group, limits, requested


# a few tasks' defaults (a single analysis, a motion's chunk) are remembered: two arrays
# from lists cost ~3 µs of each analysis; read-only, as they are shared between answers
_REMEMBERED = 16


@functools.lru_cache(maxsize=256)
def _remembered(sex: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    group, limits = _defaults(sex)
    group.flags.writeable = limits.flags.writeable = False
    return group, limits


def assess(
    d: Demands,
    sex: Sequence[str],
    mass_kg: np.ndarray,
    stature_m: np.ndarray,
    options: Sequence[StrengthOptions | None] | StrengthOptions | None = None,
) -> Strength:
    """Percent capable (docs/model.md §15.2–5) of every entry of n tasks.

    ``sex`` is "male" or "female" per task; ``mass_kg`` and ``stature_m`` (n,) the
    subject's; ``options`` one StrengthOptions per task or one for all (None: every
    default: age group 18-25, no tables, NIOSH limits).
    """
    n = d.demand_nm.shape[0]
    if len(sex) != n:
        raise ValueError(f"{n} tasks and {len(sex)} sexes")
    if options is None:  # every default (the usual case)
        group, limits = _defaults(sex) if len(sex) > _REMEMBERED else _remembered(tuple(sex))
        requested = None
    else:
        opts: list[StrengthOptions | None] = (
            list(options) if isinstance(options, list | tuple) else [options] * n  # type: ignore[list-item]
        )
        if len(opts) != n:
            raise ValueError(f"{n} tasks and {len(opts)} options")
        group, limits, requested = _option_arrays(opts, sex, n)
    sign = d.negative.astype(np.intp)  # (n, entries): 1 selects the second direction
    # (n, entries, [c1, c2, c3, cv, source, direction])
    coef = _SIGNED_COEFFICIENTS[group[:, None], _COLUMNS, sign]
    c1, c2, c3, cv = coef[..., 0], coef[..., 1], coef[..., 2], coef[..., 3]
    source = coef[..., 4].astype(np.int8)

    # The default curves: T = c1 m g H cos(c2 (theta - c3)), zero past a quarter period
    # (NaN for the entries without a curve: their c1 is NaN).
    phase = c2 * (np.radians(d.angle_deg) - c3)
    out_of_range = np.abs(phase) >= _QUARTER_PERIOD  # NaN compares False
    mean = c1 * (mass_kg * K.G_M_PER_S2 * stature_m)[:, None] * np.cos(phase)
    mean[out_of_range] = 0.0
    sd = cv * mean

    if requested is not None:  # the request's tables replace the default for their direction
        req = requested[np.arange(n)[:, None], _KEY[_COLUMNS, sign]]  # (n, entries, 2)
        from_request = req[..., 0] == req[..., 0]
        mean = np.where(from_request, req[..., 0], mean)
        sd = np.where(from_request, req[..., 1], sd)
        out_of_range &= ~from_request
        source[from_request] = _REQUEST_SOURCE

    # a tiny published SD (or a request's) makes the ratio overflow to ±inf: Φ is 0 or 1;
    # a fallen curve (mean and SD 0) gives NaN here and 0 below: nobody is capable
    magnitude = np.abs(d.demand_nm)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        percent = 100.0 * ndtr((mean - magnitude) / sd)
    percent[out_of_range] = 0.0
    design, upper = limits[:, 0], limits[:, 1]
    return Strength(
        direction=coef[..., 5].astype(np.intp),
        angle_deg=d.angle_deg,
        demand_nm=d.demand_nm,
        mean_nm=mean,
        sd_nm=sd,
        percent_capable=percent,
        verdict=verdict_codes(percent, design[:, None], upper[:, None]),
        source=source,
        out_of_range=out_of_range,
        unchecked=(source < 0) & (magnitude >= K.STRENGTH_UNCHECKED_DEMAND_NM),
        design_pct=design,
        upper_pct=upper,
    )


_QUARTER_PERIOD = 0.5 * math.pi
_REQUEST_SOURCE = np.int8(SOURCES.index("request"))


# -- the warnings' text (encode builds them) ------------------------------------------------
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
#: docs/model.md §15.3: entries without a population whose demand reaches
#: STRENGTH_UNCHECKED_DEMAND_NM; the summary's strength verdict does not cover them
UNCHECKED_CODE = "upper_body_strength_unchecked"
UNCHECKED_FIELD = "/options/strength/tables"
UNCHECKED_MESSAGE = (
    "no strength population for {entries} (a demand of {threshold_nm:g} N·m or more): the "
    "summary's strength verdict covers only the joints with a population; give "
    "options.strength.tables for these directions to check them"
)
