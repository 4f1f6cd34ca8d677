"""The HTTP shapes (pydantic v2): what the service accepts and what it answers.

Requests are validated here, strictly: JSON numbers only, no NaN or infinity, no
unknown fields; every range comes from :mod:`ssp_core.data.constants`. Responses are
declared here for the schema only (the routes send the core's dicts as they are) and
the tests validate real responses against them. Units are in every name that has
one and in each field's ``x-unit``; vectors ``[x, y, z]`` are in the global frame of
MODEL.md §1 (+X right, +Y forward, +Z up, origin on the floor between the ankles).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PlainValidator,
    RootModel,
    Tag,
    model_validator,
)
from pydantic_core import PydanticCustomError

from ssp_core.data import constants as K


def _fmt(x: float) -> str:
    return f"{x:g}"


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


def measured(unit: str, text: str, **kw: Any) -> Any:
    """An output quantity with its unit."""
    return Field(
        description=f"{text} [{unit}]" if unit else text,
        json_schema_extra={"x-unit": unit} if unit else None,
        **kw,
    )


class RequestModel(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class ResponseModel(BaseModel):
    model_config = ConfigDict(extra="forbid")


Finite = Annotated[float, Field(allow_inf_nan=False)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Point2 = Annotated[list[float], Field(min_length=2, max_length=2)]
L4L5Force = Annotated[
    list[Annotated[float, Field(ge=-K.L4L5_FORCE_LIMIT_N, le=K.L4L5_FORCE_LIMIT_N)]],
    Field(min_length=3, max_length=3),
]
L4L5Moment = Annotated[
    list[Annotated[float, Field(ge=-K.L4L5_MOMENT_LIMIT_NM, le=K.L4L5_MOMENT_LIMIT_NM)]],
    Field(min_length=3, max_length=3),
]


# --- the task (request of POST /v1/analyses) ------------------------------------------------


class Subject(RequestModel):
    """Sex with either a population `percentile` or both `stature_m` and `mass_kg`."""

    sex: Literal["male", "female"] = Field(description="Sex of the population or subject.")
    percentile: float | None = quantity(
        K.PERCENTILE_RANGE,
        "",
        "Population percentile of stature and body mass (3DSSPP population, MODEL.md §2); "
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


class Segment(RequestModel):
    """Direction of an arm segment: elevation and azimuth (MODEL.md §3)."""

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
    """The hip-centre to shoulder-centre axis and the shoulder line (MODEL.md §3)."""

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
    """Trunk depth and width at L4/L5 for the Schultz–Andersson model (MODEL.md §7)."""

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
    support: Literal["both", "right", "left"] = Field(
        default="both", description="Which feet stand on the ground."
    )


class Task(RequestModel):
    """One task: a subject in a posture holding loads. `POST /v1/analyses`."""

    subject: Subject
    posture: Posture
    hand_loads: HandLoads | None = Field(default=None, description="Absent = no hand loads.")
    options: Options | None = Field(default=None, description="Absent = every default.")


def _as_given(value: Any) -> Any:
    return value


# Documented as a Task, validated later one by one, so that a bad item fails alone.
DeferredTask = Annotated[Any, PlainValidator(_as_given, json_schema_input_type=Task)]


class Batch(RequestModel):
    """Many tasks; each item is validated and answered on its own."""

    items: list[DeferredTask] = Field(
        description="The tasks, at most 10 000 by default (the service's SSP_BATCH_MAX_ITEMS). "
        "A bad item gets its own error in the response; the others are analysed."
    )


class L4L5Load(RequestModel):
    """The L4/L5 load in the local frame of MODEL.md §7: (lateral right, anterior, axial up)."""

    force_n: L4L5Force = measured(
        "N",
        "Resultant force at L4/L5 of everything above it (MODEL.md §1), local frame "
        "[lateral, anterior, axial]; an upright trunk carrying 450 N is [0, 0, -450]. "
        f"Each component from {-K.L4L5_FORCE_LIMIT_N:g} to {K.L4L5_FORCE_LIMIT_N:g} N.",
    )
    moment_nm: L4L5Moment = measured(
        "N·m",
        "Resultant moment at L4/L5 about the joint centre, local frame [lateral, anterior, "
        "axial]; a forward-held load gives a negative lateral component (flexing). "
        f"Each component from {-K.L4L5_MOMENT_LIMIT_NM:g} to {K.L4L5_MOMENT_LIMIT_NM:g} N·m.",
    )
    trunk: TrunkSize
    intensity_cap_n_per_cm2: float = quantity(
        K.INTENSITY_CAP_RANGE_N_PER_CM2,
        "N/cm²",
        "Largest muscle stress of the minimum-compression solution (σ_max).",
        default=K.INTENSITY_CAP_DEFAULT_N_PER_CM2,
    )


# --- the analysis (response) ---------------------------------------------------------------

Verdict = Literal["below_action_limit", "above_action_limit", "above_maximum_permissible_limit"]
VERDICT_TEXT = (
    "Compression against the limits: below the action limit; between the two "
    "(hazardous for some workers); above the maximum permissible limit (hazardous for most)."
)


class SubjectOut(ResponseModel):
    sex: Literal["male", "female"]
    percentile: float | None = Field(description="The percentile given, or null.")
    stature_m: float = measured("m", "Stature used.")
    mass_kg: float = measured("kg", "Body mass used.")


class JointLoad(ResponseModel):
    """A joint centre and the load on it (MODEL.md §1: of the part beyond the joint)."""

    position_m: Vec3 = measured("m", "Joint centre [x, y, z], global frame.")
    force_n: Vec3 = measured("N", "Resultant force [x, y, z] of the far side, global frame.")
    moment_nm: Vec3 = measured("N·m", "Resultant moment [x, y, z] about the joint centre.")


class Joints(ResponseModel):
    """Every joint of the link model."""

    right_hand: JointLoad
    right_elbow: JointLoad
    right_shoulder: JointLoad
    left_hand: JointLoad
    left_elbow: JointLoad
    left_shoulder: JointLoad
    l4l5: JointLoad
    l5s1: JointLoad
    hip_center: JointLoad
    right_hip: JointLoad
    right_knee: JointLoad
    right_ankle: JointLoad
    left_hip: JointLoad
    left_knee: JointLoad
    left_ankle: JointLoad


class L5S1(ResponseModel):
    """Chaffin's sagittal back model at L5/S1 (MODEL.md §6)."""

    compression_n: float = measured("N", "Disc compression (positive presses the disc).")
    shear_anterior_n: float = measured("N", "Shear along the disc, positive: upper body forward.")
    shear_lateral_n: float = measured("N", "Lateral shear, positive: upper body to the right.")
    erector_force_n: float = measured("N", "Erector spinae force (5 cm behind the disc centre).")
    rectus_force_n: float = measured("N", "Rectus abdominis force (10 cm in front).")
    abdominal_force_n: float = measured("N", "Abdominal force F_A from the abdominal pressure.")
    abdominal_pressure_pa: float = measured("Pa", "Abdominal pressure P_A (after the limit).")
    extension_moment_nm: float = measured(
        "N·m", "Extension demand E = -M_x (forward loads: positive)."
    )
    lateral_bending_moment_nm: float = measured("N·m", "Moment about the anterior shear axis.")
    twisting_moment_nm: float = measured("N·m", "Moment about the compression axis.")
    disc_tilt_deg: float = measured("deg", "Disc tilt β = 40° + pelvic rotation.")
    verdict: Verdict = Field(description=VERDICT_TEXT)


class Muscles(ResponseModel):
    """Force of each muscle equivalent (MODEL.md §7); null if the solver failed."""

    right_erector_spinae: float | None = measured("N", "Right erector spinae.")
    right_rectus_abdominis: float | None = measured("N", "Right rectus abdominis.")
    right_internal_oblique: float | None = measured("N", "Right internal oblique.")
    right_external_oblique: float | None = measured("N", "Right external oblique.")
    right_latissimus_dorsi: float | None = measured("N", "Right latissimus dorsi.")
    left_erector_spinae: float | None = measured("N", "Left erector spinae.")
    left_rectus_abdominis: float | None = measured("N", "Left rectus abdominis.")
    left_internal_oblique: float | None = measured("N", "Left internal oblique.")
    left_external_oblique: float | None = measured("N", "Left external oblique.")
    left_latissimus_dorsi: float | None = measured("N", "Left latissimus dorsi.")


class Solution(ResponseModel):
    """One solution of the Schultz–Andersson linear programs (numbers null if unsolved)."""

    compression_n: float | None = measured("N", "Disc compression.")
    shear_anterior_n: float | None = measured(
        "N", "Anterior shear on the disc (the sense of L5/S1)."
    )
    shear_lateral_n: float | None = measured(
        "N", "Lateral shear on the disc, positive to the right."
    )
    intensity_n_per_cm2: float | None = measured("N/cm²", "Largest muscle stress, max F_i / A_i.")
    exceeds_capacity: bool = Field(
        description="True when the least possible stress σ* exceeds intensity_cap_n_per_cm2."
    )
    status: Literal["solved", "solver_failed"] = Field(description="Whether the solver succeeded.")
    solver_status: str = Field(description="The solver's own status (Clarabel).")
    muscles_n: Muscles


class LoadLocal(ResponseModel):
    """The L4/L5 load (MODEL.md §1) in the local frame; what POST /v1/lowback/l4l5 takes."""

    force_n: Vec3 = measured("N", "Force [lateral, anterior, axial].")
    moment_nm: Vec3 = measured("N·m", "Moment [lateral, anterior, axial].")


class TrunkUsed(ResponseModel):
    depth_m: float = measured("m", "Trunk depth D_t used.")
    width_m: float = measured("m", "Trunk width W_t used.")


class L4L5(ResponseModel):
    """The Schultz–Andersson five-muscle-pair model at L4/L5 (MODEL.md §7)."""

    min_intensity: Solution = Field(description="Minimum intensity (the headline result).")
    min_compression: Solution = Field(description="Minimum compression.")
    verdict: Verdict | None = Field(
        description=VERDICT_TEXT + " Of the minimum-intensity solution; null if unsolved."
    )
    load_local: LoadLocal
    trunk: TrunkUsed


class LowBack(ResponseModel):
    l5s1: L5S1
    l4l5: L4L5


class LimitsUsed(ResponseModel):
    action_n: float = measured("N", "Action limit used.")
    maximum_n: float = measured("N", "Maximum permissible limit used.")


class Foot(ResponseModel):
    force_n: Vec3 = measured("N", "Ground reaction on this foot [x, y, z].")
    point_m: Point2 = measured("m", "Where it acts on the floor [x, y].")
    free_moment_nm: float = measured("N·m", "This foot's share of the free vertical moment.")


class Feet(ResponseModel):
    right: Foot
    left: Foot


class Ground(ResponseModel):
    """The ground reaction (MODEL.md §5)."""

    reaction_n: Vec3 = measured("N", "Total ground reaction [x, y, z].")
    free_moment_nm: float = measured("N·m", "Free vertical moment T_z.")
    feet: Feet


class LoadShare(ResponseModel):
    right: float = Field(ge=0, le=1, description="Share of the ground reaction on the right foot.")
    left: float = Field(ge=0, le=1, description="Share on the left foot.")


class Balance(ResponseModel):
    """Balance (MODEL.md §9)."""

    status: Literal["acceptable", "critical", "unacceptable"] = Field(
        description="COP inside the stability region: acceptable; inside the support "
        "polygon only: critical; outside: unacceptable."
    )
    center_of_pressure_m: Point2 = measured("m", "Centre of pressure [x, y].")
    center_of_gravity_m: list[float] = measured(
        "m", "Centre of gravity of the body weights (loads excluded).", min_length=2, max_length=3
    )
    support_polygon_m: list[Point2] = measured(
        "m", "Convex hull of the feet on the ground, counter-clockwise [[x, y], …]."
    )
    stability_region_m: list[Point2] = measured(
        "m", "The support polygon shrunk toward its centroid by 0.9 [[x, y], …]."
    )
    margin_m: float | None = measured(
        "m", "Signed distance from the COP to the support polygon's edge, positive inside."
    )
    load_share: LoadShare
    friction_required: float = Field(
        description="Friction coefficient the feet need, √(R_x² + R_y²) / R_z (dimensionless)."
    )


class Equilibrium(ResponseModel):
    """The equilibrium audit (MODEL.md §10)."""

    max_force_residual_n: float = measured("N", "Largest force residual over the free bodies.")
    max_moment_residual_nm: float = measured("N·m", "Largest moment residual.")


class PostureWarning(ResponseModel):
    """A posture the model can analyse but that deserves a second look (MODEL.md §3)."""

    code: Literal[
        "elbow_angle_small",
        "knee_flexion_large",
        "knee_hyperextended",
        "lateral_bend_large",
        "axial_rotation_large",
        "trunk_flexion_large",
    ]
    message: str
    field: str = Field(description="JSON pointer into the task to the field concerned.")


class Analysis(ResponseModel):
    """The full analysis of one task."""

    subject: SubjectOut
    joints: Joints
    low_back: LowBack
    limits: LimitsUsed
    ground: Ground
    balance: Balance
    equilibrium: Equilibrium
    warnings: list[PostureWarning]


class PartialAnalysis(RootModel[dict[str, Any]]):
    """A subset of an Analysis (the paths named by `fields`), nested as in Analysis."""


class L4L5Response(ResponseModel):
    """Both solutions of the L4/L5 model for the load given."""

    min_intensity: Solution
    min_compression: Solution


# --- problems (RFC 9457) ---------------------------------------------------------------------


class ProblemField(ResponseModel):
    pointer: str | None = Field(
        description='JSON pointer (RFC 6901) into the request body; "" is the whole body; '
        "null when a query parameter is at fault."
    )
    message: str = Field(description="What is wrong.")
    accepted: str = Field(description="What is accepted there.")
    parameter: str | None = Field(default=None, description="The query parameter at fault.")


class Problem(ResponseModel):
    """An error (RFC 9457 problem details), served as application/problem+json."""

    type: str = Field(description="URI of the problem type (urn:ssp:problem:… or about:blank).")
    title: str = Field(description="Short summary of the problem type.")
    status: int = Field(description="HTTP status code.")
    detail: str = Field(description="What went wrong in this occurrence.")
    instance: str | None = Field(default=None, description="The request path.")
    errors: list[ProblemField] = Field(description="Each bad field and what it accepts.")


class BatchResult(ResponseModel):
    index: int = Field(ge=0, description="Position of the task in the request's items.")
    result: Analysis | PartialAnalysis = Field(
        description="The analysis; with the fields parameter, only the fields named."
    )


class BatchError(ResponseModel):
    index: int = Field(ge=0, description="Position of the task in the request's items.")
    error: Problem


class BatchResponse(ResponseModel):
    items: list[BatchResult | BatchError] = Field(description="One per task, in request order.")


# --- reference and health --------------------------------------------------------------------


class Percentiles(ResponseModel):
    p5: float = Field(description="5th percentile.")
    p50: float = Field(description="50th percentile.")
    p95: float = Field(description="95th percentile.")


class PopulationRow(ResponseModel):
    stature_m: Percentiles = measured("m", "Stature.")
    mass_kg: Percentiles = measured("kg", "Body mass.")


class Sexes(ResponseModel):
    male: PopulationRow
    female: PopulationRow


class PopulationTable(ResponseModel):
    """Stature and body mass at P5, P50, P95 (MODEL.md §2)."""

    source: str
    distribution: str = Field(description="How other percentiles are derived.")
    z_95: float = Field(description="Standard normal quantile of 0.95 used by the split normal.")
    z_95_source: str
    sexes: Sexes


class Link(ResponseModel):
    from_: str | None = Field(
        alias="from", description="First-named end (the CoM is measured from it)."
    )
    to: str | None = Field(description="Other end.")
    length_per_stature: float | None = Field(
        description="Length as a fraction of stature; null when derived from the posture."
    )
    weight_per_body_weight: float = Field(description="Weight as a fraction of body weight.")
    com_fraction: float | None = Field(
        description="Centre of mass, fraction of the link from `from`."
    )


class Links(ResponseModel):
    hand_forearm: Link
    upper_arm: Link
    trunk: Link
    pelvis: Link
    upper_leg: Link
    lower_leg: Link
    foot: Link


class Dimensions(ResponseModel):
    """Other body dimensions as fractions of stature."""

    trunk_axis: float = Field(description="Hip centre to shoulder centre.")
    shoulder_width: float = Field(description="Between the shoulder joint centres.")
    hip_width: float = Field(description="Between the hip joint centres.")
    l4l5_above_l5s1: float = Field(description="L4/L5 above L5/S1 along the trunk link.")
    ankle_height: float = Field(description="Ankle above the floor.")
    heel_behind_ankle: float = Field(description="Heel behind the ankle.")
    toe_in_front_of_ankle: float = Field(description="Toe tip in front of the ankle.")
    foot_breadth: float = Field(description="Foot breadth.")


class SegmentTable(ResponseModel):
    """The link model's segments (MODEL.md §2)."""

    source: str
    note: str
    links: Links
    dimensions_per_stature: Dimensions


class ReferenceTrunk(ResponseModel):
    stature_m: float = measured("m", "Reference stature.")
    mass_kg: float = measured("kg", "Reference mass.")
    depth_m: float = measured("m", "Trunk depth at the reference.")
    width_m: float = measured("m", "Trunk width at the reference.")
    scaling: str = Field(description="How depth and width scale with the subject.")


class MuscleGeometry(ResponseModel):
    area_per_depth_width: float = Field(description="Cross-section area / (D_t · W_t).")
    anterior_per_depth: float = Field(description="Centroid, anterior offset / D_t.")
    lateral_per_width: float = Field(description="Centroid, lateral offset / W_t.")
    direction_lan: Vec3 = Field(
        description="Unit pull on the upper body [lateral, anterior, axial], right muscle."
    )


class MuscleSet(ResponseModel):
    erector_spinae: MuscleGeometry
    rectus_abdominis: MuscleGeometry
    internal_oblique: MuscleGeometry
    external_oblique: MuscleGeometry
    latissimus_dorsi: MuscleGeometry


class MuscleTable(ResponseModel):
    """The Schultz–Andersson muscle equivalents (MODEL.md §7)."""

    source: str
    reference_trunk: ReferenceTrunk
    order: list[str] = Field(description="Order of the muscles within a side.")
    muscles: MuscleSet
    direction_note: str


class ReferenceTables(ResponseModel):
    """The tables the model uses, with their sources."""

    population: PopulationTable
    segments: SegmentTable
    muscles: MuscleTable


class Status(ResponseModel):
    status: Literal["ok", "ready"] = Field(description="ok (alive) or ready.")
