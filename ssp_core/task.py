"""The input: a task (subject, posture, hand loads, options) and the L4/L5 load.

These pydantic models hold every rule of the input once: types, ranges (from
:mod:`ssp_core.data.constants`), required and forbidden fields, and the cross-field
rules (one subject form, ordered limits). The HTTP service documents and validates
requests with them, and a Python caller gets the same checks and the same errors
(:func:`Task.from_dict` lists every bad field, see :mod:`ssp_core.validation`).
Strict JSON types: numbers only, no NaN or infinity, no unknown fields. Angles are in
degrees here, at the edge; the computation converts them once.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Mapping
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Tag,
    model_validator,
)
from pydantic_core import PydanticCustomError

from . import fatigue as fatigue_mod
from . import strength as strength_mod
from .anthropometry import Bodies, from_percentile
from .data import constants as K
from .landmarks import (
    ANGLES,
    ARM_HORIZONTAL,
    ARM_VERTICAL,
    LANDMARKS,
    LEGS,
    TRUNK,
    BodyFrame,
    Units,
    Up,
    derive_posture,
    landmarks_of_posture,
)
from .summary import CRITERIA
from .validation import fmt as _fmt
from .validation import validate

Sex = Literal["male", "female"]
Support = Literal["both", "right", "left"]
# the named limit pairs (action, maximum), N: their sources are in data/constants.py
NAMED_LIMITS_N = {"niosh": K.NIOSH_LIMITS_N, "3dsspp": K.THREEDSSPP_LIMITS_N}


def quantity(rng: tuple[float, float], unit: str, text: str, **kw: Any) -> Any:
    """A bounded input number: ``ge``/``le`` from ``rng``, its unit and range in words."""
    lo, hi = rng
    u = f" {unit}" if unit else ""
    return Field(
        ge=lo,
        le=hi,
        description=f"{text} Range {_fmt(lo)} to {_fmt(hi)}{u}.",
        json_schema_extra={"x-unit": unit} if unit else None,
        **kw,
    )


class RequestModel(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


Finite = Annotated[float, Field(allow_inf_nan=False)]
L4L5Force = Annotated[
    list[Annotated[float, Field(ge=-K.L4L5_FORCE_LIMIT_N, le=K.L4L5_FORCE_LIMIT_N)]],
    Field(min_length=3, max_length=3),
]
L4L5Moment = Annotated[
    list[Annotated[float, Field(ge=-K.L4L5_MOMENT_LIMIT_NM, le=K.L4L5_MOMENT_LIMIT_NM)]],
    Field(min_length=3, max_length=3),
]


# --- landmarks (docs/model.md §13) ----------------------------------------------------------
def _standing_example() -> dict[str, list[float]]:
    """The joint centres of the model's standing 50th-percentile man, arms hanging (m, +z)."""
    stature, mass = from_percentile("male", 50.0)
    row = np.zeros(len(ANGLES))
    row[TRUNK] = (90.0, 0.0, 0.0)
    row[ARM_VERTICAL] = -90.0
    row[ARM_HORIZONTAL] = 90.0
    row[LEGS] = 90.0
    pts = landmarks_of_posture(Bodies(np.atleast_1d(stature), np.atleast_1d(mass)), row[None])
    return {name: [round(float(c), 4) + 0.0 for c in pts[0, k]] for k, name in enumerate(LANDMARKS)}


EXAMPLE: dict[str, Any] = _standing_example()
_COORDINATE_BOUND = K.LANDMARK_COORDINATE_MAX_M * K.MM_PER_M  # in the larger unit, mm
Coordinate = Annotated[float, Field(ge=-_COORDINATE_BOUND, le=_COORDINATE_BOUND)]
Point = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]


class _Input(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class LandmarkFrame(_Input):
    """The lab frame of a task's ``landmarks``: right-handed, with its up axis and units."""

    up: Up = Field(
        default="+z",
        description="The lab axis that points up: '+z' (Z up) or '+y' (Y up, as many "
        "graphics and pose-estimation tools use).",
    )
    units: Units = Field(default="m", description="Units of the coordinates: 'm' or 'mm'.")


_WHAT = {
    "hand": "centre of the {} hand's grip",
    "elbow": "{} elbow joint centre",
    "shoulder": "{} shoulder joint centre",
    "hip": "{} hip joint centre",
    "knee": "{} knee joint centre",
    "ankle": "{} ankle joint centre",
}


def _point(name: str) -> Any:
    side, joint = name.split("_", 1)
    bound_m = _fmt(K.LANDMARK_COORDINATE_MAX_M)
    return Field(
        description=f"[x, y, z] of the {_WHAT[joint].format(side)}, in the lab frame of "
        f"landmark_frame (units: landmark_frame.units). Each coordinate finite and within "
        f"±{bound_m} m of the lab origin.",
        examples=[EXAMPLE[name]],
        json_schema_extra={"x-unit": "landmark_frame.units"},
    )


class Landmarks(_Input):
    """The 12 joint centres of one frame, each [x, y, z] in the lab frame (docs/model.md §13)."""

    model_config = ConfigDict(json_schema_extra={"examples": [EXAMPLE]})

    right_hand: Point = _point("right_hand")
    right_elbow: Point = _point("right_elbow")
    right_shoulder: Point = _point("right_shoulder")
    right_hip: Point = _point("right_hip")
    right_knee: Point = _point("right_knee")
    right_ankle: Point = _point("right_ankle")
    left_hand: Point = _point("left_hand")
    left_elbow: Point = _point("left_elbow")
    left_shoulder: Point = _point("left_shoulder")
    left_hip: Point = _point("left_hip")
    left_knee: Point = _point("left_knee")
    left_ankle: Point = _point("left_ankle")

    def array(self) -> np.ndarray:
        """The 12 points, (12, 3) in :data:`LANDMARKS` order."""
        return np.array([getattr(self, name) for name in LANDMARKS], dtype=float)


# --- options.strength (docs/model.md §15) -------------------------------------------------

_STRICT = ConfigDict(strict=True, extra="forbid", frozen=True, allow_inf_nan=False)
# The schema's names come from strength's tuples (one list each; mypy cannot read a
# Literal built from a tuple, hence the ignores).
AgeGroup = Literal[strength_mod.AGE_GROUPS]  # type: ignore[valid-type]
TableKey = Literal[strength_mod.TABLE_KEYS]  # type: ignore[valid-type]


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
        default=strength_mod.DEFAULT_AGE_GROUP,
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


# --- the task (request of POST /v1/analyses) ------------------------------------------------


class Subject(RequestModel):
    """Sex with either a population `percentile` or both `stature_m` and `mass_kg`."""

    sex: Sex = Field(description="Sex of the population or subject.")
    percentile: float | None = quantity(
        K.PERCENTILE_RANGE,
        "",
        "Population percentile of stature and body mass (3DSSPP population, docs/model.md §2); "
        "give this or both stature_m and mass_kg.",
        default=None,
    )
    stature_m: float | None = quantity(
        K.STATURE_RANGE_M, "m", "Stature; with mass_kg, instead of percentile.", default=None
    )
    mass_kg: float | None = quantity(
        K.MASS_RANGE_KG, "kg", "Body mass; with stature_m, instead of percentile.", default=None
    )

    @model_validator(mode="after")
    def _one_form(self) -> Subject:
        accepted = "percentile alone, or stature_m with mass_kg"
        explicit = (self.stature_m is not None, self.mass_kg is not None)
        if self.percentile is not None and any(explicit):
            raise PydanticCustomError(
                "subject_form",
                "give either percentile or stature_m and mass_kg, not both",
                {"field": "percentile", "accepted": accepted},
            )
        if self.percentile is None and not all(explicit):
            missing = "mass_kg" if explicit[0] else "stature_m" if explicit[1] else "percentile"
            raise PydanticCustomError(
                "subject_form", "is required", {"field": missing, "accepted": accepted}
            )
        return self


# Characters a task's name may not hold: it titles a printed report, where a control
# character prints as nothing or ? and a bidirectional override (U+202A-E, U+2066-9)
# reverses the text after it, so that the report would not show the name that was sent.
_BIDI_CONTROLS = frozenset(range(0x202A, 0x202F)) | frozenset(range(0x2066, 0x206A))
#: the same, as a JSON Schema pattern (Cc is U+0000-001F and U+007F-009F)
NAME_PATTERN = "^[^\\u0000-\\u001f\\u007f-\\u009f\\u202a-\\u202e\\u2066-\\u2069]*$"


def _printable_name(name: str | None) -> str | None:
    if name is None:
        return None
    for c in name:
        if unicodedata.category(c) == "Cc" or ord(c) in _BIDI_CONTROLS:
            raise PydanticCustomError(
                "name_characters",
                f"holds the control character U+{ord(c):04X}",
                {"accepted": "text on one line, without control characters or bidirectional "
                 "overrides"},
            )  # fmt: skip
    return name


class Segment(RequestModel):
    """Direction of an arm segment: elevation and azimuth (docs/model.md §3)."""

    vertical_deg: float = quantity(
        K.ARM_VERTICAL_RANGE_DEG,
        "deg",
        "Elevation e above the horizontal plane: -90 straight down, 0 horizontal, 90 straight up.",
    )
    horizontal_deg: float = quantity(
        K.ARM_HORIZONTAL_RANGE_DEG,
        "deg",
        "Azimuth a of the horizontal projection, from this side's lateral direction toward "
        "forward: 0 out to the side, 90 forward, 180 across the body, negative backward.",
    )


class Trunk(RequestModel):
    """The hip-centre to shoulder-centre axis and the shoulder line (docs/model.md §3)."""

    flexion_deg: float = quantity(
        K.TRUNK_FLEXION_RANGE_DEG,
        "deg",
        "Flexion f: angle between the axis projected on the sagittal plane and forward "
        "horizontal; 90 erect, 0 horizontal forward, above 90 leaning back.",
    )
    lateral_bend_deg: float = quantity(
        K.LATERAL_BEND_RANGE_DEG,
        "deg",
        "Lateral bend b: angle between the axis and the sagittal plane, positive to the right.",
    )
    axial_rotation_deg: float = quantity(
        K.AXIAL_ROTATION_RANGE_DEG,
        "deg",
        "Axial rotation r of the shoulder line about the axis, right-hand rule "
        "(upright: counter-clockwise seen from above, right shoulder forward).",
    )


class Side(RequestModel):
    """One side's arm segments and sagittal leg angles."""

    upper_arm: Segment = Field(description="Shoulder to elbow.")
    forearm: Segment = Field(description="Elbow to centre of grip.")
    upper_leg_deg: float = quantity(
        K.LEG_RANGE_DEG,
        "deg",
        "Angle of the knee-to-hip vector from forward horizontal toward up, seen from the "
        "right; 90 standing, above 90 hips behind the knees (squat).",
    )
    lower_leg_deg: float = quantity(
        K.LEG_RANGE_DEG,
        "deg",
        "Angle of the ankle-to-knee vector from forward horizontal toward up, seen from the "
        "right; 90 standing, below 90 knees forward of the ankles.",
    )


class Posture(RequestModel):
    """Michigan posture angles, fixed to the global planes and independent of each other."""

    trunk: Trunk
    right: Side
    left: Side


class HandLoad(RequestModel):
    """The force acting on one hand: magnitude along (cos e cos a, cos e sin a, sin e)."""

    magnitude_n: float = quantity(
        (0.0, K.HAND_LOAD_MAX_N), "N", "Magnitude of the force on the hand (a held mass × g)."
    )
    vertical_deg: float = quantity(
        K.HAND_LOAD_VERTICAL_RANGE_DEG,
        "deg",
        "Elevation e of the force: -90 straight down (holding a weight), 90 straight up.",
    )
    horizontal_deg: float = quantity(
        K.HAND_LOAD_HORIZONTAL_RANGE_DEG,
        "deg",
        "Azimuth a of the force from +X (the subject's right) toward +Y (forward), the "
        "same for both hands (not mirrored): 90 pulls the hand forward, -90 pushes it back.",
    )


class HandLoads(RequestModel):
    """Loads on the hands; an absent (or null) hand carries no load."""

    right: HandLoad | None = Field(default=None, description="Load on the right hand.")
    left: HandLoad | None = Field(default=None, description="Load on the left hand.")


class CustomLimits(RequestModel):
    """Your own pair of compression limits."""

    action_n: float = Field(
        gt=0,
        le=K.CUSTOM_LIMIT_MAX_N,
        description="Action limit; below maximum_n. "
        f"Above 0, at most {_fmt(K.CUSTOM_LIMIT_MAX_N)} N.",
        json_schema_extra={"x-unit": "N"},
    )
    maximum_n: float = Field(
        gt=0,
        le=K.CUSTOM_LIMIT_MAX_N,
        description="Maximum permissible limit; above action_n. "
        f"Above 0, at most {_fmt(K.CUSTOM_LIMIT_MAX_N)} N.",
        json_schema_extra={"x-unit": "N"},
    )

    @model_validator(mode="after")
    def _ordered(self) -> CustomLimits:
        if not self.action_n < self.maximum_n:
            raise PydanticCustomError(
                "limits_order",
                "the action limit must be below the maximum limit",
                {
                    "field": "action_n",
                    "accepted": f"0 < action_n < maximum_n <= {_fmt(K.CUSTOM_LIMIT_MAX_N)} N",
                },
            )
        return self


class TrunkSize(RequestModel):
    """Trunk depth and width at L4/L5 for the Schultz–Andersson model (docs/model.md §7)."""

    depth_m: float = quantity(K.TRUNK_DEPTH_RANGE_M, "m", "Trunk depth D_t at L4/L5.")
    width_m: float = quantity(K.TRUNK_WIDTH_RANGE_M, "m", "Trunk width W_t at L4/L5.")


def _limits_kind(value: Any) -> str | None:
    if isinstance(value, str):
        return "named"
    if isinstance(value, dict | CustomLimits):
        return "custom"
    return None


NIOSH_TEXT = "niosh = {:g}/{:g} N (NIOSH 1981)".format(*K.NIOSH_LIMITS_N)
THREEDSSPP_TEXT = "3dsspp = {:g}/{:g} N (the 3DSSPP program)".format(*K.THREEDSSPP_LIMITS_N)

LimitsChoice = Annotated[
    Annotated[Literal["niosh", "3dsspp"], Tag("named")] | Annotated[CustomLimits, Tag("custom")],
    Discriminator(
        _limits_kind,
        custom_error_type="limits_type",
        custom_error_message="must be a limits name or an object",
        custom_error_context={"accepted": '"niosh" | "3dsspp" | {"action_n", "maximum_n"}'},
    ),
]


def integral(value: Any) -> Any:
    """A JSON number with no fraction (``2.0``) is an integer, as JSON Schema reads it."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


class FatigueOptions(BaseModel):
    """``options.fatigue``: the duty cycle of the task over a working day (docs/model.md
    §19): ``exertions_per_cycle`` exertions of ``exertion_duration_s`` every
    ``cycle_time_s``."""

    model_config = ConfigDict(
        strict=True,
        extra="forbid",
        frozen=True,
        allow_inf_nan=False,
        json_schema_extra={
            "examples": [{"cycle_time_s": 20.0, "exertions_per_cycle": 2, "exertion_duration_s": 4}]
        },
    )

    cycle_time_s: Annotated[
        float,
        Field(
            gt=0.0,
            le=fatigue_mod.CYCLE_TIME_MAX_S,
            description="Time of one work cycle. Above 0, at most "
            f"{_fmt(fatigue_mod.CYCLE_TIME_MAX_S)} s, and at most workday_s.",
            json_schema_extra={"x-unit": "s"},
        ),
    ]
    exertions_per_cycle: Annotated[
        int,
        Field(
            ge=fatigue_mod.EXERTIONS_RANGE[0],
            le=fatigue_mod.EXERTIONS_RANGE[1],
            description="How many times the posture is held in one cycle. An integer from "
            f"{fatigue_mod.EXERTIONS_RANGE[0]} to {fatigue_mod.EXERTIONS_RANGE[1]}.",
        ),
        BeforeValidator(integral),
    ]
    exertion_duration_s: Annotated[
        float,
        Field(
            gt=0.0,
            le=fatigue_mod.CYCLE_TIME_MAX_S,
            description="How long each exertion lasts; all the exertions must fit in the "
            "cycle (exertions_per_cycle × exertion_duration_s ≤ cycle_time_s). Above 0 s.",
            json_schema_extra={"x-unit": "s"},
        ),
    ]
    workday_s: Annotated[
        float,
        Field(
            ge=fatigue_mod.WORKDAY_RANGE_S[0],
            le=fatigue_mod.WORKDAY_RANGE_S[1],
            description="Length of the working day (Potvin's 1/workday term). Range "
            f"{_fmt(fatigue_mod.WORKDAY_RANGE_S[0])} to "
            f"{_fmt(fatigue_mod.WORKDAY_RANGE_S[1])} s; default "
            f"{_fmt(fatigue_mod.WORKDAY_DEFAULT_S)} s (8 hours).",
            json_schema_extra={"x-unit": "s"},
        ),
    ] = fatigue_mod.WORKDAY_DEFAULT_S

    @model_validator(mode="after")
    def _fits(self) -> FatigueOptions:
        if self.cycle_time_s > self.workday_s:
            raise PydanticCustomError(
                "fatigue_fit",
                f"a cycle of {_fmt(self.cycle_time_s)} s is longer than the working day of "
                f"{_fmt(self.workday_s)} s (a duty cycle is of a cycle repeated in the day)",
                {"field": "cycle_time_s", "accepted": "cycle_time_s ≤ workday_s"},
            )
        busy_s = self.exertions_per_cycle * self.exertion_duration_s
        if busy_s > self.cycle_time_s * (1.0 + fatigue_mod.FIT_TOLERANCE):
            raise PydanticCustomError(
                "fatigue_fit",
                f"{self.exertions_per_cycle} exertions of {_fmt(self.exertion_duration_s)} s "
                f"({_fmt(busy_s)} s) do not fit in a cycle of {_fmt(self.cycle_time_s)} s",
                {
                    "field": "exertion_duration_s",
                    "accepted": "exertions_per_cycle × exertion_duration_s ≤ cycle_time_s",
                },
            )
        return self

    @property
    def duty_cycle(self) -> float:
        """DC = exertions × duration / cycle time (a fraction)."""
        return self.exertions_per_cycle * self.exertion_duration_s / self.cycle_time_s


class Options(RequestModel):
    """How to analyse; every option has a default."""

    limits: LimitsChoice = Field(
        default="niosh",
        description="Compression limits (action, maximum) for the verdicts: "
        f"{NIOSH_TEXT}, {THREEDSSPP_TEXT}, or your own pair.",
    )
    trunk: TrunkSize | None = Field(
        default=None,
        description="Trunk size at L4/L5; absent = scaled from the subject's stature and mass.",
    )
    intensity_cap_n_per_cm2: float = quantity(
        K.INTENSITY_CAP_RANGE_N_PER_CM2,
        "N/cm²",
        "Largest muscle stress of the L4/L5 minimum-compression solution (σ_max).",
        default=K.INTENSITY_CAP_DEFAULT_N_PER_CM2,
    )
    support: Support = Field(default="both", description="Which feet stand on the ground.")
    strength: StrengthOptions | None = Field(
        default=None,
        description="Joint strength (docs/model.md §15): the population's age group, your "
        "own tables for joints without a sourced default, and the design / upper limits. "
        "Absent: 18-25, the default lower-limb population, NIOSH 1981 limits.",
    )
    fatigue: FatigueOptions | None = Field(
        default=None,
        description="Localized fatigue (docs/model.md §19): the duty cycle over a working "
        "day; absent: no fatigue answer and no fatigue criterion.",
    )

    @property
    def limits_n(self) -> tuple[float, float]:
        """(action, maximum) compression limits, N."""
        lim = self.limits
        if isinstance(lim, CustomLimits):
            return lim.action_n, lim.maximum_n
        return NAMED_LIMITS_N[lim]


class Task(RequestModel):
    """One task: a subject in a posture holding loads. `POST /v1/analyses`.

    The posture is given either as Michigan angles (`posture`) or as joint centres
    (`landmarks`, with an optional `landmark_frame`), exactly one of them.
    """

    model_config = ConfigDict(
        json_schema_extra={
            "oneOf": [
                {
                    "required": ["posture"],
                    "properties": {
                        "posture": {"not": {"type": "null"}},
                        "landmarks": {"type": "null"},
                        "landmark_frame": {"type": "null"},
                    },
                },
                {
                    "required": ["landmarks"],
                    "properties": {
                        "landmarks": {"not": {"type": "null"}},
                        "posture": {"type": "null"},
                    },
                },
            ],
        }
    )

    subject: Subject
    posture: Posture | None = Field(
        default=None,
        description="Michigan posture angles (docs/model.md §3); give this or landmarks.",
    )
    landmarks: Landmarks | None = Field(
        default=None,
        description="The 12 joint centres instead of posture angles (docs/model.md §13), "
        "as motion capture or a pose estimator gives them; the analysis then reports the "
        "derived posture and how the measured link lengths fit the model's.",
    )
    landmark_frame: LandmarkFrame | None = Field(
        default=None,
        description="The lab frame of landmarks (up axis, units); absent: Z up, metres.",
    )
    hand_loads: HandLoads | None = Field(default=None, description="Absent = no hand loads.")
    options: Options | None = Field(default=None, description="Absent = every default.")
    name: Annotated[str | None, AfterValidator(_printable_name)] = Field(
        default=None,
        max_length=K.TASK_NAME_MAX_LENGTH,
        description="What the task is called (shown in its report and echoed in the "
        f"analysis). At most {K.TASK_NAME_MAX_LENGTH} characters, on one line: no control "
        "characters (tab, line end, NUL, …) or bidirectional overrides.",
        # the rule of _printable_name, stated for the schema (its own error names the
        # character; a pattern's would not)
        json_schema_extra={"pattern": NAME_PATTERN},
    )
    _derived: Posture | None = PrivateAttr(default=None)
    _body: BodyFrame | None = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _one_posture(self) -> Task:
        accepted = "posture (Michigan angles) or landmarks (12 joint centres), one of them"
        if self.posture is not None and self.landmarks is not None:
            raise PydanticCustomError(
                "posture_form",
                "give either posture or landmarks, not both",
                {"field": "landmarks", "accepted": accepted},
            )
        if self.landmarks is None:
            if self.posture is None:
                raise PydanticCustomError(
                    "posture_form", "is required", {"field": "posture", "accepted": accepted}
                )
            if self.landmark_frame is not None:
                raise PydanticCustomError(
                    "posture_form",
                    "is only for landmarks",
                    {"field": "landmark_frame", "accepted": "no landmark_frame with posture"},
                )
            return self
        frame = self.landmark_frame or _LAB
        derived = derive_posture(self.landmarks.array()[None], frame.up, frame.units)
        error = derived.errors[0]
        if error is not None:
            raise PydanticCustomError(
                "landmarks", error.message, {"pointer": error.pointer, "accepted": error.accepted}
            )
        self._derived = Posture.model_validate(derived.posture(0))
        self._body = derived.body  # the landmarks' body frame, once: the fit report uses it
        return self

    @property
    def angles(self) -> Posture:
        """The Michigan posture: as given, or derived from the landmarks (§13)."""
        posture = self.posture if self._derived is None else self._derived
        assert posture is not None  # the validator requires one of them
        return posture

    @property
    def landmark_body(self) -> BodyFrame | None:
        """The landmarks in the body frame (§13.2) as derived when the task was validated, a
        batch of one; None for a task given by posture angles."""
        return self._body

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | Task) -> Task:
        """The task from the JSON shape of ``POST /v1/analyses``; InvalidInput lists every
        bad field (pointer, message, accepted), as the HTTP API does."""
        return validate(cls, data)

    @property
    def loads(self) -> HandLoads:
        """The hand loads, none when absent."""
        return self.hand_loads if self.hand_loads is not None else _NO_LOADS

    @property
    def settings(self) -> Options:
        """The options, every default when absent."""
        return self.options if self.options is not None else _DEFAULTS


_LAB = LandmarkFrame()
_NO_LOADS = HandLoads()
_DEFAULTS = Options()


class L4L5Load(RequestModel):
    """The L4/L5 load in the local frame of docs/model.md §7 (lateral right, anterior,
    axial up)."""

    force_n: L4L5Force = Field(
        description="Resultant force at L4/L5 of everything above it (docs/model.md §1), "
        "local frame [lateral, anterior, axial]; an upright trunk carrying 450 N is [0, 0, -450]. "
        f"Each component from {-K.L4L5_FORCE_LIMIT_N:g} to {K.L4L5_FORCE_LIMIT_N:g} N [N].",
        json_schema_extra={"x-unit": "N"},
    )
    moment_nm: L4L5Moment = Field(
        description="Resultant moment at L4/L5 about the joint centre, local frame "
        "[lateral, anterior, axial]; a forward-held load gives a negative lateral "
        "component (flexing). "
        f"Each component from {-K.L4L5_MOMENT_LIMIT_NM:g} to {K.L4L5_MOMENT_LIMIT_NM:g} N·m "
        "[N·m].",
        json_schema_extra={"x-unit": "N·m"},
    )
    trunk: TrunkSize
    intensity_cap_n_per_cm2: float = quantity(
        K.INTENSITY_CAP_RANGE_N_PER_CM2,
        "N/cm²",
        "Largest muscle stress of the minimum-compression solution (σ_max).",
        default=K.INTENSITY_CAP_DEFAULT_N_PER_CM2,
    )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | L4L5Load) -> L4L5Load:
        """The load from the JSON shape of ``POST /v1/lowback/l4l5``; InvalidInput if bad."""
        return validate(cls, data)


Criterion = Literal[CRITERIA]  # type: ignore[valid-type]


class MaxLoadRequest(RequestModel):
    """A task and the criteria its hand load must keep (docs/model.md §17)."""

    task: Task
    criteria: list[Criterion] | None = Field(  # type: ignore[valid-type]
        default=None,
        min_length=1,
        max_length=len(CRITERIA),
        description="Which criteria the load must keep: compression (governing compression "
        "below the action limit), strength (every joint with a percent capable at or above "
        "the design limit), balance (acceptable), fatigue (sustainable, docs/model.md §19; "
        "needs the task's options.fatigue). Absent: all three, and fatigue when the task "
        "has options.fatigue.",
    )

    @model_validator(mode="after")
    def _fatigue_needs_options(self) -> MaxLoadRequest:
        if self.criteria and "fatigue" in self.criteria and self.task.settings.fatigue is None:
            raise PydanticCustomError(
                "fatigue_criterion",
                "the fatigue criterion needs the task's options.fatigue",
                {"field": "criteria", "accepted": "fatigue only with task.options.fatigue"},
            )
        return self

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | MaxLoadRequest) -> MaxLoadRequest:
        """The request from the JSON shape of ``POST /v1/analyses:max-load``."""
        return validate(cls, data)
