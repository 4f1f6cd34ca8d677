"""POST /v1/figures/posture and /v1/figures/motion: an analysed task or a motion drawn as
an SVG figure."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Depends, Query, Request, Response

import ssp_core

from .. import schemas
from ..compute import run_core
from ..examples import ANALYSIS_EXAMPLES, MOTION_EXAMPLES
from ..figures import SVG_MEDIA_TYPE, motion_svg, posture_svg
from ..metrics import Metrics
from ..openapi import problem_responses
from ..routing import BODY_READERS, BodyReader, Route
from .motions import (
    CSV_BODY_DOC,
    CSV_QUERY_FIELDS,
    CsvMotionQuery,
    analysed_motion,
    csv_motion_body,
    screen_frame_count,
    validated_motion,
)

router = APIRouter(prefix="/v1", tags=["figures"], route_class=Route)

PATH = "/v1/figures/posture"
SVG_EXAMPLE = (
    '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 944 713" role="img" '
    'aria-labelledby="figure-title figure-desc">'
    '<title id="figure-title">Posture analysis: male, P50, 1.76 m, 86.4 kg</title>'
    '<desc id="figure-desc">L5/S1 compression 3919 N (above action limit). …</desc>'
    '<g id="view-side" class="view">…</g><g id="view-front" class="view">…</g>'
    '<g id="view-top" class="view">…</g><g id="gauges"><g id="gauge-l5s1" class="gauge">…</g>'
    '<g id="gauge-l4l5" class="gauge">…</g></g>…</svg>'
)


def analyze_and_draw(task: ssp_core.Task) -> str:
    """The figure of one task, drawn from its typed analysis (runs in the core's thread:
    analysis and drawing both)."""
    return posture_svg(task, ssp_core.analyze(task))


@router.post(
    "/figures/posture",
    summary="Draw one task's analysis as an SVG figure",
    response_class=Response,
    response_description="The figure: `image/svg+xml`.",
    responses={
        200: {
            "description": (
                "An SVG document: the link model seen from the right side, the front and "
                "above at one scale (joints, segments, the hand loads and ground reactions "
                "as arrows), the support polygon, stability region, centre of pressure and "
                "centre of gravity, and the L5/S1 and L4/L5 compressions against the "
                "action and maximum limits. Text is real SVG text; groups have ids "
                "(`view-side`, `view-front`, `view-top`, `gauge-l5s1`, `gauge-l4l5`, "
                "`balance-detail`, `status`)."
            ),
            "content": {SVG_MEDIA_TYPE: {"schema": {"type": "string"}, "example": SVG_EXAMPLE}},
        },
        **problem_responses(400, 401, 413, 415, 422, 503, path=PATH),
    },
)
async def posture_figure(
    request: Request,
    task: Annotated[schemas.Task, Body(openapi_examples=ANALYSIS_EXAMPLES)],
) -> Response:
    """The same task as `POST /v1/analyses` takes (and the same problems for a bad one),
    answered as a figure instead of JSON."""
    metrics: Metrics = request.app.state.metrics
    try:
        svg = await run_core(request, analyze_and_draw, task)
    except ssp_core.InvalidInput:
        metrics.count_analyses(ok=0, invalid=1)
        raise
    metrics.count_analyses(ok=1, invalid=0)
    return Response(svg, media_type=SVG_MEDIA_TYPE)


MOTION_PATH = "/v1/figures/motion"


@router.post(
    "/figures/motion",
    summary="Draw a lifting motion's compressions and ground reaction as an SVG figure",
    response_class=Response,
    response_description="The figure: `image/svg+xml`.",
    responses={
        200: {
            "description": (
                "An SVG document: the L5/S1 and L4/L5 compression over time (static and "
                "dynamic) against the action and maximum limits, and the vertical ground "
                "reaction (static and dynamic). Text is real SVG text, units named."
            ),
            "content": {SVG_MEDIA_TYPE: {"schema": {"type": "string"}}},
        },
        **problem_responses(400, 401, 413, 415, 422, 503, path=MOTION_PATH),
    },
    openapi_extra=CSV_BODY_DOC,
    dependencies=[Depends(screen_frame_count)],
)
async def motion_figure(
    request: Request,
    motion: Annotated[schemas.DeferredMotion, Body(openapi_examples=MOTION_EXAMPLES)],
    *,
    csv: Annotated[CsvMotionQuery, Query()],  # read by csv_motion_body; listed for the docs
) -> Response:
    """The same motion as `POST /v1/motions` takes (and the same problems for a bad
    one), answered as a figure of its series instead of JSON. The body may also be
    `text/csv`, one row per frame, with the frame rate, subject and lab frame in the
    query (`rate_hz` required), as for `POST /v1/motions`."""
    svg = await analysed_motion(
        request, validated_motion(request, motion), motion_svg
    )  # typed result
    return Response(svg, media_type=SVG_MEDIA_TYPE)


BODY_READERS[MOTION_PATH] = BodyReader("text/csv", csv_motion_body, CSV_QUERY_FIELDS)
