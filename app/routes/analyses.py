"""POST /v1/analyses and POST /v1/analyses:batch."""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Annotated, Any, Literal

import orjson
from fastapi import APIRouter, Body, Query, Request, Response

import ssp_core
from ssp_core.interop import columns

from .. import schemas, selection
from ..compute import run_chunks, run_core, settings_of
from ..errors import (
    BATCH_TOO_LARGE,
    VALIDATION,
    ProblemError,
    field_error,
    invalid_input_problem,
    validation_detail,
)
from ..examples import ANALYSIS_EXAMPLES, BATCH_EXAMPLES, MAX_LOAD_EXAMPLES
from ..metrics import Metrics
from ..openapi import problem_responses
from ..routing import JSON_MEDIA_TYPE, JSONResponse, Route, negotiate

router = APIRouter(prefix="/v1", tags=["analyses"], route_class=Route)


def _metrics(request: Request) -> Metrics:
    metrics: Metrics = request.app.state.metrics
    return metrics


@router.post(
    "/analyses",
    response_model=schemas.Analysis,
    summary="Analyse one task",
    response_description="The analysis.",
    responses=problem_responses(400, 401, 413, 415, 422, 503),
)
async def analyze_task(
    request: Request,
    task: Annotated[schemas.Task, Body(openapi_examples=ANALYSIS_EXAMPLES)],
) -> Response:
    """The full analysis of one task: joint loads, low back, limits, ground, balance.

    A task whose hand loads lift the subject off the ground is a 422 naming
    `/hand_loads`.
    """
    try:
        result = await run_core(request, analyze_json, task)
    except ssp_core.InvalidInput:
        _metrics(request).count_analyses(ok=0, invalid=1)
        raise
    _metrics(request).count_analyses(ok=1, invalid=0)
    return JSONResponse(result)


def analyze_json(task: ssp_core.Task) -> dict[str, Any]:
    """One task's analysis in the JSON shape (InvalidInput if it cannot be analysed)."""
    return ssp_core.encode.analysis(ssp_core.analyze(task))


def _item_error(index: int, exc: ssp_core.InvalidInput) -> bytes:
    prefix = f"/items/{index}"
    error = invalid_input_problem(exc, prefix, where=f"item {index}: ")
    return orjson.dumps({"index": index, "error": error})


def batch_chunk(
    fields: selection.Tree | None, offset: int, items: Sequence[Any]
) -> list[tuple[bool, bytes]]:
    """Each item of a batch chunk as (analysed?, its response part as JSON bytes), in order:
    the JSON encoder over the batch job (:func:`ssp_core.analyze_items`).

    Runs where the chunk lands (a pool process for a large batch): the items arrive as
    parsed JSON and are validated, analysed together and encoded there, so only raw
    items go out and bytes come back.
    """
    r = ssp_core.analyze_items(items)
    # each answer written out before the next is built: one task's objects at a time
    results = iter(()) if r.analyses is None else ssp_core.encode.iter_analyses(r.analyses)
    analysed = frozenset(r.rows)  # the items analysed: results follows them in order
    parts: list[tuple[bool, bytes]] = []
    for k in range(r.count):
        i = offset + k
        result = next(results) if k in analysed else None
        error = r.errors.get(k)
        if error is not None:
            parts.append((False, _item_error(i, error)))
            continue
        body = orjson.dumps(result if fields is None else selection.prune(result, fields))  # type: ignore[arg-type]
        parts.append((True, b'{"index":%d,"result":%b}' % (i, body)))
    return parts


async def batch_items(
    request: Request, items: Sequence[Any], fields: selection.Tree | None = None
) -> tuple[bytes, int]:
    """The batch's ``{"items": [...]}`` body (every item's result or problem, in order)
    and the count of results, computed where the batch computes (:func:`run_chunks`)."""
    return await run_chunks(request, functools.partial(batch_chunk, fields), items, batch_body)


def batch_body(parts: list[tuple[bool, bytes]]) -> tuple[bytes, int]:
    ok = sum(analysed for analysed, _ in parts)
    return b'{"items":[' + b",".join(body for _, body in parts) + b"]}", ok


CSV_MEDIA_TYPE = "text/csv"
CSV_RESPONSE = {
    "200": {
        "content": {
            CSV_MEDIA_TYPE: {
                "schema": {"type": "string"},
                "example": columns.to_csv([]),
            }
        }
    }
}


def wants_csv(request: Request) -> bool:
    """Whether the client asks for CSV rather than JSON (the default), by ``Accept`` with
    its q-values (RFC 9110 §12.5.1); a 406 problem when it admits neither."""
    return negotiate(request, (JSON_MEDIA_TYPE, CSV_MEDIA_TYPE)) == CSV_MEDIA_TYPE


def refuse_unused(request: Request, name: str, applies: str) -> None:
    """A 422 naming query parameter ``name`` when it is given for an answer it does not
    shape (``applies``: what it is for), rather than ignoring it without a word."""
    if name in request.query_params:
        raise ProblemError(
            VALIDATION,
            validation_detail(1),
            [field_error(None, "does not apply to this answer", applies, parameter=name)],
        )


async def batch_csv(request: Request, items: Sequence[Any], units: str) -> bytes:
    """The CSV of a batch (the CSV rows encoder over the batch job), computed where the
    batch computes (:func:`run_chunks`)."""
    return await run_chunks(
        request,
        functools.partial(columns.csv_chunk, units),
        items,
        functools.partial(_csv_text, units),
    )


def _csv_text(units: str, rows: list[list[Any]]) -> bytes:
    return columns.to_csv(rows, units).encode()


FIELDS_TEXT = (
    "Keep only these fields of each result: comma-separated dotted paths into the analysis "
    "(a path to an object keeps all of it), e.g. `low_back.l5s1.compression_n,balance.status`. "
    "Absent: the full analysis. Errors are never pruned."
)


@router.post(
    "/analyses:batch",
    response_model=schemas.BatchResponse,
    summary="Analyse many tasks",
    response_description="One result or problem per task, in request order.",
    responses=problem_responses(400, 401, 406, 413, 415, 422, 503, path="/v1/analyses:batch"),
    openapi_extra={"responses": CSV_RESPONSE},
)
async def analyze_batch(
    request: Request,
    batch: Annotated[schemas.Batch, Body(openapi_examples=BATCH_EXAMPLES)],
    fields: Annotated[
        str | None, Query(description=FIELDS_TEXT, examples=[selection.EXAMPLE])
    ] = None,
    units: Annotated[
        Literal["si", "english"],
        Query(description="Units of the CSV columns (Accept: text/csv): SI, or lb and in."),
    ] = "si",
) -> Response:
    """Many tasks in one call, each answered on its own and in order.

    Each item of the response is `{"index": i, "result": analysis}` or
    `{"index": i, "error": problem}`: one bad item does not fail the others. More items
    than the service's limit (10 000 by default) is a 413 for the whole call.

    With `Accept: text/csv` the answer is CSV instead: one row per item (`index`, the
    columns of 3DSSPP's summary export and this model's verdicts, `error` for an item
    that failed), in SI units or, with `units=english`, lb and in. `fields` is for the JSON
    answer and `units` for the CSV: either given with the other answer is a 422.
    """
    limit = settings_of(request).batch_max_items
    n = len(batch.items)
    if n > limit:
        raise ProblemError(
            BATCH_TOO_LARGE,
            f"the batch has {n} items; the limit is {limit}",
            [field_error("/items", f"has {n} items", f"at most {limit} items")],
        )
    if wants_csv(request):
        refuse_unused(request, "fields", "the JSON answer (the CSV has fixed columns)")
        body = await batch_csv(request, batch.items, units)
        _metrics(request).batch_items.observe(n)
        return Response(body, media_type=CSV_MEDIA_TYPE)
    refuse_unused(request, "units", "the CSV answer (Accept: text/csv)")
    body, ok = await batch_items(request, batch.items, selection.parse(fields))
    metrics = _metrics(request)
    metrics.batch_items.observe(n)
    metrics.count_analyses(ok=ok, invalid=n - ok)
    return Response(body, media_type="application/json")


def max_load_json(req: schemas.MaxLoadRequest) -> dict[str, Any]:
    """The maximum-load search and its answer in the JSON shape."""
    result = ssp_core.max_load(req.task, req.criteria)
    return ssp_core.encode.max_load(result)


@router.post(
    "/analyses:max-load",
    response_model=schemas.MaxLoadResponse,
    summary="Find the maximum acceptable hand load",
    response_description="The largest total hand load, what binds it, and the analysis there.",
    responses=problem_responses(400, 401, 413, 415, 422, 503, path="/v1/analyses:max-load"),
)
async def max_load(
    request: Request,
    body: Annotated[schemas.MaxLoadRequest, Body(openapi_examples=MAX_LOAD_EXAMPLES)],
) -> Response:
    """How heavy may the load be in this posture? Walking up from zero load, the largest
    total hand load before the first that breaks the criteria (docs/model.md §17), split
    and directed as the task's hand loads are (their magnitudes give the shares; a task
    without hand loads means both hands, straight down, half each). The 64-step grid and
    the bisection to 0.1 N take about 75 analyses. Like every analysis, the one at the answer
    carries the warning `upper_body_strength_unchecked` where an elbow, shoulder or torso
    entry without a strength table has a demand of 1 N·m or more (docs/model.md §15).
    """
    result = await run_core(request, max_load_json, body)
    _metrics(request).count_analyses(ok=1, invalid=0)
    return JSONResponse(result)
