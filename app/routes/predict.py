"""POST /v1/motions:predict: a lifting motion predicted from its end conditions
(docs/model.md §18), with the motion's analysis exactly as POST /v1/motions gives it."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Body, Request, Response

import ssp_core
from ssp_core import predict as predict_mod
from ssp_core.motion import Motion
from ssp_core.predict import PredictRequest

from .. import predict_schemas
from ..compute import run_core
from ..examples import PREDICT_EXAMPLES
from ..metrics import Metrics
from ..openapi import problem_responses
from ..routing import JSONResponse, Route
from .motions import motion_result

router = APIRouter(prefix="/v1", tags=["motions"], route_class=Route)


@router.post(
    "/motions:predict",
    response_model=predict_schemas.PredictResponse,
    summary="Predict a lifting motion",
    response_description="The predicted motion, its analysis and the prediction's numbers.",
    responses=problem_responses(400, 401, 413, 415, 422, 503, path="/v1/motions:predict"),
)
async def predict_motion(
    request: Request,
    body: Annotated[PredictRequest, Body(openapi_examples=PREDICT_EXAMPLES)],
) -> Response:
    """A sagittal, symmetric lift predicted from where it starts and ends (postures, or
    grip positions from which postures are predicted), the load, the box and an optional
    shelf: the motion that loads the ankle, knee, hip, shoulder and elbow least for their
    strength over the lift (∫ Σ (M/S)² dt), found by SLSQP (docs/model.md §18).

    `motion` is a valid `POST /v1/motions` body and `analysis` is exactly what posting it
    gives. A prediction that does not converge or keeps balance only with a shortfall is
    still a 200, with its warning. 422 for: a boundary posture that is not sagittal and
    symmetric, outside the joint ranges, out of balance, with the box in the knees or the
    floor; an unreachable grip target; a box inside the shelf at an end; fewer than 10
    frames (`/rate_hz`); `prediction.coefficients_rad` rows of the wrong length; a
    predicted motion that lifts the subject off (`/lift/duration_s`; a given trajectory that
    does: `/prediction/coefficients_rad`).
    """
    metrics: Metrics = request.app.state.metrics
    try:
        pred = await run_core(request, predict_mod.predict, body)
        motion = await run_core(request, Motion.from_dict, pred.motion)
    except ssp_core.InvalidInput:
        metrics.count_analyses(ok=0, invalid=1)
        raise
    try:
        analysis = await motion_result(request, motion, False)
    except ssp_core.InvalidInput as exc:
        raise predict_mod.lift_off_error(exc, predict_mod.given_trajectory(pred)) from None
    result: dict[str, Any] = predict_mod.answer(pred, analysis)
    return JSONResponse(result)
