"""The analyst's page /ui in a real browser: sliders move the figure and the numbers, a bad
value is named next to its field, and nothing leaves the machine. Also Swagger's first
screen (operations in view, no Authorize button on an open service).

Needs Debian's Chromium at /usr/bin/chromium; skipped without it. With
``SSP_UPDATE_SCREENSHOTS=1`` the screenshots are written to docs/img (ui.png,
figure-posture.png, figure-motion.png); otherwise to a temporary directory.
"""

from __future__ import annotations

import contextlib
import json
import os
import statistics
from pathlib import Path
from urllib.parse import urlsplit

import pytest

import ssp_core
from app.examples import ANALYSIS_EXAMPLES
from app.figures import motion_svg, posture_svg
from tests.support import analysis_json

pytestmark = pytest.mark.browser

UI_TIMEOUT_MS = 60_000  # a guard against a stuck page, not a measurement
DOCS_IMG = Path(__file__).resolve().parents[1] / "docs" / "img"
FLEXION = "posture-trunk-flexion_deg"


@pytest.fixture(scope="module")
def image_dir(tmp_path_factory) -> Path:
    if os.environ.get("SSP_UPDATE_SCREENSHOTS") == "1":
        DOCS_IMG.mkdir(parents=True, exist_ok=True)
        return DOCS_IMG
    return tmp_path_factory.mktemp("img")


class Watch:
    """Every request the page makes (each must be to this machine), console errors and
    uncaught exceptions."""

    def __init__(self, context, page) -> None:
        self.urls: list[str] = []
        self.console_errors: list[str] = []
        self.page_errors: list[str] = []
        context.route("**/*", self._route)
        page.on("console", lambda m: m.type == "error" and self.console_errors.append(m.text))
        page.on("pageerror", lambda e: self.page_errors.append(str(e)))

    def _route(self, route) -> None:
        url = route.request.url
        self.urls.append(url)
        if urlsplit(url).hostname == "127.0.0.1" or url.startswith(("data:", "blob:")):
            route.continue_()
        else:
            route.abort()


def updates(page) -> int:
    return int(page.locator("#figure").get_attribute("data-updates"))


def wait_for_update(page, after: int) -> None:
    page.wait_for_function(f"Number(document.getElementById('figure').dataset.updates) > {after}")


def test_sliders_drive_the_figure_and_numbers(browser, server_url, image_dir):
    from playwright.sync_api import expect

    context = browser.new_context(viewport={"width": 1440, "height": 1000})
    page = context.new_page()
    watch = Watch(context, page)
    page.set_default_timeout(UI_TIMEOUT_MS)
    try:
        page.goto(f"{server_url}/ui", wait_until="load")
        wait_for_update(page, 0)
        l5s1 = page.locator("#l5s1-value")
        before_number = l5s1.inner_text()
        gauge = page.locator("#figure-svg svg #gauge-l5s1")
        before_gauge = gauge.get_attribute("data-compression-n")
        assert before_number == f"{before_gauge} N"
        assert page.locator("#figure-svg svg #view-side").count() == 1
        assert page.locator("#l5s1-verdict").inner_text() == "above action limit"

        # move the trunk-flexion slider, one step at a time, as a hand would
        slider = page.locator(f"#range-{FLEXION}")
        latencies_ms = []
        for value in (60, 70, 80, 90):
            n = updates(page)
            slider.fill(str(value))
            wait_for_update(page, n)
            latencies_ms.append(page.evaluate("window.sspUi.lastLatencyMs"))
            assert page.locator(f"#num-{FLEXION}").input_value() == str(value)
        after_number = l5s1.inner_text()
        assert after_number != before_number
        assert gauge.get_attribute("data-compression-n") != before_gauge
        assert after_number == f"{gauge.get_attribute('data-compression-n')} N"
        print(
            f"\nslider input -> figure updated (in page, incl. the {100} ms debounce): "
            f"median {statistics.median(latencies_ms):.0f} ms, "
            f"max {max(latencies_ms):.0f} ms over {len(latencies_ms)} moves: "
            + ", ".join(f"{x:.0f}" for x in latencies_ms)
        )
        page.locator("#range-posture-right-upper_arm-vertical_deg").fill("-30")
        wait_for_update(page, updates(page))
        slider.fill("55")
        wait_for_update(page, updates(page))
        assert watch.console_errors == []
        page.screenshot(path=str(image_dir / "ui.png"), full_page=False)

        # a value out of range: the problem's message next to that field
        number = page.locator(f"#num-{FLEXION}")
        number.fill("500")
        error = page.locator(f"#err-{FLEXION}")
        expect(error).to_contain_text("500 is out of range")
        expect(error).to_contain_text("a number from 0 to 180 deg")
        expect(page.locator(f"#field-{FLEXION}")).to_have_class("field invalid")
        expect(page.locator("#problem")).to_be_visible()
        # and a good one clears it
        n = updates(page)
        number.fill("50")
        wait_for_update(page, n)
        expect(error).to_have_text("")
        expect(page.locator("#problem")).to_be_hidden()
        # the service has a max-load operation: its button finds the load for this posture
        button = page.locator("#max-load")
        expect(button).to_be_visible()
        button.click()
        expect(page.locator("#max-load-result")).to_contain_text("maximum total")
        expect(page.locator("#max-load-result")).to_contain_text("bound by")
        # a motion (JSON) uploaded: its numbers and its plot
        from app.examples import WE7_MOTION

        motion_file = image_dir / "motion-upload.json"
        motion_file.write_text(json.dumps(WE7_MOTION))
        page.locator("#motion-upload").set_input_files(str(motion_file))
        expect(page.locator("#motion-result")).to_contain_text("71 frames")
        expect(page.locator("#motion-figure svg #chart-compression")).to_have_count(1)
        # a file that is not a motion: its problem on the motion's line; the analysis,
        # still that of the form's values, is not marked out of date
        not_a_motion = image_dir / "not-a-motion.json"
        not_a_motion.write_text(json.dumps({"subject": {"sex": "male", "percentile": 50}}))
        page.locator("#motion-upload").set_input_files(str(not_a_motion))
        expect(page.locator("#motion-result")).to_contain_text("Not done")
        expect(page.locator("#motion-result")).to_contain_text("/frames: is required")
        expect(page.locator("#motion-figure svg")).to_have_count(0)
        expect(page.locator("#stale-note")).to_be_hidden()
        expect(page.locator("#problem")).to_be_hidden()
        assert "stale" not in (page.locator("#numbers").get_attribute("class") or "")
        motion_file.unlink()
        not_a_motion.unlink()
    finally:
        context.close()
    assert watch.page_errors == []
    # the 422 is the only thing the browser logs (as a failed resource load), nothing else
    assert all("422" in m for m in watch.console_errors), watch.console_errors
    assert watch.urls and all(urlsplit(u).hostname == "127.0.0.1" for u in watch.urls), [
        u for u in watch.urls if urlsplit(u).hostname != "127.0.0.1"
    ]


def test_swagger_shows_operations_first_and_no_authorize(browser, server_url):
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    watch = Watch(context, page)
    page.set_default_timeout(UI_TIMEOUT_MS)
    try:
        page.goto(f"{server_url}/docs", wait_until="load")
        first = page.locator(".opblock").first
        first.wait_for()
        box = first.bounding_box()
        assert box is not None and box["y"] + box["height"] <= 900  # on the first screen
        assert page.locator("button.authorize").count() == 0
        assert page.locator(".authorization__btn").count() == 0  # no padlocks
    finally:
        context.close()
    assert watch.page_errors == []


def _render(browser, svg: str, path: Path) -> None:
    """An SVG to PNG through Chromium (no other renderer needed)."""
    context = browser.new_context(viewport={"width": 1200, "height": 900})
    page = context.new_page()
    try:
        page.set_content(f'<html><body style="margin:0;background:#fff">{svg}</body></html>')
        page.locator("svg").first.screenshot(path=str(path))
    finally:
        context.close()


def test_render_the_figures(browser, image_dir):
    task = ssp_core.Task.from_dict(ANALYSIS_EXAMPLES["we3"]["value"])
    posture = posture_svg(task, ssp_core.analyze(task))
    _render(browser, posture, image_dir / "figure-posture.png")
    from app.examples import WE7_MOTION

    we7 = ssp_core.analyze_motion(WE7_MOTION)  # the worked example WE7, analysed
    _render(browser, motion_svg(we7), image_dir / "figure-motion.png")
    for name in ("figure-posture.png", "figure-motion.png"):
        assert (image_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_last_input_wins_and_a_summary_is_shown(browser, server_url):
    """An answer that comes after a newer input is dropped: the requests for one slider
    value are held back until the next value's have been answered and shown, and the page
    cancels them instead of showing them late. With a summary in the analysis (added here
    to each answer, as the service will have one), its status and weakest joint show."""
    import json

    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import expect

    from app.examples import API_EXAMPLE

    summary = {
        "status": "caution",
        "weakest_joint": "right_shoulder",
        "weakest_percent_capable": 61.6,
    }
    held: list[object] = []

    def route(route) -> None:
        body = route.request.post_data_json or {}
        if body.get("posture", {}).get("trunk", {}).get("flexion_deg") == 20:
            held.append(route)  # answered only after 85's answers are shown
            return
        if not route.request.url.endswith("/v1/ui/analysis"):
            route.continue_()
            return
        response = route.fetch()
        answer = response.json()
        if response.status == 200:
            answer["analysis"]["summary"] = summary
        route.fulfill(response=response, body=json.dumps(answer))

    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    watch = Watch(context, page)
    context.route("**/v1/**", route)
    page.set_default_timeout(UI_TIMEOUT_MS)
    try:
        page.goto(f"{server_url}/ui", wait_until="load")
        wait_for_update(page, 0)
        expect(page.locator("#summary-status")).to_have_text("caution")
        expect(page.locator("#weakest-joint")).to_have_text(
            "weakest: right shoulder (61.6 % capable)"
        )
        slider = page.locator(f"#range-{FLEXION}")
        n = updates(page)
        slider.fill("20")
        for _ in range(UI_TIMEOUT_MS // 20):  # the one request for 20
            if len(held) == 1:
                break
            page.wait_for_timeout(20)
        assert len(held) == 1
        slider.fill("85")
        wait_for_update(page, n)
        assert page.evaluate("window.sspUi.cancelled") == 1
        for stale in held:  # too late: the page has given up on them
            with contextlib.suppress(PlaywrightError):  # a cancelled request may be gone
                stale.continue_()
        assert slider.input_value() == "85"
        task = json.loads(json.dumps(API_EXAMPLE))
        task["posture"]["trunk"]["flexion_deg"] = 85
        expected = analysis_json(task)["low_back"]["l5s1"]
        shown = f"{round(expected['compression_n'])} N"
        expect(page.locator("#l5s1-value")).to_have_text(shown)
        gauge = page.locator("#figure-svg svg #gauge-l5s1")
        assert gauge.get_attribute("data-compression-n") == str(round(expected["compression_n"]))
        assert updates(page) == n + 1  # 20's answer was never shown
    finally:
        context.close()
    assert watch.page_errors == []
    assert all("ERR_ABORTED" in m or "net::" in m for m in watch.console_errors), (
        watch.console_errors
    )


def test_the_page_as_a_new_analyst_uses_it(browser, server_url, image_dir):
    """One analysis per change; a bad value marks the cards stale and says so in words;
    the warnings, the strength entries, stature and mass, the supporting foot and English
    units; the maximum load on its own line; a motion's plot as wide as the results."""
    from playwright.sync_api import expect

    from app.examples import API_EXAMPLE, WE7_MOTION
    from ssp_core.data import constants as K

    context = browser.new_context(viewport={"width": 1440, "height": 1000})
    page = context.new_page()
    watch = Watch(context, page)
    page.set_default_timeout(UI_TIMEOUT_MS)
    posts: list[str] = []
    page.on("request", lambda r: r.method == "POST" and posts.append(urlsplit(r.url).path))
    try:
        page.goto(f"{server_url}/ui", wait_until="load")
        wait_for_update(page, 0)
        # one request per slider move
        posts.clear()
        n = updates(page)
        page.locator(f"#range-{FLEXION}").fill("70")
        wait_for_update(page, n)
        assert posts == ["/v1/ui/analysis"]
        expect(page.locator(f"label[for=num-{FLEXION}]")).to_contain_text("90 = erect")
        # every strength entry is listed, with its percent capable or "no table"
        rows = page.locator("#strength-table tbody tr")
        task = json.loads(json.dumps(API_EXAMPLE))
        task["posture"]["trunk"]["flexion_deg"] = 70
        analysis = analysis_json(task)
        expect(rows).to_have_count(len(analysis["strength"]))
        hip = page.locator("#strength-table tr[data-entry=right_hip] td").nth(2)
        pc = analysis["strength"]["right_hip"]["percent_capable"]
        expect(hip).to_have_text(f"{pc:.1f}")
        # the answer's warnings are shown, as the service words them
        shown = page.locator("#warnings li")
        expect(shown).to_have_count(len(analysis["warnings"]))
        # a bad value: the cards are marked stale and the banner speaks to a person
        number = page.locator(f"#num-{FLEXION}")
        number.fill("500")
        banner = page.locator("#problem")
        expect(banner).to_contain_text("Not analysed: one value needs changing")
        assert "see errors" not in banner.inner_text()
        expect(page.locator("#numbers")).to_have_class("numbers stale")
        expect(page.locator("#stale-note")).to_be_visible()
        n = updates(page)
        number.fill("70")
        wait_for_update(page, n)
        expect(page.locator("#numbers")).to_have_class("numbers")
        expect(page.locator("#stale-note")).to_be_hidden()
        # stature and mass instead of the percentile; one foot
        page.locator("#subject-form-measured").check()
        expect(page.locator("#field-subject-percentile")).to_be_hidden()
        n = updates(page)
        page.locator("#num-subject-stature_m").fill("1.9")
        wait_for_update(page, n)
        n = updates(page)
        page.locator("#support").select_option("left")
        wait_for_update(page, n)
        task["subject"] = {"sex": "male", "stature_m": 1.9, "mass_kg": 75.0}
        task["options"] = {"support": "left"}
        want = analysis_json(task)
        expect(page.locator("#l5s1-value")).to_have_text(
            f"{round(want['low_back']['l5s1']['compression_n'])} N"
        )
        # English units: the same task, shown in lb and in
        page.locator("#units-english").check()
        lb = want["low_back"]["l5s1"]["compression_n"] / K.N_PER_LBF
        expect(page.locator("#l5s1-value")).to_have_text(f"{round(lb)} lb")
        stature = page.locator("#num-subject-stature_m")
        assert float(stature.input_value()) == pytest.approx(1.9 / K.M_PER_IN, abs=1e-3)
        expect(page.locator("label[for=num-subject-stature_m]")).to_contain_text("(in)")
        # a load typed in lb is sent in N
        n = updates(page)
        page.locator("#num-hand_loads-right-magnitude_n").fill("20")
        wait_for_update(page, n)
        task["hand_loads"]["right"]["magnitude_n"] = 20 * K.N_PER_LBF
        want = analysis_json(task)
        lb = want["low_back"]["l5s1"]["compression_n"] / K.N_PER_LBF
        expect(page.locator("#l5s1-value")).to_have_text(f"{round(lb)} lb")
        page.locator("#units-si").check()
        # the maximum load on its own line, below its button
        page.locator("#max-load").click()
        result = page.locator("#max-load-result")
        expect(result).to_contain_text("maximum total hand load")
        button_box = page.locator("#max-load").bounding_box()
        result_box = result.bounding_box()
        assert (
            button_box and result_box and result_box["y"] >= button_box["y"] + button_box["height"]
        )
        # an uploaded motion is drawn in the results column, not squeezed into the form's
        motion_file = image_dir / "motion-upload.json"
        motion_file.write_text(json.dumps(WE7_MOTION))
        page.locator("#motion-upload").set_input_files(str(motion_file))
        plot = page.locator("#motion-figure svg")
        expect(plot).to_have_count(1)
        motion_file.unlink()
        plot_box, form_box = plot.bounding_box(), page.locator("#task-form").bounding_box()
        assert plot_box and form_box and plot_box["width"] > 1.5 * form_box["width"]
        page.locator("#motion-section").scroll_into_view_if_needed()
        page.screenshot(path=str(image_dir / "ui-analyst.png"), full_page=True)
    finally:
        context.close()
    assert watch.page_errors == []
    assert all("422" in m for m in watch.console_errors), watch.console_errors
