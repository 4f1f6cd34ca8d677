"""The analyst's page at ``/ui`` and ``/ui/form.json``, the form the page builds itself from.

The page (``static/ui``: index.html, ui.js, ui.css; no build step, nothing fetched from
elsewhere) posts the task to ``/v1/analyses`` for the key numbers and to
``/v1/figures/posture`` for the figure as its inputs change.

The form's fields, their ranges and units are read from the service's own OpenAPI
schema (which the request models generate from ``ssp_core.data.constants``), so the page
and the validation cannot disagree; the starting values are the API example's. Which
optional operations exist (the maximum load, motions) is read from the same schema, so
the page offers them only when the service has them.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import HTMLResponse

from ..examples import API_EXAMPLE
from ..routing import JSONResponse

PAGE = Path(__file__).resolve().parents[1] / "static" / "ui" / "index.html"

# (pointer, label) of the groups and fields shown, in order; each field's range, unit and
# description come from the schema at that pointer
GROUPS: list[tuple[str, list[tuple[str, str]]]] = [
    ("Subject", [("/subject/percentile", "Percentile")]),
    (
        "Trunk",
        [
            ("/posture/trunk/flexion_deg", "Flexion"),
            ("/posture/trunk/lateral_bend_deg", "Lateral bend"),
            ("/posture/trunk/axial_rotation_deg", "Axial rotation"),
        ],
    ),
    *(
        (
            f"{side.capitalize()} arm and leg",
            [
                (f"/posture/{side}/upper_arm/vertical_deg", "Upper arm, vertical"),
                (f"/posture/{side}/upper_arm/horizontal_deg", "Upper arm, horizontal"),
                (f"/posture/{side}/forearm/vertical_deg", "Forearm, vertical"),
                (f"/posture/{side}/forearm/horizontal_deg", "Forearm, horizontal"),
                (f"/posture/{side}/upper_leg_deg", "Upper leg"),
                (f"/posture/{side}/lower_leg_deg", "Lower leg"),
            ],
        )
        for side in ("right", "left")
    ),
    *(
        (
            f"{side.capitalize()} hand load",
            [
                (f"/hand_loads/{side}/magnitude_n", "Magnitude"),
                (f"/hand_loads/{side}/vertical_deg", "Direction, vertical"),
                (f"/hand_loads/{side}/horizontal_deg", "Direction, horizontal"),
            ],
        )
        for side in ("right", "left")
    ),
]

OPTIONAL_ENDPOINTS = {
    "max_load": "/v1/analyses:max-load",
    "motions": "/v1/motions",
    "motion_figure": "/v1/figures/motion",
}
STEPS = {"deg": 1.0, "N": 1.0, "": 1.0}


def _resolve(schema: dict[str, Any], node: dict[str, Any]) -> dict[str, Any]:
    """``node`` with its ``$ref`` followed and a nullable ``anyOf`` reduced to its value."""
    while True:
        if "$ref" in node:
            node = {
                **schema["components"]["schemas"][node["$ref"].rsplit("/", 1)[1]],
                **{k: v for k, v in node.items() if k != "$ref"},
            }
        elif "anyOf" in node:
            (value,) = [b for b in node["anyOf"] if b.get("type") != "null"]
            node = {**value, **{k: v for k, v in node.items() if k != "anyOf"}}
        else:
            return node


def _at(schema: dict[str, Any], pointer: str) -> dict[str, Any]:
    node = _resolve(schema, schema["components"]["schemas"]["Task"])
    for name in pointer.strip("/").split("/"):
        node = _resolve(schema, node["properties"][name])
    return node


def _value(task: dict[str, Any], pointer: str) -> Any:
    node: Any = task
    for name in pointer.strip("/").split("/"):
        node = node[name]
    return node


def form(schema: dict[str, Any]) -> dict[str, Any]:
    """The page's form: groups of number fields with their ranges, units and starting
    values, the subject's sexes, and which optional operations the service has."""
    groups = []
    for title, fields in GROUPS:
        items = []
        for pointer, label in fields:
            prop = _at(schema, pointer)
            assert prop.get("type") == "number", pointer
            unit = prop.get("x-unit", "")
            items.append(
                {
                    "pointer": pointer,
                    "label": label,
                    "minimum": prop["minimum"],
                    "maximum": prop["maximum"],
                    "step": STEPS.get(unit, 1.0),
                    "unit": unit,
                    "description": prop.get("description", ""),
                    "value": _value(API_EXAMPLE, pointer),
                }
            )
        groups.append({"title": title, "fields": items})
    sex = _at(schema, "/subject/sex")
    paths = schema.get("paths", {})
    return {
        "sex": {"pointer": "/subject/sex", "options": sex["enum"], "value": "male"},
        "groups": groups,
        "task": copy.deepcopy(API_EXAMPLE),
        "endpoints": {name: path in paths for name, path in OPTIONAL_ENDPOINTS.items()},
    }


def install(app: FastAPI) -> None:
    @app.get("/ui", include_in_schema=False)
    async def ui_page() -> HTMLResponse:
        return HTMLResponse(PAGE.read_text(encoding="utf-8"))

    @app.get("/ui/form.json", include_in_schema=False)
    async def ui_form(request: Request) -> JSONResponse:
        state = request.app.state
        if getattr(state, "ui_form", None) is None:
            state.ui_form = form(app.openapi())
        return JSONResponse(state.ui_form)
