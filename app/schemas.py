"""The HTTP shapes (pydantic v2) beyond the core's own input models.

Requests are the core's models (:mod:`ssp_core.task`: one set of rules for HTTP and
Python), re-exported here for the routes. Responses are declared here for the schema
only (the routes send what :mod:`ssp_core.encode` builds) and the tests validate real
responses against them; the names of joints, muscles, verdicts, balance statuses and
warnings come from the core's tuples, so schema and answers cannot drift apart. Units
are in every name that has one and in each field's ``x-unit``; vectors ``[x, y, z]`` are
in the global frame of docs/model.md §1 (+X right, +Y forward, +Z up, origin on the floor
between the ankles).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, RootModel, create_model

from ssp_core import fatigue as fatigue_mod
from ssp_core import landmarks as landmarks_mod
from ssp_core import maxload as maxload_mod
from ssp_core import strength as strength_mod
from ssp_core import summary as summary_mod
from ssp_core.balance import STATUSES as BALANCE_STATUSES
from ssp_core.data import constants as K
from ssp_core.encode import WARNING_CODES
from ssp_core.limits import VERDICTS
from ssp_core.linkage import JOINTS
from ssp_core.lowback.schultz import MUSCLE_NAMES
from ssp_core.motion import Motion
from ssp_core.task import (  # noqa: F401  (re-exported: the request bodies)
    CustomLimits,
    HandLoad,
    HandLoads,
    L4L5Load,
    MaxLoadRequest,
    Options,
    Posture,
    Segment,
    Side,
    Subject,
    Task,
    Trunk,
    TrunkSize,
)


def _literal(names: tuple[str, ...]) -> Any:
    return Literal[names]  # type: ignore[valid-type]


def measured(unit: str, text: str, **kw: Any) -> Any:
    """An output quantity with its unit."""
    return Field(
        description=f"{text} [{unit}]" if unit else text,
        json_schema_extra={"x-unit": unit} if unit else None,
        **kw,
    )


class ResponseModel(BaseModel):
    model_config = ConfigDict(extra="forbid")


Finite = Annotated[float, Field(allow_inf_nan=False)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Point2 = Annotated[list[float], Field(min_length=2, max_length=2)]


def _as_given(value: Any) -> Any:
    return value


# Documented as a Task, validated later one by one, so that a bad item fails alone.
DeferredTask = Annotated[Any, PlainValidator(_as_given, json_schema_input_type=Task)]
# Documented as a Motion, validated by the route (app.routes.motions.validated_motion):
# its 422 is built from the first errors alone, where FastAPI made a Python object of
# every one (a million unknown keys held the event loop ~20 s)
DeferredMotion = Annotated[Any, PlainValidator(_as_given, json_schema_input_type=Motion)]


class Batch(BaseModel):
    """Many tasks; each item is validated and answered on its own."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    items: list[DeferredTask] = Field(
        description="The tasks, at most 10 000 by default (the service's SSP_BATCH_MAX_ITEMS). "
        "A bad item gets its own error in the response; the others are analysed."
    )


# --- the analysis (response) ---------------------------------------------------------------

if TYPE_CHECKING:  # the names are the core's, known at run time only
    Verdict = str
else:
    Verdict = _literal(VERDICTS)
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
    """A joint centre and the load on it (docs/model.md §1: of the part beyond the joint)."""

    position_m: Vec3 = measured("m", "Joint centre [x, y, z], global frame.")
    force_n: Vec3 = measured("N", "Resultant force [x, y, z] of the far side, global frame.")
    moment_nm: Vec3 = measured("N·m", "Resultant moment [x, y, z] about the joint centre.")


if TYPE_CHECKING:
    Joints = ResponseModel
else:
    Joints = create_model(
        "Joints",
        __base__=ResponseModel,
        __doc__="Every joint of the link model.",
        **{name: (JointLoad, ...) for name in JOINTS},
    )


class L5S1(ResponseModel):
    """Chaffin's sagittal back model at L5/S1 (docs/model.md §6)."""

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


def _muscle_title(name: str) -> str:
    return name.replace("_", " ").capitalize() + "."


if TYPE_CHECKING:
    Muscles = ResponseModel
else:
    Muscles = create_model(
        "Muscles",
        __base__=ResponseModel,
        __doc__="Force of each muscle equivalent (docs/model.md §7); null if the solver failed.",
        **{name: (float | None, measured("N", _muscle_title(name))) for name in MUSCLE_NAMES},
    )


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
    """The L4/L5 load (docs/model.md §1) in the local frame; what POST /v1/lowback/l4l5 takes."""

    force_n: Vec3 = measured("N", "Force [lateral, anterior, axial].")
    moment_nm: Vec3 = measured("N·m", "Moment [lateral, anterior, axial].")


class TrunkUsed(ResponseModel):
    depth_m: float = measured("m", "Trunk depth D_t used.")
    width_m: float = measured("m", "Trunk width W_t used.")


class L4L5(ResponseModel):
    """The Schultz–Andersson five-muscle-pair model at L4/L5 (docs/model.md §7)."""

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
    """The ground reaction (docs/model.md §5)."""

    reaction_n: Vec3 = measured("N", "Total ground reaction [x, y, z].")
    free_moment_nm: float = measured("N·m", "Free vertical moment T_z.")
    feet: Feet


class LoadShare(ResponseModel):
    right: float = Field(ge=0, le=1, description="Share of the ground reaction on the right foot.")
    left: float = Field(ge=0, le=1, description="Share on the left foot.")


class Balance(ResponseModel):
    """Balance (docs/model.md §9)."""

    status: _literal(BALANCE_STATUSES) = Field(  # type: ignore[valid-type]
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
    """The equilibrium audit (docs/model.md §10)."""

    max_force_residual_n: float = measured("N", "Largest force residual over the free bodies.")
    max_moment_residual_nm: float = measured("N·m", "Largest moment residual.")


class PostureWarning(ResponseModel):
    """Something the model can analyse but that deserves a second look: a posture
    (docs/model.md §3), a strength curve past its end (§15), off-sagittal moments at
    L5/S1 (§16), unchecked upper-body strength in a maximum load (§17)."""

    code: _literal(WARNING_CODES) = Field(  # type: ignore[valid-type]
        description="What the warning is about; a stable name to test for."
    )
    message: str
    field: str = Field(description="JSON pointer into the task to the field concerned.")


class FitLink(ResponseModel):
    measured_m: float = measured("m", "The length between the landmarks.")
    model_m: float = measured("m", "The model's length for this subject (docs/model.md §2).")


if TYPE_CHECKING:
    LandmarkFit = ResponseModel
else:
    LandmarkFit = create_model(
        "LandmarkFit",
        __base__=ResponseModel,
        __doc__="Measured against model link lengths (docs/model.md §13.7).",
        **{name: (FitLink, ...) for name in landmarks_mod.FIT_LINKS},
    )


class StrengthEntry(ResponseModel):
    """One joint's strength demand and the share of the population that can meet it
    (docs/model.md §15); the numbers are null where no population table applies."""

    direction: _literal(strength_mod.DIRECTIONS) = Field(  # type: ignore[valid-type]
        description="The direction the demand's sign selects (the muscles' action)."
    )
    angle_deg: float | None = measured(
        "deg", "The joint angle the strength curve is read at (legs; null elsewhere)."
    )
    demand_nm: float = measured(
        "N·m", "The moment the muscles must supply on this axis, signed (§15.1)."
    )
    mean_nm: float | None = measured("N·m", "Mean strength of the population.")
    sd_nm: float | None = measured("N·m", "Standard deviation of that strength.")
    percent_capable: float | None = Field(
        description="Percent of the population strong enough, 100 Φ((mean − |demand|) / sd)."
    )
    verdict: _literal(strength_mod.VERDICTS) | None = Field(  # type: ignore[valid-type]
        description="Against the design and upper limits (NIOSH 1981 by default)."
    )
    source: _literal(strength_mod.SOURCES) | None = Field(  # type: ignore[valid-type]
        description="Whose table: anderson_2007 (the default lower-limb population), "
        "request (options.strength.tables), or null (none)."
    )


if TYPE_CHECKING:
    StrengthEntries = ResponseModel
else:
    StrengthEntries = create_model(
        "StrengthEntries",
        __base__=ResponseModel,
        __doc__="Joint strength, entry by entry (docs/model.md §15).",
        **{name: (StrengthEntry, ...) for name in strength_mod.ENTRIES},
    )


class Summary(ResponseModel):
    """One answer (docs/model.md §16): the governing compression, the weakest joint and
    the balance, and the status they give together."""

    compression_n: float | None = measured(
        "N", "The larger of L5/S1 and L4/L5 (minimum intensity) compression."
    )
    compression_model: _literal(summary_mod.COMPRESSION_MODELS) = Field(  # type: ignore[valid-type]
        description="Which model gives it."
    )
    compression_verdict: Verdict | None = Field(description=VERDICT_TEXT)
    weakest_joint: _literal(strength_mod.ENTRIES) | None = Field(  # type: ignore[valid-type]
        description="The strength entry with the lowest percent capable (null: none has one)."
    )
    weakest_percent_capable: float | None = Field(description="Its percent capable.")
    strength_verdict: _literal(strength_mod.VERDICTS) | None = Field(  # type: ignore[valid-type]
        description="Its verdict."
    )
    balance: _literal(BALANCE_STATUSES) = Field(description="The balance status.")  # type: ignore[valid-type]
    status: _literal(summary_mod.STATUSES) = Field(  # type: ignore[valid-type]
        description="acceptable: compression below the action limit, every joint at or above "
        "the design limit, balance acceptable; unacceptable: compression above the maximum "
        "limit (or beyond the L4/L5 muscles' capacity), a joint below the upper limit or "
        "balance unacceptable; caution otherwise."
    )
    limiting: _literal(summary_mod.CRITERIA) | None = Field(  # type: ignore[valid-type]
        description="The first of compression, strength, balance, fatigue at the status's "
        "level (null when acceptable)."
    )
    fatigue: _literal(fatigue_mod.VERDICTS) | None = Field(  # type: ignore[valid-type]
        description="The fatigue verdict, a fourth criterion (docs/model.md §19.8): "
        "sustainable (level 0), exceeds_for_weak (caution), exceeds_for_average "
        "(unacceptable); null without options.fatigue."
    )


class FatigueLevel(ResponseModel):
    """One strength level of an entry (docs/model.md §19)."""

    strength_percentile: Literal[5, 25, 50] = Field(
        description="The percentile of the population's strength: 5, 25 or 50."
    )
    strength_nm: float = measured("N·m", "That strength, max(mean + z sd, 0).")
    percent_mvc: float | None = measured(
        "%", "The demand as a percent of that strength (null: no strength for a demand)."
    )
    max_duty_cycle_percent: float = measured(
        "%", "Potvin's maximum acceptable duty cycle at that effort (0 at or above 100 %)."
    )
    max_duration_s: float | None = measured(
        "s",
        "Frey-Law & Avin's endurance time of one exertion (0 at or above 100 %; null under "
        "10 %, below the curves' data: no limit).",
    )
    exceeded: bool = Field(
        description="The duty cycle is above the maximum, or one exertion is longer than "
        "the endurance time."
    )


class FatigueEntry(ResponseModel):
    """One strength entry with a population, at three strength levels."""

    direction: _literal(strength_mod.DIRECTIONS) = Field(  # type: ignore[valid-type]
        description="The strength entry's direction."
    )
    demand_nm: float = measured("N·m", "The strength entry's demand, signed.")
    endurance_source: _literal(fatigue_mod.CURVES) = Field(  # type: ignore[valid-type]
        description="The endurance curve used (general: the pooled curve, for the hip)."
    )
    levels: list[FatigueLevel] = Field(
        min_length=3, max_length=3, description="The 5th, 25th and 50th percentile levels."
    )


class FatigueAnswer(ResponseModel):
    """Localized fatigue over the working day (docs/model.md §19); only with
    options.fatigue."""

    duty_cycle_percent: float = measured("%", "Exertions × duration / cycle time.")
    verdict: _literal(fatigue_mod.VERDICTS) = Field(  # type: ignore[valid-type]
        description="exceeds_for_average: an entry is exceeded at the 50th percentile; "
        "exceeds_for_weak: at the 5th or 25th only; sustainable otherwise."
    )
    limiting_joint: _literal(strength_mod.ENTRIES) | None = Field(  # type: ignore[valid-type]
        description="The entry with the smallest maximum duty cycle at the 25th percentile "
        "(null: no entry has a population)."
    )
    entries: dict[_literal(strength_mod.ENTRIES), FatigueEntry] = Field(  # type: ignore[valid-type]
        description="Each strength entry with a population, in the strength entries' order."
    )


class Analysis(ResponseModel):
    """The full analysis of one task."""

    subject: SubjectOut
    joints: Joints
    low_back: LowBack
    limits: LimitsUsed
    ground: Ground
    balance: Balance
    equilibrium: Equilibrium
    strength: StrengthEntries
    summary: Summary
    warnings: list[PostureWarning]
    posture: Posture | None = Field(
        default=None,
        description="Only for a task given by landmarks: the Michigan posture derived from "
        "them (docs/model.md §13), the same shape as a task's posture.",
    )
    landmark_fit: LandmarkFit | None = Field(
        default=None,
        description="Only for a task given by landmarks: each link's length measured from "
        "them against the model's own (the model keeps its own lengths; §13.7).",
    )
    fatigue: FatigueAnswer | None = Field(
        default=None, description="Only with options.fatigue (docs/model.md §19)."
    )
    name: str | None = Field(default=None, description="The task's name, when it has one.")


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
    """Stature and body mass at P5, P50, P95 (docs/model.md §2)."""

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
    """The link model's segments (docs/model.md §2)."""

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
    """The Schultz–Andersson muscle equivalents (docs/model.md §7)."""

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
    strength: dict[str, Any] = Field(
        description="The default joint strength population (docs/model.md §15): Anderson, "
        "Madigan & Nussbaum 2007 coefficients by joint direction, sex and age group, and "
        "the NIOSH 1981 design and upper limits, with their sources."
    )


class Status(ResponseModel):
    status: Literal["ok", "ready"] = Field(description="ok (alive) or ready.")


class MaxLoadHands(ResponseModel):
    right: float = measured("N", "The right hand's share of the load.")
    left: float = measured("N", "The left hand's share of the load.")


class MaxLoadResponse(ResponseModel):
    """The maximum acceptable hand load (docs/model.md §17)."""

    max_total_n: float = measured("N", "The largest total hand load that keeps the criteria.")
    hands: MaxLoadHands
    binding: _literal((*summary_mod.CRITERIA, *maxload_mod.CAP_REASONS)) = Field(  # type: ignore[valid-type]
        description="What stops it: the criterion that fails just above "
        f"({', '.join(summary_mod.CRITERIA)}), or the cap ({maxload_mod.CAP_REASONS[0]}: "
        f"{K.HAND_LOAD_MAX_N:g} N on the most loaded hand; {maxload_mod.CAP_REASONS[1]}: "
        "the loads would lift the subject off the ground)."
    )
    evaluations: int = Field(description="Analyses the search took (1 + 64 + bisection).")
    analysis: Analysis = Field(description="The full analysis at the maximum load.")
