"""The report as PDF, drawn with fpdf2 from the same :class:`~app.report.content.Report`
as the HTML page.

The text is set in DejaVu Sans (``fonts/``, embedded as a subset: Latin, Greek,
Cyrillic and the mathematical signs the report uses), so a task's name prints as given.
A character the font lacks (a CJK name, say) cannot be drawn: it is shown as ``?`` and
the report says so in its first lines, pointing to the HTML report, which shows every
character. The posture figure is drawn by fpdf2 in the same embedded font (its SVG names
DejaVu Sans first, the family the font is registered under), so its arrows and signs
(← ⊙ ⊗ ⚠ ...) print as in the HTML report.
"""

from __future__ import annotations

import functools
import io
import re
from pathlib import Path

from fontTools.ttLib import TTFont
from fpdf import FPDF
from fpdf.fonts import FontFace

from .content import Bar, Report, Table

_TONE_RGB = {"ok": "#4a9d4a", "warn": "#d9a21b", "bad": "#c43c3c"}
_STATUS_RGB = {"ok": (216, 240, 216), "warn": (251, 231, 181), "bad": (246, 201, 201)}
_HEAD = FontFace(emphasis="BOLD", fill_color=(240, 240, 240))
#: the family the font is registered under: the figures' SVG names it first (figures.style)
_FONT = "DejaVu Sans"
_FONT_FILES = {"": "DejaVuSans.ttf", "B": "DejaVuSans-Bold.ttf", "I": "DejaVuSans-Oblique.ttf"}
_FONT_DIR = Path(__file__).with_name("fonts")
MISSING_GLYPH = "?"
_NOT_DRAWN = functools.partial(re.compile(r"<(title|desc)\b[^>]*>.*?</\1>", re.S).sub, "")
_PAGE_W_MM = 190.0  # within A4's and Letter's widths less the margins
# the posture figure (944 x 713): 160 mm wide is 121 mm tall, which leaves the tables,
# the fatigue table and every warning of a loaded task room on the second page
_FIGURE_W_MM = 160.0
_MARGIN_MM = 10.0


@functools.cache
def _drawable() -> frozenset[int]:
    """The code points every face of the font draws."""
    faces = [TTFont(_FONT_DIR / f, lazy=True).getBestCmap() for f in _FONT_FILES.values()]
    return frozenset.intersection(*(frozenset(c) for c in faces))


def undrawable(text: str) -> str:
    """The characters of ``text`` the report's font cannot draw, each once, in order."""
    if text.isascii():
        return ""
    have = _drawable()
    return "".join(dict.fromkeys(c for c in text if ord(c) not in have and not c.isspace()))


def drawable(text: str) -> str:
    """``text`` with the characters the font lacks shown as ``?``."""
    missing = undrawable(text)
    return text if not missing else "".join(MISSING_GLYPH if c in missing else c for c in text)


def _bar_svg(bar: Bar) -> bytes:
    fill = _TONE_RGB.get(bar.tone, "#4a9d4a")
    value = max(0.0, min(100.0, bar.value))
    return (
        '<svg xmlns="http://www.w3.org/2000/svg" width="100" height="10" viewBox="0 0 100 10">'
        '<rect x="0" y="1.5" width="100" height="7" fill="#eeeeee" stroke="#bbbbbb" '
        f'stroke-width="0.5"/><rect x="0" y="1.5" width="{value:.1f}" height="7" '
        f'fill="{fill}"/></svg>'
    ).encode()


class _Doc(FPDF):
    def __init__(self, report: Report) -> None:
        # Letter is 216 mm wide, A4 297 mm tall: the content fits both (190 x ~260 mm)
        super().__init__(orientation="portrait", unit="mm", format=(215.9, 279.4))
        self.report = report
        for style, name in _FONT_FILES.items():
            self.add_font(_FONT, style, _FONT_DIR / name)
        self.set_margins(_MARGIN_MM, _MARGIN_MM, _MARGIN_MM)
        self.set_auto_page_break(True, margin=_MARGIN_MM)
        self.set_title(report.title)
        self.set_creator(f"ssp {report.version}")

    def heading(self, text: str) -> None:
        self.set_font(_FONT, "B", 9.5)
        self.cell(0, 5, drawable(text), new_x="LMARGIN", new_y="NEXT")
        self.set_draw_color(150, 150, 150)
        self.line(self.l_margin, self.get_y(), self.l_margin + _PAGE_W_MM, self.get_y())
        self.ln(0.8)

    def paragraph(self, text: str, size: float = 8.5, style: str = "") -> None:
        self.set_font(_FONT, style, size)
        self.multi_cell(0, 3.8, drawable(text), new_x="LMARGIN", new_y="NEXT")

    def table_of(self, t: Table, widths: tuple[float, ...], size: float = 7.5) -> None:
        self.heading(t.title)
        self.set_font(_FONT, "", size)
        header = [*t.header, *([""] if t.bars else [])]
        with self.table(
            col_widths=widths,
            width=_PAGE_W_MM,
            text_align="LEFT",
            line_height=3.4,
            headings_style=_HEAD,
            borders_layout="HORIZONTAL_LINES",
            padding=0.6,
            first_row_as_headings=True,
        ) as table:
            row = table.row()
            for h in header:
                row.cell(drawable(h))
            for k, cells in enumerate(t.rows):
                row = table.row()
                unchecked = bool(t.bars) and t.bars[k] is None
                style = FontFace(emphasis="ITALICS", color=(110, 110, 110)) if unchecked else None
                for c in cells:
                    row.cell(drawable(c), style=style)
                if t.bars:
                    bar = t.bars[k]
                    if bar is None:
                        row.cell("")
                    else:
                        row.cell(img=io.BytesIO(_bar_svg(bar)), img_fill_width=True)
        if t.note:
            self.paragraph(t.note, 7)
        self.ln(1)


def _texts(report: Report) -> str:
    """Every text the PDF sets in its font."""
    tables = [report.subject, report.loads, report.trunk, report.posture, report.low_back]
    tables += [report.balance, report.strength, *([report.fatigue] if report.fatigue else [])]
    cells = [c for t in tables for row in (t.header, *t.rows) for c in row]
    notes = [t.title + " " + (t.note or "") for t in tables]
    parts = [report.title, *report.summary, *report.fatigue_summary, *report.warnings]
    return "\n".join([*parts, report.sources, *notes, *cells])


def render(report: Report) -> bytes:
    """The PDF document of ``report``."""
    doc = _Doc(report)
    doc.add_page()
    doc.set_font(_FONT, "B", 15)
    doc.multi_cell(0, 7, drawable(report.title), new_x="LMARGIN", new_y="NEXT")
    doc.paragraph(f"Static strength report — {report.date} — ssp {report.version}", 8.5)
    missing = undrawable(_texts(report))
    if missing:
        doc.paragraph(
            f"Some characters of this task ({', '.join(f'U+{ord(c):04X}' for c in missing)}) "
            f"are not in this PDF's font and are shown as {MISSING_GLYPH}; the HTML report "
            "shows them all.",
            8.5,
            "B",
        )
    doc.set_fill_color(*_STATUS_RGB[report.status_tone])
    doc.set_font(_FONT, "B", 9)
    doc.cell(60, 5, f"Overall: {report.status}", fill=True, new_x="LMARGIN", new_y="NEXT")
    doc.ln(1)
    doc.heading("Summary")
    for line in report.summary:
        doc.paragraph(line)
    doc.ln(1)
    # fpdf2 draws no <title> or <desc> (it would log each); the figure's text is kept
    svg = _NOT_DRAWN(drawable(report.figure_svg)).encode("utf-8")
    doc.image(io.BytesIO(svg), x=doc.l_margin + (_PAGE_W_MM - _FIGURE_W_MM) / 2, w=_FIGURE_W_MM)
    doc.ln(1)
    doc.table_of(report.subject, (1, 1, 1, 1))
    doc.table_of(report.loads, (1, 1, 1, 1))
    doc.table_of(report.trunk, (1, 1, 1))
    doc.table_of(report.posture, (2, 1, 1))
    doc.table_of(report.low_back, (5, 2.2, 2.2, 3.5, 2.5))
    doc.table_of(report.balance, (1, 1.5, 1, 1.5))
    doc.table_of(report.strength, (3.2, 2.2, 1.8, 1.8, 2.8, 2.4))
    if report.fatigue is not None:
        for line in report.fatigue_summary:
            doc.paragraph(line)
        doc.table_of(report.fatigue, (2, 2, 4, 4, 4, 2), size=6.5)
    doc.heading("Warnings")
    for w in report.warnings or ["None."]:
        doc.paragraph(f"- {w}", 8)
    doc.ln(1)
    doc.paragraph(f"Sources: {report.sources}", 7)
    return bytes(doc.output())
