"""POST /v1/lowback/l4l5: the Schultz–Andersson L4/L5 model on its own."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Request, Response

import ssp_core

from .. import schemas
from ..compute import run_core
from ..examples import L4L5_EXAMPLES
from ..openapi import problem_responses
from ..routing import JSONResponse, Route

router = APIRouter(prefix="/v1", tags=["low back"], route_class=Route)


@router.post(
    "/lowback/l4l5",
    response_model=schemas.L4L5Response,
    summary="L4/L5 muscle distribution for a given load",
    response_description="The minimum-intensity and minimum-compression solutions.",
    responses=problem_responses(400, 401, 413, 415, 422, 503, path="/v1/lowback/l4l5"),
)
async def l4l5_distribution(
    request: Request,
    load: Annotated[schemas.L4L5Load, Body(openapi_examples=L4L5_EXAMPLES)],
) -> Response:
    """Both solutions (minimum intensity, minimum compression) for a load at L4/L5.

    The load is what an analysis reports as `low_back.l4l5.load_local`, so a client can
    reproduce or vary the distribution.
    """
    result = await run_core(request, ssp_core.l4l5_distribution, load)
    return JSONResponse(ssp_core.encode.l4l5_distribution(result))
