"""One task's printable report: ``POST /v1/reports`` and ``ssp report``.

:func:`render` analyses a task and returns the document: HTML (a Jinja2 template with
print CSS, self-contained: the styles and the posture figure are inline, nothing is
fetched) or PDF (fpdf2: pure Python, installs from a wheel, draws the same figure from
its SVG and needs no browser at run time). Both read the same :class:`content.Report`,
so they carry the same words and numbers. Laid out for A4 or Letter in one to three
pages (three only with a long fatigue table).
"""

from __future__ import annotations

import datetime as dt
from functools import cache
from importlib import resources
from typing import Any, Literal

import jinja2

import ssp_core

from ..figures import posture_svg
from . import content
from .content import Report

Format = Literal["html", "pdf"]
FORMATS: tuple[str, ...] = ("html", "pdf")
MEDIA_TYPES = {"html": "text/html; charset=utf-8", "pdf": "application/pdf"}


@cache
def _template() -> jinja2.Template:
    here = resources.files(__package__)
    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)
    return env.from_string(here.joinpath("report.html").read_text(encoding="utf-8"))


@cache
def _css() -> str:
    return resources.files(__package__).joinpath("report.css").read_text(encoding="utf-8")


def build(task: ssp_core.Task, now: dt.datetime | None = None) -> Report:
    """The report's content for a validated task (InvalidInput when it cannot be
    analysed, as ``POST /v1/analyses`` answers)."""
    analyses = ssp_core.analyze(task)
    request = task.model_dump(mode="json", exclude_none=True)
    analysis = ssp_core.encode.analysis(analyses)
    return content.build(request, analysis, posture_svg(task, analyses), now)


def to_html(report: Report) -> str:
    """The report as one self-contained HTML document."""
    return _template().render(r=report, css=_css())


def to_pdf(report: Report) -> bytes:
    """The report as a PDF document."""
    from . import pdf

    return pdf.render(report)


def render(task: ssp_core.Task, fmt: str = "html", now: dt.datetime | None = None) -> bytes:
    """The report of ``task`` as ``fmt`` (html or pdf) bytes."""
    report = build(task, now)
    if fmt == "pdf":
        return to_pdf(report)
    return to_html(report).encode("utf-8")


def from_dict(data: Any) -> ssp_core.Task:
    """A task from its JSON shape (InvalidInput naming every bad field)."""
    return ssp_core.Task.from_dict(data)
