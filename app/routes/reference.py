"""GET /v1/populations: the tables the model uses."""

from __future__ import annotations

from fastapi import APIRouter, Response

import ssp_core

from .. import schemas
from ..openapi import problem_responses
from ..routing import JSONResponse, Route

router = APIRouter(prefix="/v1", tags=["reference"], route_class=Route)


@router.get(
    "/populations",
    response_model=schemas.ReferenceTables,
    summary="Population and segment tables",
    response_description="The population, segment and muscle tables, with their sources.",
    responses=problem_responses(401, path="/v1/populations"),
)
async def get_populations() -> Response:
    """The anthropometric population table and the segment table in use, with sources."""
    return JSONResponse(ssp_core.reference_tables())
