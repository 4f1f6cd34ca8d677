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

from ssp_core.balance import STATUSES as BALANCE_STATUSES
from ssp_core.encode import WARNING_ITEMS
from ssp_core.limits import VERDICTS
from ssp_core.linkage import JOINTS
from ssp_core.lowback.schultz import MUSCLE_NAMES
from ssp_core.task import (  # noqa: F401  (re-exported: the request bodies)
    CustomLimits,
    HandLoad,
    HandLoads,
    L4L5Load,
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
    """A posture the model can analyse but that deserves a second look (docs/model.md §3)."""

    code: _literal(tuple(dict.fromkeys(w["code"] for w in WARNING_ITEMS)))  # type: ignore[valid-type]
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


class Status(ResponseModel):
    status: Literal["ok", "ready"] = Field(description="ok (alive) or ready.")
