"""The SVG figures: well-formed, complete, inside their canvas, escaped, and served."""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import xml.etree.ElementTree as ET
from typing import Any

import pytest

import ssp_core
from app.examples import ANALYSIS_EXAMPLES, API_EXAMPLE
from app.figures import SVG_MEDIA_TYPE, load_vector_n, motion_svg, nice_ticks, posture_svg
from app.figures import facts as figure_facts
from app.figures.motion import draw as draw_motion
from app.figures.posture import draw
from ssp_core.task import HandLoad
from tests.support import analysis_json

SVG = "{http://www.w3.org/2000/svg}"
DRAWABLE = [
    name for name, ex in ANALYSIS_EXAMPLES.items() if ex.get("x-expected-status", 200) == 200
]


def parse(svg: str) -> ET.Element:
    root = ET.fromstring(svg)
    assert root.tag == f"{SVG}svg"
    return root


def by_id(root: ET.Element, ident: str) -> ET.Element:
    found = [e for e in root.iter() if e.get("id") == ident]
    assert len(found) == 1, ident
    return found[0]


def with_class(root: ET.Element, cls: str) -> list[ET.Element]:
    return [e for e in root.iter() if cls in (e.get("class") or "").split()]


def drawn_points(root: ET.Element) -> list[tuple[str, float, float]]:
    """Every point a line, circle (its extent), polygon, polyline, rect or text puts on the page."""
    points: list[tuple[str, float, float]] = []
    for e in root.iter():
        tag = e.tag.removeprefix(SVG)
        if tag == "line":
            points += [(tag, float(e.get("x1")), float(e.get("y1")))]
            points += [(tag, float(e.get("x2")), float(e.get("y2")))]
        elif tag == "circle":
            cx, cy, r = (float(e.get(k)) for k in ("cx", "cy", "r"))
            points += [(tag, cx - r, cy - r), (tag, cx + r, cy + r)]
        elif tag in ("polygon", "polyline"):
            for pair in e.get("points").split():
                x, y = pair.split(",")
                points.append((tag, float(x), float(y)))
        elif tag == "rect":
            x, y, w, h = (float(e.get(k)) for k in ("x", "y", "width", "height"))
            points += [(tag, x, y), (tag, x + w, y + h)]
        elif tag == "text":
            points.append((tag, float(e.get("x")), float(e.get("y"))))
    return points


def assert_inside_viewbox(root: ET.Element) -> None:
    x0, y0, w, h = (float(v) for v in root.get("viewBox").split())
    points = drawn_points(root)
    assert len(points) > 50
    outside = [p for p in points if not (x0 <= p[1] <= x0 + w and y0 <= p[2] <= y0 + h)]
    assert not outside, outside[:5]
    assert all(math.isfinite(x) and math.isfinite(y) for _, x, y in points)


def analysed(task: dict[str, Any]) -> dict[str, Any]:
    """The analysis in its JSON shape: what the figure is checked against."""
    return analysis_json(task)


def figure(task: dict[str, Any]) -> str:
    """The figure of a task, drawn from its typed analysis."""
    typed = ssp_core.Task.from_dict(task)
    return posture_svg(typed, ssp_core.analyze(typed))


def facts_of(task: dict[str, Any]) -> figure_facts.PostureFacts:
    typed = ssp_core.Task.from_dict(task)
    return figure_facts.read(typed, ssp_core.analyze(typed))


@pytest.fixture(scope="module", params=DRAWABLE)
def example(request) -> tuple[dict[str, Any], dict[str, Any], ET.Element]:
    task = ANALYSIS_EXAMPLES[request.param]["value"]
    return task, analysed(task), parse(figure(task))


def test_every_example_is_drawn_with_its_parts(example):
    task, analysis, root = example
    assert root.find(f"{SVG}title").text.startswith("Posture analysis")
    assert "L5/S1 compression" in root.find(f"{SVG}desc").text
    assert set(root.get("aria-labelledby").split()) == {"figure-title", "figure-desc"}
    for ident in (
        "view-side",
        "view-front",
        "view-top",
        "gauge-l5s1",
        "gauge-l4l5",
        "status",
        "balance-detail",
        "legend",
    ):
        by_id(root, ident)
    for ident in ("view-side", "view-front", "view-top"):
        view = by_id(root, ident)
        joints = {c.get("data-joint") for c in view.iter(f"{SVG}circle") if c.get("data-joint")}
        assert joints == set(analysis["joints"])
        assert len(with_class(view, "segment")) == 13
        loaded = [h for h in ("right", "left") if (task.get("hand_loads") or {}).get(h)]
        hands = sorted(e.get("data-hand") for e in with_class(view, "hand-load"))
        assert hands == sorted(loaded)
        feet = [f for f, v in analysis["ground"]["feet"].items() if v["force_n"][2] > 0]
        assert sorted(e.get("data-foot") for e in with_class(view, "ground-reaction")) == sorted(
            feet
        )
    top = by_id(root, "view-top")
    for cls in ("support-polygon", "stability-region", "cop", "cog"):
        assert len(with_class(top, cls)) == 1, cls
        assert len(with_class(by_id(root, "balance-detail"), cls)) == 1, cls


def test_every_example_stays_inside_its_viewbox(example):
    assert_inside_viewbox(example[2])


def test_warning_lines_fit_the_figure_and_keep_their_start(example):
    """A warning's line under the figure ends inside its width (cut with "…"): the
    default answer's upper_body_strength_unchecked names five entries and ran off it."""
    from app.figures.posture import MARGIN, MAX_WARNINGS, WARNING_CHAR_PX

    _, analysis, root = example
    width = float(root.get("viewBox").split()[2])
    group = by_id(root, "warnings") if analysis["warnings"] else None
    lines = [] if group is None else [e.text or "" for e in group.iter(f"{SVG}text")]
    n = len(analysis["warnings"])
    assert len(lines) == min(n, MAX_WARNINGS) + (n > MAX_WARNINGS)
    for line in lines:
        assert MARGIN + len(line) * WARNING_CHAR_PX <= width - MARGIN + 1e-9
    for line, w in zip(lines[:MAX_WARNINGS], analysis["warnings"], strict=False):
        assert f"⚠ {w['message']} ({w['field']})".startswith(line.rstrip("…"))


def test_gauges_show_the_rounded_compressions_and_both_limits(example):
    _, analysis, root = example
    low_back, limits = analysis["low_back"], analysis["limits"]
    expected = {
        "gauge-l5s1": (low_back["l5s1"]["compression_n"], low_back["l5s1"]["verdict"]),
        "gauge-l4l5": (
            low_back["l4l5"]["min_intensity"]["compression_n"],
            low_back["l4l5"]["verdict"],
        ),
    }
    for ident, (compression_n, verdict) in expected.items():
        gauge = by_id(root, ident)
        (value,) = with_class(gauge, "gauge-value")
        assert value.text == f"{round(compression_n)} N"
        (shown,) = with_class(gauge, "gauge-verdict")
        assert shown.text == verdict.replace("_", " ")
        labels = [e.text for e in with_class(gauge, "limit-label")]
        assert labels == [
            f"action {round(limits['action_n'])} N",
            f"maximum {round(limits['maximum_n'])} N",
        ]
        # the bar ends where the value lies on the gauge's scale, the limits in order
        (bar,) = with_class(gauge, "gauge-bar")
        (action,) = [e for e in with_class(gauge, "limit-action") if e.tag == f"{SVG}line"]
        (maximum,) = [e for e in with_class(gauge, "limit-maximum") if e.tag == f"{SVG}line"]
        end = float(bar.get("x")) + float(bar.get("width"))
        assert float(action.get("x1")) < float(maximum.get("x1"))
        assert (end > float(action.get("x1"))) == (compression_n > limits["action_n"])


def test_views_share_one_scale():
    """The upper arm has one length: the same in px wherever it lies in its view's plane."""
    task = copy.deepcopy(API_EXAMPLE)
    task["posture"]["right"]["upper_arm"] = {"vertical_deg": 0, "horizontal_deg": 90}
    analysis = analysed(task)
    root = parse(figure(task))
    joints = analysis["joints"]
    length_m = math.dist(
        joints["right_shoulder"]["position_m"], joints["right_elbow"]["position_m"]
    )

    def drawn(view: str) -> float:
        (seg,) = [
            e
            for e in with_class(by_id(root, view), "segment")
            if e.get("data-from") == "right_elbow"
        ]
        return math.dist(*((float(seg.get(f"x{i}")), float(seg.get(f"y{i}"))) for i in (1, 2)))

    # horizontal and forward: its full length from the side and from above
    assert drawn("view-side") == pytest.approx(drawn("view-top"), abs=0.2)
    assert drawn("view-side") == pytest.approx(length_m * 150.0, abs=0.2)
    assert drawn("view-front") < 0.05 * drawn("view-side")  # along the line of sight


def test_hand_load_arrows_point_along_the_force():
    task = copy.deepcopy(API_EXAMPLE)
    task["hand_loads"] = {"right": {"magnitude_n": 80, "vertical_deg": 0, "horizontal_deg": 90}}
    load = HandLoad(**task["hand_loads"]["right"])
    assert load_vector_n(load) == pytest.approx((0, 80, 0), abs=1e-9)
    root = parse(figure(task))
    (side,) = with_class(by_id(root, "view-side"), "hand-load")
    (line,) = side.iter(f"{SVG}line")
    assert float(line.get("x2")) > float(line.get("x1"))  # forward is to the right from the side
    assert float(line.get("y2")) == pytest.approx(float(line.get("y1")), abs=0.1)
    (front,) = with_class(by_id(root, "view-front"), "hand-load")
    assert "out-of-plane" in front.get("class")  # toward the viewer in front


def test_figure_is_deterministic():
    assert figure(API_EXAMPLE) == figure(copy.deepcopy(API_EXAMPLE))


def test_a_task_of_a_batch_is_drawn_as_alone():
    """``index`` picks the task of a batch's result: the same figure as its own analysis."""
    tasks = [ssp_core.Task.from_dict(ANALYSIS_EXAMPLES[name]["value"]) for name in DRAWABLE[:3]]
    batch = ssp_core.analyze_batch(tasks)
    for i, task in enumerate(tasks):
        assert posture_svg(task, batch, i) == posture_svg(task, ssp_core.analyze(task))


def test_the_figure_reads_the_typed_result_as_the_json_reports_it(example):
    """The facts the figure draws are the analysis's own numbers and names."""
    task, analysis, _ = example
    facts = facts_of(task)
    assert facts.l5s1_compression_n == pytest.approx(analysis["low_back"]["l5s1"]["compression_n"])
    assert facts.l5s1_verdict == analysis["low_back"]["l5s1"]["verdict"]
    assert facts.balance == analysis["balance"]["status"]
    assert facts.stature_m == analysis["subject"]["stature_m"]
    assert facts.summary is not None
    assert facts.summary.status == analysis["summary"]["status"]
    assert facts.summary.weakest_joint == analysis["summary"]["weakest_joint"]
    assert [m for m, _ in facts.warnings] == [w["message"] for w in analysis["warnings"]]
    for name, joint in analysis["joints"].items():
        assert facts.joints_m[name] == pytest.approx(joint["position_m"], abs=1e-9)
    for foot, value in analysis["ground"]["feet"].items():
        force, point = facts.feet[foot]
        assert force == pytest.approx(value["force_n"], abs=1e-6)
        assert point == pytest.approx(value["point_m"], abs=1e-9)


def test_text_is_escaped():
    hostile = "<script>alert(\"x\")</script> & 'quotes'"
    facts = dataclasses.replace(
        facts_of(API_EXAMPLE),
        warnings=((hostile, "/a&b"),),
        summary=figure_facts.SummaryFacts("caution", hostile, "<b>", None),
    )
    svg = draw(facts)
    assert "<script>" not in svg
    root = parse(svg)
    texts = [e.text or "" for e in root.iter(f"{SVG}text")]
    assert any(hostile in t for t in texts)  # intact once parsed
    assert any("<b>" in t for t in texts)


def test_summary_when_present_else_the_verdicts():
    facts = dataclasses.replace(facts_of(API_EXAMPLE), summary=None)
    (plain,) = with_class(by_id(parse(draw(facts)), "status"), "status-text")
    assert "L5/S1 above action limit" in plain.text
    assert "L4/L5 above action limit" in plain.text
    summary = figure_facts.SummaryFacts("unacceptable", "compression", "right_shoulder", 42.4)
    root = parse(draw(dataclasses.replace(facts, summary=summary)))
    status = by_id(root, "status")
    assert "status-bad" in status.get("class")
    assert [e.text for e in with_class(status, "status-text")] == ["Overall: unacceptable"]
    (detail,) = with_class(status, "status-detail")
    assert "right shoulder (42.4 % capable)" in detail.text  # as the report: 99.9 is not 100


def synthetic_motion(frames: int = 61, rate_hz: float = 30.0) -> figure_facts.MotionFacts:
    """What the motion figure reads of a lift whose dynamic loads exceed the static ones,
    crossing the action limit (the facts of a motion's analysis, made up)."""
    time_s = [i / rate_hz for i in range(frames)]

    def bump(base: float, peak: float, t: float) -> float:
        return base + (peak - base) * math.exp(-(((t - 1.0) / 0.35) ** 2))

    def curve(values: list[float]) -> figure_facts.CurveFacts:
        i = max(range(frames), key=values.__getitem__)
        return figure_facts.CurveFacts(values, (time_s[i], values[i]))

    def kind(factor: float) -> figure_facts.SeriesFacts:
        series = {
            "l5s1_compression_n": [bump(900, 3000 * factor, t) for t in time_s],
            "l4l5_compression_n": [bump(800, 2700 * factor, t) for t in time_s],
            "l5s1_shear_anterior_n": [bump(100, 400 * factor, t) for t in time_s],
            "ground_vertical_n": [bump(850, 850 + 250 * (factor - 1) * 4, t) for t in time_s],
        }
        above = "above_action_limit" if factor > 1.1 else "below_action_limit"
        return figure_facts.SeriesFacts(
            {key: curve(values) for key, values in series.items()},
            l5s1_verdict=above,
            l4l5_verdict="below_action_limit",
            worst_balance="acceptable",
        )

    action_n, maximum_n = ssp_core.data.constants.NIOSH_LIMITS_N
    return figure_facts.MotionFacts(rate_hz, time_s, kind(1.0), kind(1.25), action_n, maximum_n)


def test_motion_figure():
    motion = synthetic_motion()
    svg = draw_motion(motion)
    root = parse(svg)
    assert_inside_viewbox(root)
    chart = by_id(root, "chart-compression")
    series = {e.get("data-series") for e in chart.iter(f"{SVG}polyline")}
    assert series == {
        f"{k}.{s}"
        for k in ("static", "dynamic")
        for s in ("l5s1_compression_n", "l4l5_compression_n")
    }
    for line in chart.iter(f"{SVG}polyline"):
        assert len(line.get("points").split()) == len(motion.time_s)
    labels = [e.text for e in with_class(chart, "limit-label")]
    assert labels == ["action limit 3400 N", "maximum permissible limit 6400 N"]
    ground = by_id(root, "chart-ground")
    assert {e.get("data-series") for e in ground.iter(f"{SVG}polyline")} == {
        "static.ground_vertical_n",
        "dynamic.ground_vertical_n",
    }
    peak = motion.dynamic.curves["l5s1_compression_n"].peak
    assert peak is not None
    (label,) = [
        e
        for e in with_class(chart, "peak-label")
        if e.get("data-series") == "dynamic.l5s1_compression_n"
    ]
    assert label.text == f"peak {round(peak[1])} N at {peak[0]:.2f} s"
    (dynamic,) = with_class(by_id(root, "verdicts"), "verdict-dynamic")
    assert dynamic.text.startswith("Dynamic: L5/S1 above action limit")
    # the same limits as the analysis when given
    custom = draw_motion(motion, (3000.0, 6000.0))
    assert "action limit 3000 N" in custom
    assert draw_motion(dataclasses.replace(motion, action_n=3000.0, maximum_n=6000.0)) == custom


def test_a_motion_with_unsolved_l4l5_frames_is_drawn_around_them():
    """An unsolved L4/L5 program leaves a frame without a value (NaN): its curve breaks
    there (no NaN coordinate, no failure), and a series never solved has no peak."""
    motion = synthetic_motion()
    curves = motion.dynamic.curves
    values = list(curves["l4l5_compression_n"].values)
    values[20:25] = [math.nan] * 5
    never = figure_facts.CurveFacts([math.nan] * len(values), None)
    static = dataclasses.replace(
        motion.static, curves={**motion.static.curves, "l4l5_compression_n": never}
    )
    gap = figure_facts.CurveFacts(values, curves["l4l5_compression_n"].peak)
    dynamic = dataclasses.replace(motion.dynamic, curves={**curves, "l4l5_compression_n": gap})
    svg = draw_motion(dataclasses.replace(motion, static=static, dynamic=dynamic))
    assert "nan" not in svg.lower()
    root = parse(svg)
    assert_inside_viewbox(root)
    lines = [
        len(e.get("points").split())
        for e in by_id(root, "chart-compression").iter(f"{SVG}polyline")
        if e.get("data-series") == "dynamic.l4l5_compression_n"
    ]
    assert lines == [20, len(values) - 25]
    labels = {e.get("data-series") for e in with_class(root, "peak-label")}
    assert "static.l4l5_compression_n" not in labels and "dynamic.l4l5_compression_n" in labels


def test_nice_ticks():
    assert nice_ticks(0, 3000) == [0, 1000, 2000, 3000]
    assert nice_ticks(0, 2.0, 8) == [0, 0.5, 1.0, 1.5, 2.0]
    ticks = nice_ticks(0, 7040)
    assert ticks[0] <= 0 and ticks[-1] >= 7040


# --- the endpoint ---------------------------------------------------------------------------


def test_endpoint_answers_svg(client):
    r = client.post("/v1/figures/posture", json=ANALYSIS_EXAMPLES["we2"]["value"])
    assert r.status_code == 200
    assert r.headers["content-type"].startswith(SVG_MEDIA_TYPE)
    root = parse(r.text)
    analysis = analysed(ANALYSIS_EXAMPLES["we2"]["value"])
    (value,) = with_class(by_id(root, "gauge-l5s1"), "gauge-value")
    assert value.text == f"{round(analysis['low_back']['l5s1']['compression_n'])} N"


def test_endpoint_problems_are_those_of_analyses(client, problem):
    bad = copy.deepcopy(API_EXAMPLE)
    bad["posture"]["trunk"]["flexion_deg"] = 500
    for body in (bad, ANALYSIS_EXAMPLES["lifted_off"]["value"]):
        figure = client.post("/v1/figures/posture", json=body)
        analysis = client.post("/v1/analyses", json=body)
        got, want = problem(figure, 422), problem(analysis, 422)
        assert got["errors"] == want["errors"]
        assert got["instance"] == "/v1/figures/posture"
    r = client.post(
        "/v1/figures/posture", content=b"{", headers={"content-type": "application/json"}
    )
    problem(r, 400)
    r = client.post("/v1/figures/posture", content=b"x", headers={"content-type": "text/plain"})
    problem(r, 415)
    big = b'{"a": "' + b"x" * (70 * 1024) + b'"}'
    r = client.post(
        "/v1/figures/posture", content=big, headers={"content-type": "application/json"}
    )
    problem(r, 413)


def test_endpoint_needs_a_key_when_keys_are_set(make_client, problem):
    c = make_client(api_keys=["k1"])
    problem(c.post("/v1/figures/posture", json=API_EXAMPLE), 401)
    r = c.post("/v1/figures/posture", json=API_EXAMPLE, headers={"X-API-Key": "k1"})
    assert r.status_code == 200


# --- the page -------------------------------------------------------------------------------


def test_ui_page_and_its_assets_are_served(client):
    page = client.get("/ui")
    assert page.status_code == 200
    assert page.headers["content-type"].startswith("text/html")
    assets = re.findall(r'(?:src|href)="([^"]+)"', page.text)
    assert {"static/ui/ui.js", "static/ui/ui.css"} <= set(assets)
    for asset in assets:
        assert "//" not in asset  # every asset from this service, relative to the page
        assert client.get("/" + asset).status_code == 200, asset


def test_ui_form_ranges_are_the_schemas(client, openapi_schema):
    form = client.get("/ui/form.json").json()
    fields = {f["pointer"]: f for g in form["groups"] for f in g["fields"]}
    # the subject's percentile or stature and mass, trunk, two sides, two hand loads
    assert len(fields) == 3 + 3 + 2 * 6 + 2 * 3
    trunk = openapi_schema["components"]["schemas"]["Trunk"]["properties"]["flexion_deg"]
    flexion = fields["/posture/trunk/flexion_deg"]
    assert (flexion["minimum"], flexion["maximum"]) == (trunk["minimum"], trunk["maximum"])
    assert flexion["unit"] == "deg"
    assert (
        fields["/hand_loads/left/magnitude_n"]["maximum"] == ssp_core.data.constants.HAND_LOAD_MAX_N
    )
    for pointer, field in fields.items():
        assert field["minimum"] <= field["value"] <= field["maximum"], pointer
    assert form["sex"]["options"] == ["male", "female"]
    # the optional operations are offered exactly when the schema has them
    assert form["endpoints"] == {
        "max_load": "/v1/analyses:max-load" in openapi_schema["paths"],
        "motions": "/v1/motions" in openapi_schema["paths"],
        "motion_figure": "/v1/figures/motion" in openapi_schema["paths"],
    }


@pytest.mark.parametrize("name", ["we7", "lift", "landmarks"])
def test_motion_endpoint_draws_every_motion_example(client, name):
    """POST /v1/figures/motion: the worked example WE7 and the Swagger examples of POST
    /v1/motions, drawn from the real analysis: every frame in each series, the peak labels
    those of the answer."""
    from app.examples import MOTION_EXAMPLES, WE7_MOTION

    motion = WE7_MOTION if name == "we7" else MOTION_EXAMPLES[name]["value"]
    r = client.post("/v1/figures/motion", json=motion)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith(SVG_MEDIA_TYPE)
    root = parse(r.text)
    assert_inside_viewbox(root)
    result = client.post("/v1/motions", json=motion).json()
    chart = by_id(root, "chart-compression")
    for line in chart.iter(f"{SVG}polyline"):
        assert len(line.get("points").split()) == result["frames"]
    peak = result["dynamic"]["peaks"]["l5s1_compression_n"]
    labels = [e.text for e in with_class(chart, "peak-label")]
    assert f"peak {round(peak['value'])} N at {peak['time_s']:.2f} s" in labels
    assert "action limit 3400 N" in r.text  # the motion's own (default) limits
    assert r.text == motion_svg(ssp_core.analyze_motion(motion))  # the library's figure


def test_the_motion_figure_draws_the_motions_own_limits():
    from app.examples import WE7_MOTION

    motion = copy.deepcopy(WE7_MOTION)
    motion.setdefault("options", {})["limits"] = {"action_n": 2500.0, "maximum_n": 5000.0}
    svg = motion_svg(ssp_core.analyze_motion(motion))
    assert "action limit 2500 N" in svg and "maximum permissible limit 5000 N" in svg


def test_motion_endpoint_problems_are_those_of_motions(client, problem):
    from app.examples import WE7_MOTION

    motion = copy.deepcopy(WE7_MOTION)
    motion["frames"] = motion["frames"][:5]
    a = problem(client.post("/v1/figures/motion", json=motion), 422)
    b = problem(client.post("/v1/motions", json=motion), 422)
    assert a["errors"] == b["errors"]
