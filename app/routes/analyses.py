"""POST /v1/analyses and POST /v1/analyses:batch."""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Annotated, Any

import anyio.to_thread
import orjson
from fastapi import APIRouter, Body, Query, Request, Response
from pydantic import ValidationError

import ssp_core

from .. import schemas, selection
from ..compute import await_within_timeout, run_core, settings_of
from ..errors import (
    BATCH_TOO_LARGE,
    INVALID_TASK,
    VALIDATION,
    ProblemError,
    ProblemType,
    field_error,
    invalid_input_error,
    listed_detail,
    problem,
    pydantic_errors,
    unknown_field_errors,
    validation_detail,
)
from ..examples import ANALYSIS_EXAMPLES, BATCH_EXAMPLES
from ..metrics import Metrics
from ..openapi import problem_responses
from ..routing import JSONResponse, Route

router = APIRouter(prefix="/v1", tags=["analyses"], route_class=Route)


def core_task(task: schemas.Task | dict[str, Any]) -> ssp_core.Task:
    """The core's task from the validated body (the core checks it once more).

    A batch item that passed validation is passed as its JSON dict, which is already
    what the core reads: no dump of the model is needed.
    """
    if isinstance(task, schemas.Task):
        task = task.model_dump(exclude_none=True)
    return ssp_core.Task.from_dict(task)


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
        result = await run_core(request, ssp_core.analyze, core_task(task))
    except ssp_core.InvalidInput:
        _metrics(request).count_analyses(ok=0, invalid=1)
        raise
    _metrics(request).count_analyses(ok=1, invalid=0)
    return JSONResponse(result)


def _item_problem(
    kind: ProblemType, detail: str, errors: list[dict[str, Any]], index: int
) -> dict[str, Any]:
    return problem(kind, f"item {index}: {detail}", errors)


def _prepare(index: int, item: Any) -> ssp_core.Task | dict[str, Any]:
    """The core's task for one batch item, or that item's problem."""
    prefix = ("items", index)
    # an item with a great many unknown fields: listed at once, not left to pydantic,
    # which builds one error per field (a million keys: 270 ms to validate, seconds more for
    # the errors; screened, 0.3 ms)
    unknown = unknown_field_errors(schemas.Task, item, prefix)
    if unknown is not None:
        return _item_problem(VALIDATION, validation_detail(len(unknown), more=True), unknown, index)
    try:
        schemas.Task.model_validate(item)
    except ValidationError as exc:
        errors = pydantic_errors(exc.errors(include_url=False), schemas.Task, prefix)
        detail = listed_detail(errors, exc.error_count())
        return _item_problem(VALIDATION, detail, errors, index)
    try:
        return core_task(item)
    except ssp_core.InvalidInput as exc:
        return _item_problem(
            INVALID_TASK, exc.message, [invalid_input_error(exc, f"/items/{index}")], index
        )


def batch_chunk(
    fields: selection.Tree | None, offset: int, items: Sequence[Any]
) -> list[tuple[bool, bytes]]:
    """Each item of a batch chunk as (analysed?, its response part as JSON bytes), in order.

    Runs where the chunk lands (a pool process for a large batch): the items arrive as
    parsed JSON, are validated, analysed together and encoded there, so only raw items
    go out and bytes come back.
    """
    parts: list[tuple[bool, bytes]] = []
    valid: list[ssp_core.Task] = []
    slots: list[int] = []
    for i, item in enumerate(items, start=offset):
        prepared = _prepare(i, item)
        if isinstance(prepared, ssp_core.Task):
            slots.append(i)
            valid.append(prepared)
            parts.append((False, b""))
        else:
            parts.append((False, orjson.dumps({"index": i, "error": prepared})))
    for i, result in zip(slots, ssp_core.analyze_many(valid), strict=True):
        if isinstance(result, ssp_core.InvalidInput):
            errors = [invalid_input_error(result, f"/items/{i}")]
            error = _item_problem(INVALID_TASK, result.message, errors, i)
            parts[i - offset] = (False, orjson.dumps({"index": i, "error": error}))
        else:
            body = orjson.dumps(result if fields is None else selection.prune(result, fields))
            parts[i - offset] = (True, b'{"index":%d,"result":%b}' % (i, body))
    return parts


def run_batch(
    items: Sequence[Any], fields: selection.Tree | None, analyzer: ssp_core.ParallelAnalyzer
) -> tuple[bytes, int]:
    """The response body (every item's result or problem, in order) and the count of results."""
    return batch_body(analyzer.map_chunks(functools.partial(batch_chunk, fields), items))


async def run_pooled_batch(
    items: Sequence[Any], fields: selection.Tree | None, analyzer: ssp_core.ParallelAnalyzer
) -> tuple[bytes, int]:
    """:func:`run_batch` for a batch the worker processes compute, awaited outside the
    compute slot; the body is joined in a thread of its own (tens of MiB: not on the loop)."""
    parts = await analyzer.map_chunks_async(functools.partial(batch_chunk, fields), items)
    return await anyio.to_thread.run_sync(batch_body, parts)


def batch_body(parts: list[tuple[bool, bytes]]) -> tuple[bytes, int]:
    ok = sum(analysed for analysed, _ in parts)
    return b'{"items":[' + b",".join(body for _, body in parts) + b"]}", ok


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
    responses=problem_responses(400, 401, 413, 415, 422, 503, path="/v1/analyses:batch"),
)
async def analyze_batch(
    request: Request,
    batch: Annotated[schemas.Batch, Body(openapi_examples=BATCH_EXAMPLES)],
    fields: Annotated[
        str | None, Query(description=FIELDS_TEXT, examples=[selection.EXAMPLE])
    ] = None,
) -> Response:
    """Many tasks in one call, each answered on its own and in order.

    Each item of the response is `{"index": i, "result": analysis}` or
    `{"index": i, "error": problem}`: one bad item does not fail the others. More items
    than the service's limit (10 000 by default) is a 413 for the whole call.
    """
    limit = settings_of(request).batch_max_items
    n = len(batch.items)
    if n > limit:
        raise ProblemError(
            BATCH_TOO_LARGE,
            f"the batch has {n} items; the limit is {limit}",
            [field_error("/items", f"has {n} items", f"at most {limit} items")],
        )
    tree = selection.parse(fields)
    analyzer: ssp_core.ParallelAnalyzer = request.app.state.analyzer
    if analyzer.runs_here(n):  # in this process: in the compute slot, as a single is
        body, ok = await run_core(request, run_batch, batch.items, tree, analyzer)
    else:  # in the worker processes: awaited without holding the slot
        work = run_pooled_batch(batch.items, tree, analyzer)
        body, ok = await await_within_timeout(request, work)
    metrics = _metrics(request)
    metrics.batch_items.observe(n)
    metrics.count_analyses(ok=ok, invalid=n - ok)
    return Response(body, media_type="application/json")
