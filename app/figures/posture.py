"""The posture figure: one analysed task as an SVG document.

Three orthographic views of the link model at one common scale (px per metre), with the
hand loads and ground reactions as arrows and the base of support from above; under
them the low-back compressions against their limits, the base of support magnified and
a legend; over them the subject and the summary's answer. Groups carry ids and classes
(``view-side``, ``view-front``, ``view-top``, ``gauge-l5s1``, ``gauge-l4l5``,
``balance-detail``, ``status``, …) that tests and style sheets can find.
"""

from __future__ import annotations

from ssp_core.results import Analyses
from ssp_core.task import Task

from . import facts as facts_mod
from . import svg
from .facts import PostureFacts
from .panels import DETAIL_SIZE, detail_svg, gauges_svg, legend_svg
from .scene import SCALE_PX_PER_M, Panel, Scene, panels, scene
from .style import (
    BACKGROUND,
    FONT,
    GAP,
    INK,
    MARGIN,
    MUTED,
    PANEL_TITLE_H,
    STATUS_COLOURS,
    WARNING_COLOUR,
    level,
    newtons,
    words,
    worst,
)
from .views import view_svg

HEADER_H = 64.0
BOTTOM_H = 196.0
FOOTER_LINE_H = 15.0
MAX_WARNINGS = 4  # listed under the figure; the analysis has them all
# a warning's line is cut to the figure's width (11 px text: about 6.2 px a character),
# ending in "…"; its full text is in the analysis's warnings
WARNING_CHAR_PX = 6.2
MIN_WIDTH = 900.0
LEGEND_W = 220.0


def posture_svg(task: Task, analysis: Analyses, index: int = 0) -> str:
    """The figure of task ``index`` of ``analysis`` (the analysis of ``task``, whose hand
    loads give the arrows at the hands), as an SVG document (UTF-8 text, no XML
    declaration). Lengths in the views are at ``SCALE_PX_PER_M``; force arrows are to a
    scale of their own and labelled in N."""
    return draw(facts_mod.read(task, analysis, index))


def _placed_panels(the_scene: Scene, stature_m: float) -> tuple[list[Panel], float]:
    """The views side by side under the header, all as tall as the tallest (the extra is
    sky); and the row's height."""
    views_top = MARGIN + HEADER_H + PANEL_TITLE_H
    placed = panels(the_scene, stature_m)
    left = MARGIN
    for panel in placed:
        panel.left, panel.top = left, views_top
        left += panel.width + GAP
    row_h = max(p.height for p in placed)
    for panel in placed:
        panel.v_max += (row_h - panel.height) / SCALE_PX_PER_M
    return placed, row_h


def draw(facts: PostureFacts) -> str:
    """The figure of what :func:`facts.read` took from an analysis."""
    the_scene = scene(facts)
    placed, row_h = _placed_panels(the_scene, facts.stature_m)
    right = placed[-1].left + placed[-1].width
    width = max(right + MARGIN, MIN_WIDTH)
    bottom_top = placed[0].top + row_h + GAP + PANEL_TITLE_H
    footer_top = bottom_top + BOTTOM_H
    shown = min(len(facts.warnings), MAX_WARNINGS) + (len(facts.warnings) > MAX_WARNINGS)
    height = footer_top + FOOTER_LINE_H * shown + MARGIN + 14.0
    gauge_w = min(420.0, width - 2 * MARGIN - DETAIL_SIZE - LEGEND_W - 2 * GAP)
    detail_left = MARGIN + gauge_w + 2 * GAP
    return "".join(
        (
            _opening(facts, width, height),
            _header(facts, width),
            *(view_svg(panel, the_scene) for panel in placed),
            gauges_svg(facts, MARGIN, bottom_top, gauge_w),
            detail_svg(detail_left, bottom_top, the_scene, facts),
            legend_svg(detail_left + DETAIL_SIZE + 2 * GAP, bottom_top),
            _warnings(facts, footer_top + 4.0, width),
            svg.text(
                width - MARGIN,
                height - MARGIN + 4.0,
                "Lengths to one scale in all views; "
                "force arrows to a scale of their own per kind, values in N.",
                class_="note",
                font_size=10,
                fill=MUTED,
                text_anchor="end",
            ),
            "</svg>",
        )
    )


def subject_line(facts: PostureFacts) -> str:
    bits = [facts.sex]
    if facts.percentile is not None:
        bits.append(f"P{facts.percentile:g}")
    bits += [f"{facts.stature_m:.2f} m", f"{facts.mass_kg:.1f} kg"]
    return ", ".join(b for b in bits if b)


def status(facts: PostureFacts) -> tuple[str, str, list[str]]:
    """(level, headline, detail lines) of the summary, or of the verdicts without one."""
    s = facts.summary
    if s is not None:
        lines = []
        if s.limiting:
            lines.append(f"Limiting: {words(s.limiting)}")
        if s.weakest_joint:
            pct = s.weakest_percent_capable
            lines.append(
                f"Weakest joint: {words(s.weakest_joint)}"
                + (f" ({pct:.1f} % capable)" if pct is not None else "")  # as the report
            )
        return level(s.status), f"Overall: {words(s.status)}", lines
    verdicts = (facts.l5s1_verdict, facts.l4l5_verdict, facts.balance)
    parts = [
        f"{name} {words(v)}"
        for name, v in zip(("L5/S1", "L4/L5", "balance"), verdicts, strict=True)
        if v
    ]
    return worst("good", *(level(v) for v in verdicts if v)), " · ".join(parts), []


def _description(facts: PostureFacts, headline: str) -> str:
    subject = subject_line(facts)
    desc = [f"Subject {subject}."]
    for name, n, verdict in (
        ("L5/S1", facts.l5s1_compression_n, facts.l5s1_verdict),
        ("L4/L5", facts.l4l5_compression_n, facts.l4l5_verdict),
    ):
        if n is not None:
            desc.append(
                f"{name} compression {newtons(n)}" + (f" ({words(verdict)})." if verdict else ".")
            )
    desc += [f"Balance {words(facts.balance)}.", headline + "."]
    return " ".join(desc)


def _opening(facts: PostureFacts, width: float, height: float) -> str:
    """The ``<svg>`` tag, title, description and background."""
    _, headline, _ = status(facts)
    w, h = svg.num(width), svg.num(height)
    return (
        f'<svg xmlns="{svg.SVG_NS}" viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img"'
        f' aria-labelledby="figure-title figure-desc" font-family="{svg.esc(FONT)}"'
        ' class="ssp-figure ssp-posture">'
        f'<title id="figure-title">Posture analysis: {svg.esc_text(subject_line(facts))}</title>'
        f'<desc id="figure-desc">{svg.esc_text(_description(facts, headline))} Three '
        "orthographic views of the link model at one scale, hand loads and ground reactions "
        "as arrows, the base of support from above, and the low-back compressions against "
        "their limits.</desc>" + svg.rect(0, 0, width, height, fill=BACKGROUND, class_="background")
    )


def _header(facts: PostureFacts, width: float) -> str:
    """The subject and the status band."""
    status_level, headline, detail = status(facts)
    strong, pale = STATUS_COLOURS[status_level]
    band_y = MARGIN + 24.0
    band = [
        svg.rect(
            MARGIN,
            band_y,
            width - 2 * MARGIN,
            28.0,
            rx=4.0,
            fill=pale,
            stroke=strong,
        ),
        svg.text(
            MARGIN + 10.0,
            band_y + 19.0,
            headline,
            class_="status-text",
            font_size=14,
            font_weight="bold",
            fill=strong,
        ),
    ]
    if detail:
        band.append(
            svg.text(
                width - MARGIN - 10.0,
                band_y + 19.0,
                " · ".join(detail),
                class_="status-detail",
                font_size=12,
                fill=INK,
                text_anchor="end",
            )
        )
    title = svg.text(
        MARGIN,
        MARGIN + 14.0,
        f"Posture analysis — {subject_line(facts)}",
        class_="figure-title",
        font_size=16,
        font_weight="bold",
        fill=INK,
    )
    return svg.group(
        title, svg.group(*band, id="status", class_=f"status status-{status_level}"), id="header"
    )


def _fitted(line: str, chars: int) -> str:
    return line if len(line) <= chars else line[: chars - 1].rstrip() + "…"


def _warnings(facts: PostureFacts, top: float, width: float) -> str:
    if not facts.warnings:
        return ""
    look = {"class_": "warning", "font_size": 11, "fill": WARNING_COLOUR}
    chars = int((width - 2 * MARGIN) / WARNING_CHAR_PX)
    lines = [
        _fitted(f"⚠ {message} ({field})", chars) for message, field in facts.warnings[:MAX_WARNINGS]
    ]
    if len(facts.warnings) > MAX_WARNINGS:
        lines.append(f"… and {len(facts.warnings) - MAX_WARNINGS} more warnings")
    return svg.group(
        *(svg.text(MARGIN, top + k * FOOTER_LINE_H, t, **look) for k, t in enumerate(lines)),
        id="warnings",
    )
