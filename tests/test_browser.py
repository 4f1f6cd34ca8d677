"""A real browser runs a worked example from /docs, with no network beyond loopback.

Needs Debian's Chromium at /usr/bin/chromium (``apt-get install -y chromium``); skipped
without it. Playwright drives it; no browser is downloaded.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from urllib.parse import urlsplit

import pytest

pytestmark = pytest.mark.browser

LOOPBACK = {"127.0.0.1", "localhost", "::1", "[::1]"}
SCREENSHOT = Path(os.environ.get("SSP_SCREENSHOT", "/tmp/ssp-docs-we2.png"))
UI_TIMEOUT_MS = 60_000  # a guard against a stuck page, not a measurement


def test_swagger_ui_runs_a_worked_example_offline(browser, server_url):
    from playwright.sync_api import expect

    context = browser.new_context(viewport={"width": 1280, "height": 2200})
    outside: list[str] = []

    def only_loopback(route) -> None:
        host = urlsplit(route.request.url).hostname or ""
        if route.request.url.startswith(("http://", "https://", "ws://", "wss://")) and (
            host not in LOOPBACK
        ):
            outside.append(route.request.url)
            route.abort()
        else:
            route.continue_()

    context.route("**/*", only_loopback)
    page = context.new_page()
    page.set_default_timeout(UI_TIMEOUT_MS)
    try:
        page.goto(f"{server_url}/docs", wait_until="load")
        op = page.locator("#operations-analyses-analyze_task")
        op.locator(".opblock-summary").first.click()
        op.locator("button.try-out__btn").click()
        examples = op.locator(".opblock-section-request-body select.examples-select-element")
        examples.wait_for()
        labels = examples.locator("option").all_inner_texts()
        we2 = next(label for label in labels if label.startswith("WE2"))
        examples.select_option(label=we2)
        body = op.locator("textarea.body-param__text")
        expect(body).to_have_value(re.compile(r'"flexion_deg": 30\b'))  # WE2's, not the default
        op.locator("button.execute").click()
        row = op.locator(".live-responses-table tr.response")
        row.first.wait_for()
        status = row.locator("td.response-col_status").first.inner_text().strip()
        text = row.locator("td.response-col_description").first.inner_text()
        op.scroll_into_view_if_needed()
        page.screenshot(path=str(SCREENSHOT), full_page=False)
    finally:
        context.close()
    assert status == "200"
    assert '"compression_n"' in text
    assert '"unacceptable"' in text  # WE2's balance
    assert outside == []
