"""The /ui page's "predict a lift" panel in a real browser: the posture taken as the start
and the end, a prediction, its numbers, the motion's figure and the motion to download."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytestmark = pytest.mark.browser

UI_TIMEOUT_MS = 120_000  # a guard against a stuck page (a prediction solves), not a measurement


def test_predict_a_lift_from_the_page(browser, server_url):
    context = browser.new_context(viewport={"width": 1440, "height": 1400}, accept_downloads=True)
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.set_default_timeout(UI_TIMEOUT_MS)
    try:
        page.goto(f"{server_url}/ui", wait_until="load")
        page.wait_for_function("Number(document.getElementById('figure').dataset.updates) > 0")
        page.locator("#predict-start-kind").select_option("grip")
        page.locator("#predict-end-capture").click()  # the page's posture as the end
        assert "trunk" in page.locator("#predict-end-note").inner_text()
        page.locator("#predict-run").click()
        page.wait_for_function(
            "['done', 'failed'].includes(document.getElementById('predict').dataset.state)"
        )
        assert page.locator("#predict").get_attribute("data-state") == "done"
        text = page.locator("#predict-result").inner_text()
        assert "solver:" in text, text
        assert "L5/S1 peak" in text
        assert page.locator("#predict-figure svg").count() == 1
        # the panel keeps to its column (a long result line once widened it under the
        # results), and the motion's figure is drawn in the wide results column
        panel, form = page.locator("#predict").bounding_box(), page.locator("form.controls")
        assert (
            panel["x"] + panel["width"] <= form.bounding_box()["x"] + form.bounding_box()["width"]
        )
        assert page.evaluate("(e => e.scrollWidth <= e.clientWidth)", form.element_handle())
        figure, results = page.locator("#predict-figure svg"), page.locator("#results")
        assert figure.bounding_box()["width"] >= 0.9 * results.bounding_box()["width"] - 40
        with page.expect_download() as info:
            page.locator("#predict-download").click()
        motion = json.loads(Path(info.value.path()).read_text(encoding="utf-8"))
        assert motion["smoothing"] == {"method": "none"}
        assert len(motion["frames"]) >= 10
        assert not errors, errors
    finally:
        context.close()
