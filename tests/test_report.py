"""The printable report (POST /v1/reports, ``ssp report``): its content, the PDF, the
problems, and every Swagger example of /v1/analyses. The real-browser checks (console,
requests, printed pages) are in test_report_browser.py."""

from __future__ import annotations

import copy
import html
import io
import re

import pytest

import ssp_core
from app import report
from app.cli import main
from app.examples import ANALYSIS_EXAMPLES, WITH_FATIGUE

from .report_support import expected_numbers, missing, pdf_pages_and_text
from .support import analysis_json


def _text_of(page: str) -> str:
    """The visible text of the HTML (tags dropped, entities read)."""
    body = re.sub(r"<style>.*?</style>", " ", page, flags=re.S)
    return html.unescape(re.sub(r"<[^>]+>", " ", body))


@pytest.fixture(scope="module")
def fatigue_report() -> tuple[str, bytes, dict]:
    task = ssp_core.Task.from_dict(WITH_FATIGUE)
    return (
        report.render(task, "html").decode(),
        report.render(task, "pdf"),
        analysis_json(WITH_FATIGUE),
    )


def test_html_carries_the_answer(fatigue_report) -> None:
    page, _, analysis = fatigue_report
    text = _text_of(page)
    assert missing(text, expected_numbers(analysis)) == []
    assert WITH_FATIGUE["name"] in text and f"ssp {report.content.version()}" in text
    assert "status is unacceptable, limited by fatigue" in text and "no population" in text
    # the warnings in full sentences, the sources in a line
    assert "The L5/S1 lateral bending and twisting moments" in text
    assert "Potvin 2012" in text and "Frey-Law & Avin 2010" in text


def test_html_is_self_contained(fatigue_report) -> None:
    page, _, _ = fatigue_report
    # no stylesheet, script, image or font to fetch: only the SVG's namespace names a URL
    assert re.findall(r"(?:src|href)\s*=", page) == []
    assert "<script" not in page and "@import" not in page and "url(" not in page
    assert set(re.findall(r"https?://[^\s\"'<>]+", page)) <= {"http://www.w3.org/2000/svg"}
    assert page.count("<svg") >= 1 and 'id="view-side"' in page


def test_pdf_has_one_or_two_pages_and_the_same_numbers(fatigue_report) -> None:
    _, pdf, analysis = fatigue_report
    assert pdf.startswith(b"%PDF-")
    pages, text = pdf_pages_and_text(pdf)
    assert 1 <= pages <= 2
    assert missing(text, expected_numbers(analysis)) == []
    assert "Overall: unacceptable" in text


def test_without_a_name_or_fatigue() -> None:
    task = {k: v for k, v in WITH_FATIGUE.items() if k not in ("name", "options")}
    page = _text_of(report.render(ssp_core.Task.from_dict(task)).decode())
    assert report.content.UNTITLED in page and "Localized fatigue" not in page


def test_the_figure_prints_its_signs_in_the_embedded_font() -> None:
    """The posture figure's arrows and signs print in the PDF as in the HTML (they were ?
    in fpdf2's Latin-1 core fonts), and no core font is used at all."""
    import pypdf

    task = ssp_core.Task.from_dict(WITH_FATIGUE)
    svg = report.build(task).figure_svg
    signs = sorted({c for c in svg if ord(c) > 255 and c in "←→⊙⊗⚠"})
    assert len(signs) >= 3, signs  # the figure uses them: the test checks something
    pdf = report.render(task, "pdf")
    _, text = pdf_pages_and_text(pdf)
    assert [c for c in signs if c not in text] == []
    fonts = set()
    for page in pypdf.PdfReader(io.BytesIO(pdf)).pages:
        resources = page["/Resources"]
        found = list(resources.get("/Font", {}).values())
        for xobject in resources.get("/XObject", {}).values():
            found += list(xobject.get_object().get("/Resources", {}).get("/Font", {}).values())
        fonts |= {str(f.get_object()["/BaseFont"]).split("+")[-1] for f in found}
    assert fonts and all(f.startswith("DejaVuSans") for f in fonts), fonts


def test_a_name_beyond_latin1_prints_as_given() -> None:
    name = "Łódź hala 3 — Σ ≤ 5, ящик, Ærø"
    _, text = pdf_pages_and_text(
        report.render(ssp_core.Task.from_dict({**WITH_FATIGUE, "name": name}), "pdf")
    )
    assert name in text
    assert "not in this PDF's font" not in text


def test_characters_the_font_lacks_are_named_not_lost() -> None:
    """A name the font cannot draw is still in the HTML report as given; the PDF shows
    ? for the missing characters and says which, and where to see them."""
    name = "倉庫 A — Łódź"
    task = ssp_core.Task.from_dict({**WITH_FATIGUE, "name": name})
    assert name in _text_of(report.render(task, "html").decode())
    _, text = pdf_pages_and_text(report.render(task, "pdf"))
    assert "?? A — Łódź" in text
    assert "(U+5009, U+5EAB) are not in this PDF's font" in re.sub(r"\s+", " ", text)


@pytest.mark.parametrize("name", sorted(ANALYSIS_EXAMPLES))
def test_every_swagger_example_of_analyses_renders(client, name: str) -> None:
    example = ANALYSIS_EXAMPLES[name]
    status = example.get("x-expected-status", 200)
    html_r = client.post("/v1/reports", json=example["value"])
    pdf_r = client.post("/v1/reports", params={"format": "pdf"}, json=example["value"])
    assert html_r.status_code == pdf_r.status_code == status, html_r.text[:300]
    if status != 200:
        # the same problem as POST /v1/analyses gives
        plain = client.post("/v1/analyses", json=example["value"])
        assert html_r.json()["errors"] == plain.json()["errors"]
        return
    assert html_r.headers["content-type"].startswith("text/html")
    assert pdf_r.headers["content-type"] == "application/pdf"
    analysis = client.post("/v1/analyses", json=example["value"]).json()
    assert missing(_text_of(html_r.text), expected_numbers(analysis)) == []
    pages, text = pdf_pages_and_text(pdf_r.content)
    assert 1 <= pages <= 2 and missing(text, expected_numbers(analysis)) == []


def test_bad_task_and_bad_format_are_422(client, problem) -> None:
    bad = copy.deepcopy(WITH_FATIGUE)
    bad["options"]["fatigue"]["exertion_duration_s"] = 11
    body = problem(client.post("/v1/reports", json=bad), 422)
    assert [e["pointer"] for e in body["errors"]] == ["/options/fatigue/exertion_duration_s"]
    body = problem(client.post("/v1/reports", params={"format": "docx"}, json=WITH_FATIGUE), 422)
    assert [e.get("parameter") for e in body["errors"]] == ["format"]
    long_name = {**WITH_FATIGUE, "name": "x" * 201}
    body = problem(client.post("/v1/reports", json=long_name), 422)
    assert [e["pointer"] for e in body["errors"]] == ["/name"]


def test_cli_writes_html_and_pdf(tmp_path, capsys) -> None:
    import json

    task = tmp_path / "task.json"
    task.write_text(json.dumps(WITH_FATIGUE))
    assert main(["report", str(task), "-o", str(tmp_path / "job.html")]) == 0
    assert WITH_FATIGUE["name"] in (tmp_path / "job.html").read_text()
    assert main(["report", str(task), "-o", str(tmp_path / "job.pdf")]) == 0
    pages, _ = pdf_pages_and_text((tmp_path / "job.pdf").read_bytes())
    assert 1 <= pages <= 2
    assert main(["report", str(task), "-o", str(tmp_path / "job.docx")]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**WITH_FATIGUE, "name": 5}))
    assert main(["report", str(bad), "-o", str(tmp_path / "bad.html")]) == 1
    assert "/name" in capsys.readouterr().err
    assert not (tmp_path / "bad.html").exists()


def test_a_report_body_has_a_single_task_limit(client, problem) -> None:
    # like POST /v1/analyses: a task's body is at most 64 KiB, refused unread beyond
    body = {**WITH_FATIGUE, "name": "x" * 70_000}
    problem(client.post("/v1/reports", json=body), 413)


@pytest.mark.parametrize("bad", ["\x00", "\x07", "\t", "\n", "\u202e", "\u2066"])
def test_a_name_with_a_control_character_is_refused_naming_it(client, bad: str) -> None:
    """A name titles the printed report: a control character would print as nothing or ?,
    a bidirectional override would reverse the text after it."""
    name = f"line 3{bad}box"
    for path in ("/v1/reports", "/v1/analyses"):
        r = client.post(path, json={**WITH_FATIGUE, "name": name})
        assert r.status_code == 422, r.text
        (err,) = r.json()["errors"]
        assert err["pointer"] == "/name"
        assert err["message"] == f"holds the control character U+{ord(bad):04X}"
    ok = client.post("/v1/reports", json={**WITH_FATIGUE, "name": "Łódź — hala 3, ящик"})
    assert ok.status_code == 200
