"""POST /v1/reports: one task's analysis as a printable report (HTML, or PDF)."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Body, Query, Request, Response

import ssp_core

from .. import report, schemas
from ..compute import run_core
from ..examples import ANALYSIS_EXAMPLES
from ..metrics import Metrics
from ..openapi import problem_responses
from ..routing import Route

router = APIRouter(prefix="/v1", tags=["reports"], route_class=Route)

PATH = "/v1/reports"
FORMAT_TEXT = "html (default): a self-contained page to print; pdf: the same report as PDF."


@router.post(
    "/reports",
    summary="Print one task's analysis as a report",
    response_class=Response,
    response_description="The report: `text/html`, or `application/pdf` with `format=pdf`.",
    responses={
        200: {
            "description": (
                "One document laid out for A4 or Letter in one to three pages: the task's "
                "name, the date and the ssp version; the subject and posture tables; the "
                "posture figure; the summary in words; both low-back models with their "
                "limits; every strength entry (demand, percent capable, verdict, as bars; "
                "those without a population marked); balance; fatigue when the task gives "
                "options.fatigue; the warnings as sentences; the sources. The HTML page "
                "loads nothing: its styles and the figure are inline."
            ),
            "content": {
                "text/html": {"schema": {"type": "string"}},
                "application/pdf": {"schema": {"type": "string", "format": "binary"}},
            },
        },
        **problem_responses(400, 401, 413, 415, 422, 503, path=PATH),
    },
)
async def print_report(
    request: Request,
    task: Annotated[schemas.Task, Body(openapi_examples=ANALYSIS_EXAMPLES)],
    format: Annotated[Literal["html", "pdf"], Query(description=FORMAT_TEXT)] = "html",
) -> Response:
    """The same task as `POST /v1/analyses` takes (and the same problems for a bad one),
    answered as a document to print or file."""
    metrics: Metrics = request.app.state.metrics
    try:
        body = await run_core(request, report.render, task, format)
    except ssp_core.InvalidInput:
        metrics.count_analyses(ok=0, invalid=1)
        raise
    metrics.count_analyses(ok=1, invalid=0)
    return Response(body, media_type=report.MEDIA_TYPES[format])
