"""POST /v1/motions: a lifting motion, frame by frame, static and dynamic (docs/model.md §14)."""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from typing import Annotated, Any, Literal, TypeVar

from fastapi import APIRouter, Body, Depends, Query, Request, Response
from pydantic import BaseModel, Field, ValidationError

import ssp_core
from ssp_core import motion as motion_mod
from ssp_core import parallel
from ssp_core.data import constants as K
from ssp_core.interop import textfile
from ssp_core.validation import field_error as core_field_error
from ssp_core.validation import message, validate

from .. import motion_schemas, schemas
from ..compute import run_chunks, run_core, settings_of
from ..errors import (
    MOTION_TOO_LARGE,
    VALIDATION,
    ProblemError,
    field_error,
    parameter_accepted,
    validation_detail,
)
from ..examples import MOTION_EXAMPLES
from ..metrics import Metrics
from ..openapi import problem_responses
from ..routing import BODY_READERS, BodyReader, JSONResponse, Route

T = TypeVar("T")
CSV_MEDIA_TYPE = "text/csv"


class CsvMotionQuery(BaseModel):
    """The query of a text/csv motion: what the rows do not say. Declared once, for the
    schema (FastAPI lists its fields as the operation's query parameters) and for the
    conversion (:func:`csv_motion_body` validates the query with it, so that a bad value
    is the same 422 naming the parameter as FastAPI gives). With a JSON body these
    parameters are refused (``BodyReader.own_query``): the body gives its own."""

    rate_hz: float | None = Field(
        default=None,
        description="For a text/csv body (required there): the frame rate, Hz.",
        ge=K.MOTION_RATE_RANGE_HZ[0],
        le=K.MOTION_RATE_RANGE_HZ[1],
    )
    sex: Literal["male", "female"] = Field(
        default="male", description="For a text/csv body: the subject's sex."
    )
    percentile: float = Field(
        default=50.0,
        description="For a text/csv body: the subject's population percentile.",
        ge=1,
        le=99,
    )
    up: Literal["+z", "+y"] = Field(
        default="+z",
        description="For a text/csv body of landmark columns: the lab's up axis (send `+` "
        "as `%2B`: `up=%2By`).",
    )
    units: Literal["m", "mm"] = Field(
        default="m", description="For a text/csv body of landmark columns: their units."
    )
    smoothing: Literal["butterworth", "none"] = Field(
        default="butterworth",
        description="For a text/csv body: `butterworth` (the default, at `cutoff_hz`) or "
        "`none` (the postures as given), as the JSON body's `smoothing.method`.",
    )
    cutoff_hz: float | None = Field(
        default=None,
        description="For a text/csv body: the Butterworth cut-off, Hz; at least "
        f"{K.BUTTERWORTH_CUTOFF_MIN_HZ:g} and below half of `rate_hz` (default "
        f"{K.BUTTERWORTH_CUTOFF_DEFAULT_HZ:g} Hz, so a rate of "
        f"{2 * K.BUTTERWORTH_CUTOFF_DEFAULT_HZ:g} Hz or less needs a lower one, or "
        "`smoothing=none`).",
        ge=K.BUTTERWORTH_CUTOFF_MIN_HZ,
    )

    @classmethod
    def of(cls, query: Mapping[str, str]) -> CsvMotionQuery:
        """The query validated; a bad value is a 422 naming the parameter (its pointer
        null) as FastAPI answers one, the value received quoted for ``up`` (whose ``+``
        an unencoded query string turns into a space)."""
        names = cls.model_fields.keys()
        try:
            return cls.model_validate({k: v for k, v in query.items() if k in names})
        except ValidationError as exc:
            errors = []
            for e in exc.errors():
                name = str(e["loc"][0]) if e["loc"] else ""
                text = message(e["type"], e)  # the service's words, as for the body's
                if name == "up" and isinstance(e.get("input"), str):
                    text = f"{e['input']!r} {text}" + (
                        " (a '+' in a query string is read as a space: send it as %2B, "
                        "up=%2Bz or up=%2By)"
                        if e["input"].startswith(" ")
                        else ""
                    )
                errors.append(field_error(None, text, parameter_accepted(e), parameter=name))
            raise ProblemError(VALIDATION, validation_detail(len(errors)), errors) from None


#: the body field each CSV query parameter stands for (a JSON body gives that instead)
CSV_QUERY_FIELDS = {
    "rate_hz": "/rate_hz",
    "sex": "/subject/sex",
    "percentile": "/subject/percentile",
    "up": "/landmark_frame/up",
    "units": "/landmark_frame/units",
    "smoothing": "/smoothing/method",
    "cutoff_hz": "/smoothing/cutoff_hz",
}
assert CSV_QUERY_FIELDS.keys() == CsvMotionQuery.model_fields.keys()


CSV_EXAMPLE = (
    "trunk_flexion_deg,trunk_lateral_bend_deg,trunk_axial_rotation_deg,"
    "right_upper_arm_vertical_deg,right_forearm_vertical_deg,left_upper_arm_vertical_deg,"
    "left_forearm_vertical_deg,right_upper_arm_horizontal_deg,right_forearm_horizontal_deg,"
    "left_upper_arm_horizontal_deg,left_forearm_horizontal_deg,right_upper_leg_deg,"
    "right_lower_leg_deg,left_upper_leg_deg,left_lower_leg_deg,held_mass_kg.right,"
    "held_mass_kg.left\n"
    + "".join(f"{90 - 6 * k},0,0,-90,-90,-90,-90,90,90,90,90,90,90,90,90,5,5\n" for k in range(12))
)


# a motion operation's body may also be text/csv (BODY_READERS, csv_motion_body)
CSV_BODY_DOC = {
    "requestBody": {
        "content": {CSV_MEDIA_TYPE: {"schema": {"type": "string"}, "example": CSV_EXAMPLE}}
    }
}


def _smoothing(q: CsvMotionQuery, given: Mapping[str, str]) -> dict[str, Any] | None:
    """The JSON body's ``smoothing`` for the query (None: the model's default); a 422
    naming ``cutoff_hz`` when the cut-off (given or the default) is not below half the
    rate (docs/model.md §14.1), which the rows' user can only set here."""
    if q.smoothing == "none":
        if q.cutoff_hz is not None:
            raise ProblemError(
                VALIDATION,
                "cutoff_hz is for smoothing=butterworth, not smoothing=none",
                [
                    field_error(
                        None,
                        "is given with smoothing=none",
                        "no cutoff_hz with smoothing=none",
                        parameter="cutoff_hz",
                    )
                ],
            )
        return {"method": "none"}
    assert q.rate_hz is not None
    cutoff = K.BUTTERWORTH_CUTOFF_DEFAULT_HZ if q.cutoff_hz is None else q.cutoff_hz
    half = 0.5 * q.rate_hz
    if not cutoff < half:
        what = f"{cutoff:g} Hz" if q.cutoff_hz is not None else f"the default, {cutoff:g} Hz,"
        raise ProblemError(
            VALIDATION,
            f"the smoothing cut-off must be below half the rate ({half:g} Hz): give cutoff_hz "
            "below it, or smoothing=none",
            [
                field_error(
                    None,
                    f"{what} is not below half of rate_hz ({half:g} Hz)",
                    f"a number from {K.BUTTERWORTH_CUTOFF_MIN_HZ:g} to below {half:g} Hz, "
                    "or smoothing=none",
                    parameter="cutoff_hz",
                )
            ],
        )
    if "cutoff_hz" in given or "smoothing" in given:
        return {"method": "butterworth", "cutoff_hz": cutoff}
    return None


def csv_motion_body(body: bytes, query: Mapping[str, str]) -> dict[str, Any]:
    """A text/csv motion (the body and the request's query) as the JSON motion request's
    value; FormatError says what is wrong with the body, a 422 naming the parameter what
    is wrong with the query (a body that is not UTF-8 is routing's 400, as for JSON)."""
    from ssp_core.interop import frames as frames_mod

    q = CsvMotionQuery.of(query)
    if q.rate_hz is None:
        raise ProblemError(
            VALIDATION,
            "a text/csv motion needs its frame rate: the rate_hz query parameter",
            [
                field_error(
                    None,
                    "is required with a text/csv body",
                    f"a number from {K.MOTION_RATE_RANGE_HZ[0]:g} to "
                    f"{K.MOTION_RATE_RANGE_HZ[1]:g} (Hz)",
                    parameter="rate_hz",
                )
            ],
        )
    smoothing = _smoothing(q, query)
    csv_text = textfile.decode(body)  # UTF-8: checked, a 400 otherwise (routing._read)
    subject = {"sex": q.sex, "percentile": q.percentile}
    lab = {k: getattr(q, k) for k in ("up", "units") if k in query}
    return frames_mod.csv_request(csv_text, q.rate_hz, subject, lab, smoothing)


async def screen_frame_count(request: Request) -> None:
    """A router dependency: a 413 for more frames than the limit as soon as the body is
    parsed, before it is validated (validating 20 000 frames holds the event loop for
    about 2 s; a refusal should not)."""
    if not await request.body():
        return
    body = await request.json()  # parsed once already; the request keeps it
    frames = body.get("frames") if isinstance(body, dict) else None
    if isinstance(frames, list):
        _check_frame_limit(request, len(frames))


router = APIRouter(
    prefix="/v1",
    tags=["motions"],
    route_class=Route,
    dependencies=[Depends(screen_frame_count)],
)


# Each frame's two full analyses are about 18 KB of JSON (and ten times that as Python
# objects while the answer is built): frames_detail is offered for motions up to this
# long, about 37 MB; a longer motion gets its series, which carry the per-frame numbers.
DETAIL_MAX_FRAMES = 2000
INCLUDE_TEXT = (
    "`frames` adds `frames_detail`: each frame's static and dynamic analysis in full "
    f"(for motions of at most {DETAIL_MAX_FRAMES} frames; a longer one is a 413)."
)


def _analysed(prep: motion_mod.Prepared, parts: list[Any]) -> motion_mod.MotionAnalysis:
    """The analyses of the static frames then the dynamic ones, summarised."""
    both = ssp_core.results.concat(parts)
    n = len(prep)
    static, dynamic = (ssp_core.results.take(both, slice(0, n)),
                       ssp_core.results.take(both, slice(n, 2 * n)))  # fmt: skip
    return motion_mod.finish(prep, static, dynamic)


@router.post(
    "/motions",
    response_model=motion_schemas.MotionResponse,
    summary="Analyse a lifting motion",
    response_description="The static and dynamic series, their peaks and verdicts.",
    responses=problem_responses(400, 401, 413, 415, 422, 503, path="/v1/motions"),
    openapi_extra=CSV_BODY_DOC,
)
async def analyze_motion(
    request: Request,
    motion: Annotated[schemas.DeferredMotion, Body(openapi_examples=MOTION_EXAMPLES)],
    include: Annotated[Literal["frames"] | None, Query(description=INCLUDE_TEXT)] = None,
    *,
    csv: Annotated[CsvMotionQuery, Query()],  # read by csv_motion_body; listed for the docs
) -> Response:
    """A lift as it is recorded: frames (postures or landmarks) at a constant rate,
    smoothed, each analysed statically and with its inertial loads (d'Alembert: -m a at
    each segment's centre of mass, the segments' inertial moments, the held objects'
    inertia at the grips).

    Fewer than 10 frames, a cut-off at or above half the rate, or a frame that cannot be
    analysed (landmarks that give no posture, loads or accelerations that lift the
    subject off the ground) is a 422 naming the frame (`/frames/k/…`); more frames than
    the service's limit (20 000 by default), or `include=frames` for more than 2 000
    frames, is a 413.

    The body may also be `text/csv`: one row per frame, a column per landmark coordinate
    (`right_hand_x`, `right_hand_y`, `right_hand_z`, … for the 12 joint centres) or per
    posture angle (`trunk_flexion_deg`, `right_upper_arm_vertical_deg`, …), and optional
    columns such as `held_mass_kg.right`; the frame rate, subject and lab frame come from
    the query (`rate_hz` required).
    """
    detail = include == "frames"
    return JSONResponse(await motion_result(request, validated_motion(request, motion), detail))


def validated_motion(request: Request, body: Any) -> schemas.Motion:
    """The motion of a request's body, or the 422 naming its bad fields (the first
    MAX_FIELD_ERRORS of them, built from the first errors alone: ssp_core.validation);
    a count of frames out of range names the service's limit (a setting), not the
    model's."""
    try:
        return validate(schemas.Motion, body)
    except ssp_core.InvalidInput as exc:
        limit = settings_of(request).motion_max_frames
        if not any(e["pointer"] == "/frames" for e in exc.errors):
            raise
        errors = [
            core_field_error(
                e["pointer"], e["message"], f"{K.MOTION_FRAMES_RANGE[0]} to {limit} frames"
            )
            if e["pointer"] == "/frames" and e["message"].startswith("has too")
            else e
            for e in exc.errors
        ]
        raise ssp_core.InvalidInput.of(errors, exc.kind, exc.raised) from None


def _check_frame_limit(request: Request, n: int) -> None:
    limit = settings_of(request).motion_max_frames
    if n > limit:
        raise ProblemError(
            MOTION_TOO_LARGE,
            f"the motion has {n} frames; the limit is {limit}",
            [field_error("/frames", f"has {n} frames", f"at most {limit} frames")],
        )


async def motion_result(request: Request, motion: schemas.Motion, detail: bool) -> dict[str, Any]:
    """The motion's analysis in the JSON shape of ``POST /v1/motions`` (its limits checked
    first; ``detail``: with ``frames_detail``)."""
    n = len(motion.frames)
    _check_frame_limit(request, n)  # that 413 first, then frames_detail's
    if detail and n > DETAIL_MAX_FRAMES:
        raise ProblemError(
            MOTION_TOO_LARGE,
            f"frames_detail is offered for at most {DETAIL_MAX_FRAMES} frames; the motion has {n}",
            [
                field_error(
                    None,
                    f"include=frames for {n} frames",
                    f"at most {DETAIL_MAX_FRAMES} frames with include=frames",
                    parameter="include",
                )
            ],
        )
    return await analysed_motion(
        request, motion, functools.partial(ssp_core.encode.motion, include_frames=detail)
    )


async def analysed_motion(
    request: Request, motion: schemas.Motion, then: Callable[[motion_mod.MotionAnalysis], T]
) -> T:
    """``then`` of the motion's analysis (the service's frame limit checked first; e.g.
    its JSON or its figure), computed as the service computes motions: here, or in the
    worker pool for a long one, awaited outside the compute slot; ``then`` in the
    compute slot."""
    n = len(motion.frames)
    _check_frame_limit(request, n)
    metrics: Metrics = request.app.state.metrics
    try:
        # smoothing and kinematics over the whole series, here (they are cheap); the
        # frames' analyses in the worker processes when the motion is long enough to pay
        prep = await run_core(request, motion_mod.prepare, motion)
        result = await run_chunks(
            request,
            parallel.analyze_pieces,
            [*parallel.pieces(prep.static), *parallel.pieces(prep.dynamic)],
            lambda parts: then(_analysed(prep, parts)),
        )
    except ssp_core.InvalidInput:
        metrics.count_analyses(ok=0, invalid=1)
        raise
    metrics.count_analyses(ok=2 * n, invalid=0)
    return result


BODY_READERS["/v1/motions"] = BodyReader(CSV_MEDIA_TYPE, csv_motion_body, CSV_QUERY_FIELDS)
