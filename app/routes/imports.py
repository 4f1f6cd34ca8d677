"""POST /v1/imports/3dsspp: a 3DSSPP batch file -> this API's tasks (and their analyses)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Literal

import orjson
from fastapi import APIRouter, Query, Request, Response
from pydantic import Field

import ssp_core
from ssp_core.interop import textfile, threedsspp

from .. import schemas
from ..compute import settings_of
from ..errors import (
    BATCH_TOO_LARGE,
    INVALID_ENCODING,
    ProblemError,
    ProblemType,
    field_error,
)
from ..metrics import Metrics
from ..openapi import problem_responses
from ..routing import BODY_READERS, BodyReader, JSONResponse, Route
from .analyses import CSV_MEDIA_TYPE, batch_csv, batch_items, refuse_unused, wants_csv

router = APIRouter(prefix="/v1", tags=["imports"], route_class=Route)

PATH = "/v1/imports/3dsspp"
NOT_A_BATCH_FILE = ProblemType("not-a-batch-file", "The body is not a 3DSSPP batch file", 422)

EXAMPLE_FILE = """3DSSPPBATCHFILE #
COM lifting a box, two frames #
DES 1 #
ANT 0 1 #
FRM 1 #
JOA 0 0 0 104 -45 69 -60 0 0 135 -45 90 -90 0 0
    0 0 0 104 -45 69 -60 0 0 135 -45 90 -90 0 0
    0 0 0 0 0 0 0 48 0 0 0 0 #
HAN 44.5 -90 90 44.5 -90 90 #
FRM 2 #
HAN 89 -90 90 89 -90 90 #
"""

_BODY_DOC = {
    "requestBody": {
        "required": True,
        "description": "A 3DSSPP batch file (UTF-8 text): first token `3DSSPPBATCHFILE`, then "
        "records `KEYWORD fields… #` (DES ANT JOA HAN LOC SUP AUT FRM; COM PAU EXP ignored).",
        "content": {
            "text/plain": {
                # what parse requires of the text: anything after the first token is
                # read record by record, each bad record a problem in a 200
                "schema": {"type": "string", "pattern": r"^\s*3DSSPPBATCHFILE(#|\s|$)"},
                "examples": {"two_frames": {"summary": "two frames", "value": EXAMPLE_FILE}},
            }
        },
    },
    "responses": {
        "200": {
            "content": {
                CSV_MEDIA_TYPE: {
                    "schema": {"type": "string"},
                    "description": "with Accept: text/csv: one analysed row per task",
                }
            }
        }
    },
}


class ImportProblem(schemas.ResponseModel):
    line: int = Field(ge=1, description="Line of the record's keyword (1-based).")
    command: str = Field(description="The record's keyword (DES, ANT, JOA, …).")
    message: str = Field(description="What is wrong, and what became of the frame.")


class ImportNote(schemas.ResponseModel):
    frame: int | None = Field(description="The FRM number of the task's frame (null: none).")
    line: int = Field(description="Line of the record that gave the posture.")
    source: Literal["JOA", "LOC"] = Field(description="Where the posture came from.")
    messages: list[str] = Field(description="Assumptions and records not modelled.")
    not_used: dict[str, float] | None = Field(
        default=None, description="JOA angles this model does not use (deg), by name."
    )
    landmarks: dict[str, list[float]] | None = Field(
        default=None, description="LOC: the 12 joint centres the posture was derived from (m)."
    )
    landmark_frame: dict[str, str] | None = Field(
        default=None, description='LOC: their frame, {"up": "+z", "units": "m"}.'
    )
    description: dict[str, str] | None = Field(
        default=None,
        description="The DES record's quoted text fields as given: task_name, analyst, "
        "comments, company (text_5, … for any more).",
    )
    text: list[str] | None = Field(
        default=None, description='Quoted text of other records, as "COMMAND: text".'
    )


class ImportResponse(schemas.ResponseModel):
    tasks: list[ssp_core.Task] = Field(description="One task per frame, in file order.")
    notes: list[ImportNote] = Field(description="notes[i] is about tasks[i].")
    problems: list[ImportProblem] = Field(description="Records that could not be used.")
    items: list[schemas.BatchResult | schemas.BatchError] | None = Field(
        default=None, description="With analyze=true: each task's analysis or problem."
    )


def _text(body: bytes, _query: Mapping[str, str]) -> str:
    """The body as text (its media type checked by the routing layer, BODY_READERS)."""
    try:
        return textfile.decode(body)
    except UnicodeDecodeError as exc:
        raise ProblemError(
            INVALID_ENCODING,
            f"byte {exc.start} of the body is not valid UTF-8",
            [field_error("", "is not valid UTF-8", "text encoded in UTF-8")],
        ) from None


def _parse(text: str) -> threedsspp.Imported:
    try:
        return threedsspp.parse(text)
    except threedsspp.NotABatchFile as exc:
        raise ProblemError(
            NOT_A_BATCH_FILE,
            str(exc),
            [field_error("", "does not start with 3DSSPPBATCHFILE", "a 3DSSPP batch file")],
        ) from None


def _check_size(request: Request, n: int) -> None:
    limit = settings_of(request).batch_max_items
    if n > limit:
        raise ProblemError(
            BATCH_TOO_LARGE,
            f"the file has {n} frames to analyse; the limit is {limit}",
            [field_error("", f"has {n} frames", f"at most {limit} frames")],
        )


@router.post(
    "/imports/3dsspp",
    response_model=ImportResponse,
    summary="Import a 3DSSPP batch file",
    response_description="The tasks, a note per task, the problems; with analyze=true the "
    "analyses.",
    responses=problem_responses(400, 401, 406, 413, 415, 422, 503, path=PATH),
    openapi_extra=_BODY_DOC,
)
async def import_3dsspp(
    request: Request,
    analyze: Annotated[
        bool, Query(description="Also analyse the tasks as a batch (`items`, as the batch's).")
    ] = False,
    units: Annotated[
        Literal["si", "english"],
        Query(description="Units of the CSV columns (Accept: text/csv): SI, or lb and in."),
    ] = "si",
) -> Response:
    """The equivalent tasks of a 3DSSPP batch file, in this API's JSON (docs/3dsspp.md).

    Each frame (`FRM`) with a posture (`JOA` angles or `LOC` landmarks) is one task;
    `notes[i]` says where task i came from and lists the 3DSSPP angles this model does not
    use. A record that cannot be used is a `problems` entry with its line and command, and
    its frame gives no task. A body that is not a batch file at all (first token other
    than `3DSSPPBATCHFILE`) is a 422 `not-a-batch-file`. With `analyze=true` the tasks are
    analysed as `POST /v1/analyses:batch` would; with `Accept: text/csv` the answer is the
    analyses as CSV, one row per task (as the batch's CSV).
    """
    text: str = request.state.body
    imported = _parse(text)
    csv = wants_csv(request)
    if csv or analyze:
        _check_size(request, len(imported.tasks))
    if csv:
        body = await batch_csv(request, imported.tasks, units)
        return Response(body, media_type=CSV_MEDIA_TYPE)
    refuse_unused(request, "units", "the CSV answer (Accept: text/csv)")
    head = {"tasks": imported.tasks, "notes": imported.notes, "problems": imported.problems}
    if not analyze:
        return JSONResponse(head)
    items, ok = await batch_items(request, imported.tasks)
    metrics: Metrics = request.app.state.metrics
    metrics.count_analyses(ok=ok, invalid=len(imported.tasks) - ok)
    # '{"items":[…]}' spliced after the head's fields: the items are already JSON bytes
    return Response(orjson.dumps(head)[:-1] + b"," + items[1:], media_type="application/json")


BODY_READERS[PATH] = BodyReader("text/plain", _text)
