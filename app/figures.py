"""Server-side SVG figures of an analysis (and, for later, of a motion).

``posture_svg(task, analysis)`` draws the link model of an analysis in three orthographic
views at one common scale (px per metre), with the hand loads, the ground reactions, the
base of support and the low-back compressions against their limits. ``motion_svg`` plots
a motion's compression and ground-force series over time.

The SVG is built as a string: no plotting stack, no randomness, no clock, so that the
same analysis gives the same bytes (a figure can be cached or compared). Every text is a
real ``<text>`` element (selectable, read by screen readers), every value that came from a
client or from the core is XML-escaped, and the groups carry ids and classes
(``view-side``, ``view-front``, ``view-top``, ``gauge-l5s1``, ``gauge-l4l5``,
``balance-detail``, ``status``, …) that tests and style sheets can find. Colours are
presentation attributes rather than a ``<style>`` sheet, so that a figure inlined in a
page neither takes styles from it nor leaks styles into it.

Coordinates are those of the analysis (docs/model.md §1): +X the subject's right, +Y
forward, +Z up, metres. The hand-load direction is the model's,
``magnitude · (cos e cos a, cos e sin a, sin e)`` with ``e = vertical_deg`` and
``a = horizontal_deg`` (docs/model.md §3).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import escape as _escape

from ssp_core.data import constants as K

SVG_MEDIA_TYPE = "image/svg+xml"

# --- look ----------------------------------------------------------------------------------

FONT = "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif"
INK = "#1d232b"
MUTED = "#5b6570"
FRAME = "#c9d0d8"
RIGHT_COLOUR = "#1f5fa8"  # the subject's right side
LEFT_COLOUR = "#d07a1a"  # the subject's left side
CENTRE_COLOUR = "#3a4450"  # spine, pelvis, shoulder line
LOAD_COLOUR = "#b3261e"  # hand loads
GROUND_COLOUR = "#2e7d32"  # ground reactions
SUPPORT_FILL = "#e6ebf0"
STABILITY_COLOUR = "#4f7db3"
COP_COLOUR = "#b3261e"
COG_COLOUR = "#1d232b"

STATUS_COLOURS = {  # verdict or status -> (strong colour, pale background)
    "good": ("#2e7d32", "#e8f3e8"),
    "caution": ("#a86400", "#fbf0dc"),
    "bad": ("#b3261e", "#fbe5e3"),
    "unknown": ("#5b6570", "#eef0f2"),
}
LEVELS = {
    "below_action_limit": "good",
    "above_action_limit": "caution",
    "above_maximum_permissible_limit": "bad",
    "acceptable": "good",
    "critical": "caution",
    "caution": "caution",
    "unacceptable": "bad",
}
SEVERITY = {"good": 0, "unknown": 1, "caution": 2, "bad": 3}

# --- layout (px) ---------------------------------------------------------------------------

SCALE_PX_PER_M = 150.0  # the one scale of the three views
MARGIN = 16.0
GAP = 16.0
HEADER_H = 64.0
PANEL_TITLE_H = 22.0
PANEL_PAD = 10.0
BOTTOM_H = 196.0
FOOTER_LINE_H = 15.0
MAX_WARNINGS = 4  # listed under the figure; the analysis has them all
DETAIL_SIZE = 170.0  # the base-of-support detail, px square

# Frame of each view in statures, so that the framing stays put while a posture changes
# (the figure in the web page does not jump as a slider moves); content outside it
# widens the frame.
SAGITTAL_Y_RANGE_H = (-0.45, 0.65)
LATERAL_X_RANGE_H = (-0.5, 0.5)
HEIGHT_Z_RANGE_H = (0.0, 1.12)

# Arrow lengths in metres of the drawing. Forces are no lengths: each kind is drawn to its
# own scale (the largest of its kind at full length) and labelled with its value.
HAND_ARROW_M = 0.28
HAND_ARROW_MIN_M = 0.08
GROUND_ARROW_M = 0.16
GROUND_ARROW_MIN_M = 0.08
BELOW_GROUND_M = GROUND_ARROW_M + 0.05
# an arrow whose projection is shorter than this fraction of its length is drawn as ⊙ or ⊗
OUT_OF_PLANE_FRACTION = 0.3
SCALE_BAR_M = 0.5
ARROW_WIDTH = 2.2  # px
LABEL_W, LABEL_H = 44.0, 13.0  # the room a force label takes, px

SIDES = ("right", "left")
JOINT_SIDE = {
    "right_hand": "right",
    "right_elbow": "right",
    "right_shoulder": "right",
    "right_hip": "right",
    "right_knee": "right",
    "right_ankle": "right",
    "left_hand": "left",
    "left_elbow": "left",
    "left_shoulder": "left",
    "left_hip": "left",
    "left_knee": "left",
    "left_ankle": "left",
    "l4l5": "centre",
    "l5s1": "centre",
    "hip_center": "centre",
}
SHOULDER_CENTRE = "shoulder_center"  # not a joint of the analysis: the shoulders' midpoint
SEGMENTS = (  # (from, to, side)
    ("right_hand", "right_elbow", "right"),
    ("right_elbow", "right_shoulder", "right"),
    ("left_hand", "left_elbow", "left"),
    ("left_elbow", "left_shoulder", "left"),
    ("right_shoulder", "left_shoulder", "centre"),
    ("l4l5", SHOULDER_CENTRE, "centre"),
    ("l5s1", "l4l5", "centre"),
    ("hip_center", "l5s1", "centre"),
    ("right_hip", "left_hip", "centre"),
    ("right_hip", "right_knee", "right"),
    ("right_knee", "right_ankle", "right"),
    ("left_hip", "left_knee", "left"),
    ("left_knee", "left_ankle", "left"),
)
SIDE_COLOURS = {"right": RIGHT_COLOUR, "left": LEFT_COLOUR, "centre": CENTRE_COLOUR}

Vec = Sequence[float]


# --- small helpers ---------------------------------------------------------------------------


_SPECIAL = re.compile("[<>&\"']").search
_ENTITIES = {'"': "&quot;", "'": "&apos;"}


def esc(text: object) -> str:
    """``text`` as XML character data or attribute value (quotes escaped too)."""
    s = str(text)
    # most strings (colours, classes, numbers) need nothing: one scan instead of five
    return _escape(s, _ENTITIES) if _SPECIAL(s) else s


def num(x: float) -> str:
    """A coordinate in px: one decimal, never ``-0.0`` (the same bytes for the same figure)."""
    s = f"{x:.1f}"
    return "0.0" if s == "-0.0" else s


def newtons(x: float) -> str:
    """A force in whole newtons, as the figure prints it."""
    return f"{round(x):d} N"


def words(code: str) -> str:
    """``above_action_limit`` -> ``above action limit``."""
    return str(code).replace("_", " ")


def level(code: object) -> str:
    return LEVELS.get(str(code), "unknown")


def worst(*levels: str) -> str:
    return max(levels, key=SEVERITY.__getitem__)


_ATTRIBUTE_NAMES: dict[str, str] = {"class_": "class"}


def attrs(**kw: object) -> str:
    """Attributes in the order given; ``class_`` is ``class``, ``_`` in names becomes ``-``."""
    parts = []
    names = _ATTRIBUTE_NAMES
    for key, value in kw.items():
        if value is None:
            continue
        name = names.get(key)
        if name is None:
            name = names[key] = key.replace("_", "-")
        if isinstance(value, str):
            parts.append(f' {name}="{esc(value)}"')
        else:
            x = f"{value:.1f}"
            parts.append(f' {name}="{"0.0" if x == "-0.0" else x}"')
    return "".join(parts)


def el(tag: str, **kw: object) -> str:
    """An empty element ``<tag …/>``."""
    return f"<{tag}{attrs(**kw)}/>"


def text(x: float, y: float, content: object, **kw: object) -> str:
    return f"<text{attrs(x=x, y=y, **kw)}>{esc(content)}</text>"


def load_vector_n(load: Mapping[str, Any]) -> tuple[float, float, float]:
    """The force on a hand, N: ``magnitude · (cos e cos a, cos e sin a, sin e)``."""
    m = float(load.get("magnitude_n", 0.0))
    e = math.radians(float(load.get("vertical_deg", 0.0)))
    a = math.radians(float(load.get("horizontal_deg", 0.0)))
    return (m * math.cos(e) * math.cos(a), m * math.cos(e) * math.sin(a), m * math.sin(e))


def _norm(v: Vec) -> float:
    return math.sqrt(sum(c * c for c in v))


def _scaled(v: Vec, length: float) -> tuple[float, float, float]:
    n = _norm(v)
    if n == 0.0:
        return (0.0, 0.0, 0.0)
    return (v[0] * length / n, v[1] * length / n, v[2] * length / n)


def _arrow_length_m(force_n: float, largest_n: float, full_m: float, least_m: float) -> float:
    if force_n <= 0.0 or largest_n <= 0.0:
        return 0.0
    return max(least_m, full_m * force_n / largest_n)


# --- views ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class View:
    """An orthographic view: which global axes run right and up on the page, and which
    one points at the viewer (for drawing order and for out-of-plane arrows)."""

    id: str
    title: str
    h_axis: int
    h_sign: float
    v_axis: int
    depth_axis: int
    depth_sign: float  # +1: a larger coordinate on this axis is nearer the viewer
    h_label: str
    v_label: str

    def plane(self, p: Vec) -> tuple[float, float]:
        return (self.h_sign * p[self.h_axis], p[self.v_axis])

    def depth(self, p: Vec) -> float:
        return self.depth_sign * p[self.depth_axis]


SIDE_VIEW = View(
    "view-side", "From the right side", 1, 1.0, 2, 0, 1.0, "Y forward (m) →", "Z up (m)"
)
# seen from in front, the subject's right (+X) is on the page's left
FRONT_VIEW = View(
    "view-front", "From the front", 0, -1.0, 2, 1, 1.0, "← X to the subject's right (m)", "Z up (m)"
)
TOP_VIEW = View("view-top", "From above", 0, 1.0, 1, 2, 1.0, "X right (m) →", "Y forward (m)")
VIEWS = (SIDE_VIEW, FRONT_VIEW, TOP_VIEW)


@dataclass
class Panel:
    """A view placed on the page: plane bounds (m) mapped at the common scale."""

    view: View
    h_min: float
    h_max: float
    v_min: float
    v_max: float
    left: float = 0.0
    top: float = 0.0

    @property
    def width(self) -> float:
        return (self.h_max - self.h_min) * SCALE_PX_PER_M + 2 * PANEL_PAD

    @property
    def height(self) -> float:
        return (self.v_max - self.v_min) * SCALE_PX_PER_M + 2 * PANEL_PAD

    def xy(self, p: Vec) -> tuple[float, float]:
        h, v = self.view.plane(p)
        return self.point(h, v)

    def point(self, h: float, v: float) -> tuple[float, float]:
        x = self.left + PANEL_PAD + (h - self.h_min) * SCALE_PX_PER_M
        y = self.top + PANEL_PAD + (self.v_max - v) * SCALE_PX_PER_M
        return x, y

    def clamp(self, x: float, y: float, margin: float = 4.0) -> tuple[float, float]:
        """A text anchor kept inside the panel."""
        x = min(max(x, self.left + margin), self.left + self.width - margin)
        y = min(max(y, self.top + 12.0), self.top + self.height - margin)
        return x, y


@dataclass
class Scene:
    """What the three views draw, in metres."""

    joints: dict[str, tuple[float, float, float]]
    hand_loads: list[tuple[str, tuple[float, float, float], float]]  # hand, vector m, N
    ground: list[tuple[str, tuple[float, float, float], tuple[float, float, float], float]]
    support: list[tuple[float, float]]
    stability: list[tuple[float, float]]
    cop: tuple[float, float] | None
    cog: tuple[float, float, float] | None

    def points(self, view: View) -> Iterable[tuple[float, float]]:
        for p in self.joints.values():
            yield view.plane(p)
        for hand, vec, _ in self.hand_loads:
            p = self.joints[f"{hand}_hand"]
            yield view.plane((p[0] + vec[0], p[1] + vec[1], p[2] + vec[2]))
        for _, point, vec, _ in self.ground:
            yield view.plane(point)
            yield view.plane((point[0] - vec[0], point[1] - vec[1], point[2] - vec[2]))
        if view is TOP_VIEW:
            yield from ((p[0], p[1]) for p in self.support)
            yield from ((p[0], p[1]) for p in self.stability)
            if self.cop is not None:
                yield self.cop
        if self.cog is not None:
            yield view.plane(self.cog)


def _vec3(value: Any) -> tuple[float, float, float]:
    x, y, z = (float(c) for c in value)
    return (x, y, z)


def _scene(task: Mapping[str, Any], analysis: Mapping[str, Any]) -> Scene:
    joints = {name: _vec3(j["position_m"]) for name, j in analysis["joints"].items()}
    if "right_shoulder" in joints and "left_shoulder" in joints:
        r, lft = joints["right_shoulder"], joints["left_shoulder"]
        joints[SHOULDER_CENTRE] = ((r[0] + lft[0]) / 2, (r[1] + lft[1]) / 2, (r[2] + lft[2]) / 2)

    loads = task.get("hand_loads") or {}
    forces = {
        hand: load_vector_n(loads[hand])
        for hand in SIDES
        if loads.get(hand) and f"{hand}_hand" in joints
    }
    largest = max((_norm(f) for f in forces.values()), default=0.0)
    hand_loads = []
    for hand, force in forces.items():
        length = _arrow_length_m(_norm(force), largest, HAND_ARROW_M, HAND_ARROW_MIN_M)
        if length > 0.0:
            hand_loads.append((hand, _scaled(force, length), _norm(force)))

    feet = (analysis.get("ground") or {}).get("feet") or {}
    reactions = {foot: _vec3(feet[foot]["force_n"]) for foot in SIDES if foot in feet}
    largest = max((_norm(f) for f in reactions.values()), default=0.0)
    ground = []
    for foot, force in reactions.items():
        length = _arrow_length_m(_norm(force), largest, GROUND_ARROW_M, GROUND_ARROW_MIN_M)
        if length > 0.0:
            x, y = (float(c) for c in feet[foot]["point_m"])
            ground.append((foot, (x, y, 0.0), _scaled(force, length), _norm(force)))

    balance = analysis.get("balance") or {}

    def polygon(key: str) -> list[tuple[float, float]]:
        return [(float(p[0]), float(p[1])) for p in balance.get(key) or []]

    cop = balance.get("center_of_pressure_m")
    cog = balance.get("center_of_gravity_m")
    return Scene(
        joints=joints,
        hand_loads=hand_loads,
        ground=ground,
        support=polygon("support_polygon_m"),
        stability=polygon("stability_region_m"),
        cop=None if cop is None else (float(cop[0]), float(cop[1])),
        cog=None if cog is None else _vec3(cog),
    )


def _panels(scene: Scene, stature_m: float) -> list[Panel]:
    """The three panels, each framed by the stature and widened to fit what it draws."""
    ranges = {
        0: tuple(k * stature_m for k in LATERAL_X_RANGE_H),
        1: tuple(k * stature_m for k in SAGITTAL_Y_RANGE_H),
        2: (HEIGHT_Z_RANGE_H[0] * stature_m - BELOW_GROUND_M, HEIGHT_Z_RANGE_H[1] * stature_m),
    }
    panels = []
    for view in VIEWS:
        h_lo, h_hi = sorted(view.h_sign * c for c in ranges[view.h_axis])
        v_lo, v_hi = ranges[view.v_axis]
        for h, v in scene.points(view):
            h_lo, h_hi = min(h_lo, h - 0.03), max(h_hi, h + 0.03)
            v_lo, v_hi = min(v_lo, v - 0.03), max(v_hi, v + 0.03)
        panels.append(Panel(view, h_lo, h_hi, v_lo, v_hi))
    return panels


# --- drawing primitives ------------------------------------------------------------------------


def _line(x1: float, y1: float, x2: float, y2: float, **kw: object) -> str:
    return f"<line{attrs(x1=x1, y1=y1, x2=x2, y2=y2, **kw)}/>"


def _polygon(points: Iterable[tuple[float, float]], **kw: object) -> str:
    pts = " ".join(f"{num(x)},{num(y)}" for x, y in points)
    return f'<polygon points="{pts}"{attrs(**kw)}/>'


def _arrow(
    x1: float,
    y1: float,
    x2: float,
    y2: float,
    colour: str,
    width: float = ARROW_WIDTH,
    **kw: object,
) -> str:
    """A line from (x1, y1) with its head at (x2, y2): the head a polygon (no markers, so
    that every drawn point is an attribute a test can check)."""
    dx, dy = x2 - x1, y2 - y1
    length = math.hypot(dx, dy)
    if length == 0.0:
        return ""
    ux, uy = dx / length, dy / length
    head = min(9.0, 0.45 * length)
    bx, by = x2 - ux * head, y2 - uy * head
    half = head * 0.45
    out = [f"<g{attrs(**kw)}>"]
    out.append(_line(x1, y1, bx, by, stroke=colour, stroke_width=width, stroke_linecap="round"))
    out.append(
        _polygon(
            [(x2, y2), (bx - uy * half, by + ux * half), (bx + uy * half, by - ux * half)],
            fill=colour,
        )
    )
    out.append("</g>")
    return "".join(out)


def _out_of_plane(x: float, y: float, towards_viewer: bool, colour: str, **kw: object) -> str:
    """⊙ (toward the viewer) or ⊗ (away) for a force along the line of sight."""
    r = 6.0
    out = [f"<g{attrs(**kw)}>"]
    out.append(el("circle", cx=x, cy=y, r=r, fill="#ffffff", stroke=colour, stroke_width=1.8))
    if towards_viewer:
        out.append(el("circle", cx=x, cy=y, r=1.8, fill=colour))
    else:
        d = r * 0.62
        out.append(_line(x - d, y - d, x + d, y + d, stroke=colour, stroke_width=1.6))
        out.append(_line(x - d, y + d, x + d, y - d, stroke=colour, stroke_width=1.6))
    out.append("</g>")
    return "".join(out)


def _free_line(x: float, y: float, placed: list[tuple[float, float]], lowest: float) -> float:
    """The nearest line at or below ``y`` (above it, when none is left below ``lowest``)
    where a label at ``x`` overlaps none of ``placed``."""

    def taken(yy: float) -> bool:
        return any(abs(x - px) < LABEL_W and abs(yy - py) < LABEL_H for px, py in placed)

    down = y
    while taken(down):
        down += LABEL_H
    if down <= lowest:
        return down
    up = y
    while taken(up):
        up -= LABEL_H
    return up


def _force(
    panel: Panel,
    tail: Vec,
    tip: Vec,
    colour: str,
    label: str | None,
    cls: str,
    data: dict[str, str],
    placed: list[tuple[float, float]],
    applied_at_tip: bool = False,
    beside: float = 1.0,
) -> str:
    """A force arrow in a panel with its value beyond the free end, or, when the force
    runs along the line of sight, its ⊙/⊗ symbol at the point where it is applied (the
    hand for a hand load: the tail; the contact point for a ground reaction: the tip).

    The value goes beyond the free end of a hand load, beside a ground reaction (on the
    page's right if ``beside`` > 0, else on its left).
    ``placed`` holds the anchors of the labels already in the panel: a label that would
    overlap one moves down a line (two hands seen from the side are one above the other).
    """
    x1, y1 = panel.xy(tail)
    x2, y2 = panel.xy(tip)
    full_px = _norm([b - a for a, b in zip(tail, tip, strict=True)]) * SCALE_PX_PER_M
    if math.hypot(x2 - x1, y2 - y1) >= OUT_OF_PLANE_FRACTION * full_px:
        shape = _arrow(x1, y1, x2, y2, colour, ARROW_WIDTH, class_=cls, **data)
        if applied_at_tip:  # beside the arrow: below its free end is the panel's edge
            lx = max(x1, x2) + 7.0 if beside > 0 else min(x1, x2) - 7.0
            ly = (y1 + y2) / 2 + 4.0
        else:  # beyond the free end
            n = math.hypot(x2 - x1, y2 - y1)
            lx, ly = x2 + 10.0 * (x2 - x1) / n, y2 + 10.0 * (y2 - y1) / n + 4.0
    else:
        ax, ay = (x2, y2) if applied_at_tip else (x1, y1)
        towards = panel.view.depth(tip) > panel.view.depth(tail)
        shape = _out_of_plane(ax, ay, towards, colour, class_=cls + " out-of-plane", **data)
        lx, ly = ax + 9.0, ay - 8.0
    if label is None:
        return shape
    lx, ly = panel.clamp(lx, ly)
    ly = _free_line(lx, ly, placed, panel.top + panel.height - 4.0)
    placed.append((lx, ly))
    if applied_at_tip and beside <= 0:
        anchor = "end" if lx > panel.left + 60 else "start"
    else:
        anchor = "start" if lx < panel.left + panel.width - 60 else "end"
    return shape + text(
        lx, ly, label, class_="force-label", fill=colour, font_size=11, text_anchor=anchor
    )


# --- the posture figure -------------------------------------------------------------------------


SEGMENT_ATTRS = {
    side: attrs(
        class_=f"segment segment-{side}", stroke=colour, stroke_width=4.0, stroke_linecap="round"
    )
    for side, colour in SIDE_COLOURS.items()
}
JOINT_ATTRS = {
    side: attrs(
        r=4.2, class_=f"joint joint-{side}", fill="#ffffff", stroke=colour, stroke_width=2.0
    )
    for side, colour in SIDE_COLOURS.items()
}


def _view_svg(panel: Panel, scene: Scene) -> str:
    view = panel.view
    out = [f'<g id="{view.id}" class="view">']
    out.append(
        text(
            panel.left,
            panel.top - 7.0,
            view.title,
            class_="view-title",
            font_size=13,
            font_weight="bold",
            fill=INK,
        )
    )
    out.append(
        el(
            "rect",
            x=panel.left,
            y=panel.top,
            width=panel.width,
            height=panel.height,
            fill="#ffffff",
            stroke=FRAME,
            class_="frame",
        )
    )
    # axis names, inside the frame's top edge (the floor and its arrows are below)
    bottom = panel.top + panel.height - 4.0
    out.append(
        text(
            panel.left + panel.width - 4.0,
            panel.top + 12.0,
            view.h_label,
            class_="axis-label",
            font_size=10,
            fill=MUTED,
            text_anchor="end",
        )
    )
    out.append(
        text(
            panel.left + 4.0,
            panel.top + 12.0,
            view.v_label,
            class_="axis-label",
            font_size=10,
            fill=MUTED,
        )
    )
    # scale bar: the common scale, the same length in every view
    sx, sy = panel.left + 8.0, bottom - 16.0
    bar = SCALE_BAR_M * SCALE_PX_PER_M
    out.append('<g class="scale-bar">')
    out.append(_line(sx, sy, sx + bar, sy, stroke=INK, stroke_width=1.5))
    out.append(_line(sx, sy - 4, sx, sy + 4, stroke=INK, stroke_width=1.5))
    out.append(_line(sx + bar, sy - 4, sx + bar, sy + 4, stroke=INK, stroke_width=1.5))
    out.append(
        text(
            sx + bar / 2,
            sy - 5.0,
            f"{SCALE_BAR_M:g} m",
            font_size=10,
            fill=INK,
            text_anchor="middle",
        )
    )
    out.append("</g>")

    if view is TOP_VIEW:
        out.append(_balance_shapes(panel, scene, marker_r=3.5))
    else:  # the floor
        x1, y = panel.point(panel.h_min, 0.0)
        x2, _ = panel.point(panel.h_max, 0.0)
        out.append(
            _line(
                x1,
                y,
                x2,
                y,
                class_="ground-line",
                stroke=MUTED,
                stroke_width=1.2,
                stroke_dasharray="6 3",
            )
        )

    # segments and joints, far ones first
    joints = scene.joints
    segments = [s for s in SEGMENTS if s[0] in joints and s[1] in joints]
    segments.sort(key=lambda s: view.depth(joints[s[0]]) + view.depth(joints[s[1]]))
    out.append('<g class="segments">')
    # the many segments and joints are written with their constant attributes prebuilt
    # (names and classes are this module's constants: nothing to escape)
    for a, b, side in segments:
        x1, y1 = panel.xy(joints[a])
        x2, y2 = panel.xy(joints[b])
        out.append(
            f'<line x1="{num(x1)}" y1="{num(y1)}" x2="{num(x2)}" y2="{num(y2)}"'
            f'{SEGMENT_ATTRS[side]} data-from="{a}" data-to="{b}"/>'
        )
    out.append("</g>")
    names = sorted((n for n in JOINT_SIDE if n in joints), key=lambda n: view.depth(joints[n]))
    out.append('<g class="joints">')
    for name in names:
        x, y = panel.xy(joints[name])
        out.append(
            f'<circle cx="{num(x)}" cy="{num(y)}"{JOINT_ATTRS[JOINT_SIDE[name]]}'
            f' data-joint="{name}"/>'
        )
    out.append("</g>")

    labelled = view is not TOP_VIEW  # in the top view the arrows are drawn, not labelled
    placed: list[tuple[float, float]] = []
    out.append('<g class="hand-loads">')
    for hand, vec, force_n in scene.hand_loads:
        p = joints[f"{hand}_hand"]
        tip = (p[0] + vec[0], p[1] + vec[1], p[2] + vec[2])
        out.append(
            _force(
                panel,
                p,
                tip,
                LOAD_COLOUR,
                f"{force_n:.1f} N" if labelled else None,
                "hand-load",
                {"data_hand": hand},
                placed,
            )
        )
    out.append("</g>")
    out.append('<g class="ground-reactions">')
    for foot, point, vec, force_n in scene.ground:
        tail = (point[0] - vec[0], point[1] - vec[1], point[2] - vec[2])
        out.append(
            _force(
                panel,
                tail,
                point,
                GROUND_COLOUR,
                newtons(force_n) if labelled else None,
                "ground-reaction",
                {"data_foot": foot},
                placed,
                applied_at_tip=True,
                # behind the heels from the side (the hands are in front); outward from the front
                beside=(1.0 if foot == "left" else -1.0) if view is FRONT_VIEW else -1.0,
            )
        )
    out.append("</g>")
    out.append("</g>")
    return "".join(out)


def _balance_shapes(
    panel: Panel,
    scene: Scene,
    marker_r: float,
    to_xy: Callable[[float, float], tuple[float, float]] | None = None,
) -> str:
    """Support polygon, stability region, CoP and CoG in a top-down panel."""
    xy = to_xy or (lambda x, y: panel.point(x, y))
    out = ['<g class="balance">']
    if scene.support:
        out.append(
            _polygon(
                (xy(*p) for p in scene.support),
                class_="support-polygon",
                fill=SUPPORT_FILL,
                stroke=MUTED,
                stroke_width=1.2,
            )
        )
    if scene.stability:
        out.append(
            _polygon(
                (xy(*p) for p in scene.stability),
                class_="stability-region",
                fill="none",
                stroke=STABILITY_COLOUR,
                stroke_width=1.2,
                stroke_dasharray="4 2",
            )
        )
    if scene.cog is not None:
        x, y = xy(scene.cog[0], scene.cog[1])
        r = marker_r
        out.append(
            '<g class="cog">'
            + el("circle", cx=x, cy=y, r=r, fill="#ffffff", stroke=COG_COLOUR, stroke_width=1.5)
            + _polygon([(x, y - r), (x + r, y), (x, y), (x - r, y)], fill=COG_COLOUR)
            + "</g>"
        )
    if scene.cop is not None:
        x, y = xy(*scene.cop)
        r = marker_r * 1.25
        out.append(
            '<g class="cop">'
            + _line(x - r, y, x + r, y, stroke=COP_COLOUR, stroke_width=2.0)
            + _line(x, y - r, x, y + r, stroke=COP_COLOUR, stroke_width=2.0)
            + "</g>"
        )
    out.append("</g>")
    return "".join(out)


def _detail_svg(left: float, top: float, scene: Scene, balance: Mapping[str, Any]) -> str:
    """The base of support magnified: the same top view, at a larger scale, stated."""
    pts = list(scene.support) + list(scene.stability)
    if scene.cop is not None:
        pts.append(scene.cop)
    if scene.cog is not None:
        pts.append((scene.cog[0], scene.cog[1]))
    out = ['<g id="balance-detail">']
    out.append(
        text(
            left,
            top - 7.0,
            "Base of support",
            class_="view-title",
            font_size=13,
            font_weight="bold",
            fill=INK,
        )
    )
    out.append(
        el(
            "rect",
            x=left,
            y=top,
            width=DETAIL_SIZE,
            height=DETAIL_SIZE,
            fill="#ffffff",
            stroke=FRAME,
            class_="frame",
        )
    )
    if pts:
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        span = max(max(xs) - min(xs), max(ys) - min(ys), 0.05) * 1.2
        cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
        scale = (DETAIL_SIZE - 2 * PANEL_PAD - 22.0) / span
        ox, oy = left + DETAIL_SIZE / 2, top + (DETAIL_SIZE - 22.0) / 2 + 2.0

        def xy(x: float, y: float) -> tuple[float, float]:
            return ox + (x - cx) * scale, oy - (y - cy) * scale

        panel = Panel(TOP_VIEW, 0, 0, 0, 0, left, top)
        out.append(_balance_shapes(panel, scene, marker_r=5.0, to_xy=xy))
        ratio = scale / SCALE_PX_PER_M
        out.append(
            text(
                left + 5.0,
                top + DETAIL_SIZE - 6.0,
                f"×{ratio:.1f} the views' scale; Y forward ↑",
                class_="axis-label",
                font_size=10,
                fill=MUTED,
            )
        )
    status = balance.get("status")
    margin = balance.get("margin_m")
    if status is not None:
        strong, _ = STATUS_COLOURS[level(status)]
        line = f"Balance: {words(status)}"
        if margin is not None:
            line += f", margin {float(margin) * 1000:.0f} mm"
        out.append(
            text(
                left,
                top + DETAIL_SIZE + 16.0,
                line,
                class_="balance-status",
                font_size=12,
                fill=strong,
                font_weight="bold",
            )
        )
    out.append("</g>")
    return "".join(out)


def _gauge_svg(
    gid: str,
    label: str,
    compression_n: float,
    verdict: str | None,
    limits: Mapping[str, Any],
    left: float,
    top: float,
    width: float,
) -> str:
    action = float(limits.get("action_n", K.NIOSH_LIMITS_N[0]))
    maximum = float(limits.get("maximum_n", K.NIOSH_LIMITS_N[1]))
    full = max(maximum * 1.2, compression_n * 1.05, 1.0)
    bar_h = 22.0
    y = top + 18.0

    def x_of(force_n: float) -> float:
        return left + width * max(0.0, force_n) / full

    strong, pale = STATUS_COLOURS[level(verdict)]
    out = [f'<g id="{gid}" class="gauge" data-compression-n="{round(compression_n):d}">']
    out.append(
        text(
            left,
            top + 10.0,
            label,
            class_="gauge-label",
            font_size=12,
            font_weight="bold",
            fill=INK,
        )
    )
    if verdict is not None:
        out.append(
            text(
                left + width,
                top + 10.0,
                words(verdict),
                class_="gauge-verdict",
                font_size=12,
                fill=strong,
                text_anchor="end",
            )
        )
    out.append(
        el(
            "rect",
            x=left,
            y=y,
            width=width,
            height=bar_h,
            fill=pale,
            stroke=FRAME,
            class_="gauge-track",
        )
    )
    out.append(
        el(
            "rect",
            x=left,
            y=y,
            width=x_of(compression_n) - left,
            height=bar_h,
            fill=strong,
            class_="gauge-bar",
        )
    )
    for cls, value, name in (
        ("limit-action", action, "action"),
        ("limit-maximum", maximum, "maximum"),
    ):
        x = x_of(value)
        out.append(
            _line(
                x,
                y - 4.0,
                x,
                y + bar_h + 4.0,
                class_=f"limit {cls}",
                stroke=INK,
                stroke_width=1.5,
                stroke_dasharray="3 2",
            )
        )
        out.append(
            text(
                x,
                y + bar_h + 15.0,
                f"{name} {newtons(value)}",
                class_=f"limit-label {cls}",
                font_size=10,
                fill=MUTED,
                text_anchor="middle",
            )
        )
    # the value at the bar's start, clear of the limit marks, when the bar has room for it
    value_x = x_of(compression_n)
    inside = value_x - left > 70.0
    out.append(
        text(
            left + 6.0 if inside else value_x + 5.0,
            y + 15.5,
            newtons(compression_n),
            class_="gauge-value",
            font_size=12,
            font_weight="bold",
            fill="#ffffff" if inside else INK,
        )
    )
    out.append("</g>")
    return "".join(out)


def _status(analysis: Mapping[str, Any]) -> tuple[str, str, list[str]]:
    """(level, headline, detail lines) of the summary, or of the verdicts without one."""
    low_back = analysis.get("low_back") or {}
    l5 = (low_back.get("l5s1") or {}).get("verdict")
    l4 = (low_back.get("l4l5") or {}).get("verdict")
    balance = (analysis.get("balance") or {}).get("status")
    summary = analysis.get("summary")
    if summary:
        status = summary.get("status", "unknown")
        lines = []
        limiting = summary.get("limiting")
        if limiting:
            if isinstance(limiting, (list, tuple)):
                limiting = ", ".join(words(x) for x in limiting)
            lines.append(f"Limiting: {words(limiting)}")
        joint = summary.get("weakest_joint")
        if joint:
            pct = summary.get("weakest_percent_capable")
            lines.append(
                f"Weakest joint: {words(joint)}"
                + (f" ({float(pct):.0f} % capable)" if pct is not None else "")
            )
        return level(status), f"Overall: {words(status)}", lines
    parts = [f"L5/S1 {words(l5)}" if l5 else "", f"L4/L5 {words(l4)}" if l4 else ""]
    if balance:
        parts.append(f"balance {words(balance)}")
    levels = [level(v) for v in (l5, l4, balance) if v]
    return worst("good", *levels), " · ".join(p for p in parts if p), []


def _subject_line(analysis: Mapping[str, Any]) -> str:
    s = analysis.get("subject") or {}
    bits = [str(s.get("sex", ""))]
    if s.get("percentile") is not None:
        bits.append(f"P{float(s['percentile']):g}")
    if s.get("stature_m") is not None:
        bits.append(f"{float(s['stature_m']):.2f} m")
    if s.get("mass_kg") is not None:
        bits.append(f"{float(s['mass_kg']):.1f} kg")
    return ", ".join(b for b in bits if b)


def posture_svg(task: Mapping[str, Any], analysis: Mapping[str, Any]) -> str:
    """The figure of one analysis, as an SVG document (UTF-8 text, no XML declaration).

    ``task`` is the request (its ``hand_loads`` give the arrows at the hands),
    ``analysis`` the response of ``POST /v1/analyses`` for it. Lengths in the views are
    at ``SCALE_PX_PER_M``; force arrows are to a scale of their own and labelled in N.
    """
    scene = _scene(task, analysis)
    stature_m = float((analysis.get("subject") or {}).get("stature_m") or 1.75)
    panels = _panels(scene, stature_m)
    views_top = MARGIN + HEADER_H + PANEL_TITLE_H
    left = MARGIN
    for panel in panels:
        panel.left, panel.top = left, views_top
        left += panel.width + GAP
    row_h = max(p.height for p in panels)
    for panel in panels:  # same height for a tidy row; the extra is sky (or more floor)
        extra = (row_h - panel.height) / SCALE_PX_PER_M
        panel.v_max += extra
    width = max(left - GAP + MARGIN, 900.0)

    low_back = analysis.get("low_back") or {}
    l5s1 = low_back.get("l5s1") or {}
    l4l5 = low_back.get("l4l5") or {}
    limits = analysis.get("limits") or {}
    warnings = list(analysis.get("warnings") or [])
    shown_warnings = warnings[:MAX_WARNINGS]
    bottom_top = views_top + row_h + GAP + PANEL_TITLE_H
    footer_top = bottom_top + BOTTOM_H
    height = footer_top + FOOTER_LINE_H * (len(shown_warnings) + (len(warnings) > MAX_WARNINGS))
    height += MARGIN + 14.0

    status_level, headline, detail = _status(analysis)
    strong, pale = STATUS_COLOURS[status_level]
    l5_n = l5s1.get("compression_n")
    l4_n = (l4l5.get("min_intensity") or {}).get("compression_n")
    subject = _subject_line(analysis)
    desc = [f"Subject {subject}." if subject else ""]
    if l5_n is not None:
        desc.append(
            f"L5/S1 compression {newtons(float(l5_n))}"
            + (f" ({words(l5s1['verdict'])})." if l5s1.get("verdict") else ".")
        )
    if l4_n is not None:
        desc.append(
            f"L4/L5 compression {newtons(float(l4_n))}"
            + (f" ({words(l4l5['verdict'])})." if l4l5.get("verdict") else ".")
        )
    if (analysis.get("balance") or {}).get("status"):
        desc.append(f"Balance {words(analysis['balance']['status'])}.")
    desc.append(headline + ".")

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {num(width)} {num(height)}"'
        f' width="{num(width)}" height="{num(height)}" role="img"'
        f' aria-labelledby="figure-title figure-desc" font-family="{esc(FONT)}"'
        f' class="ssp-figure ssp-posture">',
        f'<title id="figure-title">Posture analysis: {esc(subject)}</title>',
        f'<desc id="figure-desc">{esc(" ".join(d for d in desc if d))} Three orthographic'
        " views of the link model at one scale, hand loads and ground reactions as arrows,"
        " the base of support from above, and the low-back compressions against their"
        " limits.</desc>",
        el("rect", x=0, y=0, width=width, height=height, fill="#fafbfc", class_="background"),
    ]
    # header: subject and the status band
    out.append('<g id="header">')
    out.append(
        text(
            MARGIN,
            MARGIN + 14.0,
            f"Posture analysis — {subject}",
            class_="figure-title",
            font_size=16,
            font_weight="bold",
            fill=INK,
        )
    )
    band_y = MARGIN + 24.0
    out.append(f'<g id="status" class="status status-{status_level}">')
    out.append(
        el(
            "rect",
            x=MARGIN,
            y=band_y,
            width=width - 2 * MARGIN,
            height=28.0,
            rx=4.0,
            fill=pale,
            stroke=strong,
        )
    )
    out.append(
        text(
            MARGIN + 10.0,
            band_y + 19.0,
            headline,
            class_="status-text",
            font_size=14,
            font_weight="bold",
            fill=strong,
        )
    )
    if detail:
        out.append(
            text(
                width - MARGIN - 10.0,
                band_y + 19.0,
                " · ".join(detail),
                class_="status-detail",
                font_size=12,
                fill=INK,
                text_anchor="end",
            )
        )
    out.append("</g></g>")

    for panel in panels:
        out.append(_view_svg(panel, scene))

    # bottom row: gauges, the base-of-support detail, the legend
    gauge_w = min(420.0, width - 2 * MARGIN - DETAIL_SIZE - 220.0 - 2 * GAP)
    out.append('<g id="gauges">')
    out.append(
        text(
            MARGIN,
            bottom_top - 7.0,
            "Low-back compression",
            class_="view-title",
            font_size=13,
            font_weight="bold",
            fill=INK,
        )
    )
    if l5_n is not None:
        out.append(
            _gauge_svg(
                "gauge-l5s1",
                "L5/S1 (Chaffin)",
                float(l5_n),
                l5s1.get("verdict"),
                limits,
                MARGIN,
                bottom_top + 4.0,
                gauge_w,
            )
        )
    if l4_n is not None:
        out.append(
            _gauge_svg(
                "gauge-l4l5",
                "L4/L5 (Schultz–Andersson, min. intensity)",
                float(l4_n),
                l4l5.get("verdict"),
                limits,
                MARGIN,
                bottom_top + 84.0,
                gauge_w,
            )
        )
    out.append("</g>")
    detail_left = MARGIN + gauge_w + 2 * GAP
    out.append(_detail_svg(detail_left, bottom_top, scene, analysis.get("balance") or {}))
    out.append(_legend_svg(detail_left + DETAIL_SIZE + 2 * GAP, bottom_top))

    if shown_warnings:
        out.append('<g id="warnings">')
        y = footer_top + 4.0
        for w in shown_warnings:
            out.append(
                text(
                    MARGIN,
                    y,
                    f"⚠ {w.get('message', '')} ({w.get('field', '')})",
                    class_="warning",
                    font_size=11,
                    fill="#8a4b00",
                )
            )
            y += FOOTER_LINE_H
        if len(warnings) > MAX_WARNINGS:
            out.append(
                text(
                    MARGIN,
                    y,
                    f"… and {len(warnings) - MAX_WARNINGS} more warnings",
                    class_="warning",
                    font_size=11,
                    fill="#8a4b00",
                )
            )
        out.append("</g>")
    out.append(
        text(
            width - MARGIN,
            height - MARGIN + 4.0,
            "Lengths to one scale in all views; force arrows to a scale of their own "
            "per kind, values in N.",
            class_="note",
            font_size=10,
            fill=MUTED,
            text_anchor="end",
        )
    )
    out.append("</svg>")
    return "".join(out)


def _legend_svg(left: float, top: float) -> str:
    out = ['<g id="legend">']
    out.append(
        text(
            left,
            top - 7.0,
            "Legend",
            class_="view-title",
            font_size=13,
            font_weight="bold",
            fill=INK,
        )
    )
    rows: list[tuple[str, str]] = [
        ("right", "subject's right side"),
        ("left", "subject's left side"),
        ("centre", "spine, pelvis, shoulders"),
        ("load", "force on a hand"),
        ("ground", "ground reaction on a foot"),
        ("support", "support polygon"),
        ("stability", "stability region"),
        ("cop", "centre of pressure"),
        ("cog", "centre of gravity"),
    ]
    y = top + 12.0
    for key, label in rows:
        x = left + 4.0
        if key in SIDE_COLOURS:
            out.append(
                _line(
                    x,
                    y - 4,
                    x + 22,
                    y - 4,
                    stroke=SIDE_COLOURS[key],
                    stroke_width=4.0,
                    stroke_linecap="round",
                )
            )
        elif key == "load":
            out.append(_arrow(x, y - 4, x + 22, y - 4, LOAD_COLOUR))
        elif key == "ground":
            out.append(_arrow(x, y - 4, x + 22, y - 4, GROUND_COLOUR))
        elif key == "support":
            out.append(
                el("rect", x=x, y=y - 10, width=22, height=11, fill=SUPPORT_FILL, stroke=MUTED)
            )
        elif key == "stability":
            out.append(
                el(
                    "rect",
                    x=x,
                    y=y - 10,
                    width=22,
                    height=11,
                    fill="none",
                    stroke=STABILITY_COLOUR,
                    stroke_dasharray="4 2",
                )
            )
        elif key == "cop":
            out.append(_line(x + 5, y - 4, x + 17, y - 4, stroke=COP_COLOUR, stroke_width=2.0))
            out.append(_line(x + 11, y - 10, x + 11, y + 2, stroke=COP_COLOUR, stroke_width=2.0))
        else:
            out.append(
                el(
                    "circle",
                    cx=x + 11,
                    cy=y - 4,
                    r=5,
                    fill="#ffffff",
                    stroke=COG_COLOUR,
                    stroke_width=1.5,
                )
            )
        out.append(text(left + 34.0, y, label, font_size=11, fill=INK))
        y += 17.0
    out.append(
        text(
            left + 4.0,
            y + 2.0,
            "⊙ / ⊗ force toward / away from the viewer",
            font_size=10,
            fill=MUTED,
        )
    )
    out.append("</g>")
    return "".join(out)


# --- the motion figure ------------------------------------------------------------------------

CHART_W = 760.0
CHART_H = 230.0
CHART_LEFT_PAD = 64.0  # room for the tick labels
CHART_BOTTOM_PAD = 34.0
CHART_LEGEND_W = 200.0  # the legend column right of the plot
SERIES_STYLE = {  # series -> (label, colour)
    "l5s1_compression_n": ("L5/S1", RIGHT_COLOUR),
    "l4l5_compression_n": ("L4/L5", "#7b3fa0"),
    "ground_vertical_n": ("ground, vertical", GROUND_COLOUR),
}


def nice_ticks(lo: float, hi: float, count: int = 5) -> list[float]:
    """Round tick values (1, 2 or 5 × 10ⁿ apart) covering [lo, hi]."""
    if hi <= lo:
        hi = lo + 1.0
    raw = (hi - lo) / max(count, 1)
    power = 10.0 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1.0, 2.0, 5.0, 10.0) if m * power >= raw)
    first = math.floor(lo / step) * step
    ticks = []
    t = first
    while t <= hi + step * 1e-9:
        ticks.append(round(t, 10))
        t += step
    if ticks[-1] < hi:
        ticks.append(round(t, 10))
    return ticks


def _chart_svg(
    cid: str,
    title: str,
    time_s: Sequence[float],
    series: list[tuple[str, str, str, Sequence[float]]],  # key, label, dash, values
    limits: list[tuple[str, float]],
    peaks: list[tuple[str, str, float, float]],  # key, label, time_s, value
    left: float,
    top: float,
) -> str:
    values = [float(v) for _, _, _, vs in series for v in vs] + [v for _, v in limits]
    v_ticks = nice_ticks(min(0.0, *values) if values else 0.0, max(values, default=1.0) * 1.05)
    t_end = float(time_s[-1]) if len(time_s) else 1.0
    t_ticks = nice_ticks(0.0, t_end if t_end > 0 else 1.0, 8)
    x0, x1 = left + CHART_LEFT_PAD, left + CHART_W - CHART_LEGEND_W
    y0, y1 = top + CHART_H - CHART_BOTTOM_PAD, top + 12.0

    def x_of(t: float) -> float:
        return x0 + (x1 - x0) * (t - t_ticks[0]) / (t_ticks[-1] - t_ticks[0])

    def y_of(v: float) -> float:
        return y0 - (y0 - y1) * (v - v_ticks[0]) / (v_ticks[-1] - v_ticks[0])

    out = [f'<g id="{cid}" class="chart">']
    out.append(
        text(
            left, top - 6.0, title, class_="chart-title", font_size=13, font_weight="bold", fill=INK
        )
    )
    out.append(
        el(
            "rect",
            x=x0,
            y=y1,
            width=x1 - x0,
            height=y0 - y1,
            fill="#ffffff",
            stroke=FRAME,
            class_="frame",
        )
    )
    for v in v_ticks:
        y = y_of(v)
        out.append(_line(x0, y, x1, y, stroke="#eceff2", stroke_width=1.0))
        out.append(
            text(
                x0 - 6.0,
                y + 4.0,
                f"{v:g}",
                font_size=10,
                fill=MUTED,
                text_anchor="end",
                class_="tick-label",
            )
        )
    for t in t_ticks:
        x = x_of(t)
        out.append(_line(x, y0, x, y0 + 4.0, stroke=MUTED, stroke_width=1.0))
        out.append(
            text(
                x,
                y0 + 15.0,
                f"{t:g}",
                font_size=10,
                fill=MUTED,
                text_anchor="middle",
                class_="tick-label",
            )
        )
    out.append(
        text(
            x1,
            y0 + 29.0,
            "time (s)",
            class_="axis-label",
            font_size=10,
            fill=MUTED,
            text_anchor="end",
        )
    )
    out.append(
        text(left + 2.0, y1 - 2.0 + 12.0, "N", class_="axis-label", font_size=10, fill=MUTED)
    )
    for cls, value in limits:
        y = y_of(value)
        name = "action limit" if cls == "limit-action" else "maximum permissible limit"
        out.append(
            _line(
                x0,
                y,
                x1,
                y,
                class_=f"limit {cls}",
                stroke=LOAD_COLOUR,
                stroke_width=1.2,
                stroke_dasharray="6 3",
            )
        )
        out.append(
            text(
                x1 - 4.0,
                y - 4.0,
                f"{name} {newtons(value)}",
                class_="limit-label",
                font_size=10,
                fill=LOAD_COLOUR,
                text_anchor="end",
            )
        )
    for key, label, dash, vs in series:
        colour = SERIES_STYLE[key][1]
        pts = " ".join(
            f"{num(x_of(float(t)))},{num(y_of(float(v)))}" for t, v in zip(time_s, vs, strict=True)
        )
        out.append(
            f'<polyline points="{pts}"'
            + attrs(
                class_=f"series {key} {label}",
                fill="none",
                stroke=colour,
                stroke_width=2.0,
                stroke_dasharray=dash or None,
                stroke_linejoin="round",
                data_series=f"{label}.{key}",
            )
            + "/>"
        )
    peak_of = {}
    for key, label, t, v in peaks:  # a dot on the curve; the value in the legend
        x, y = x_of(t), y_of(v)
        colour = SERIES_STYLE[key][1]
        out.append(el("circle", cx=x, cy=y, r=3.5, fill=colour, class_=f"peak {label}"))
        peak_of[(key, label)] = (t, v)
    # legend: a column right of the plot, each series with its peak under its name
    lx = x1 + 14.0
    ly = y1 + 10.0
    for key, label, dash, _ in series:
        colour = SERIES_STYLE[key][1]
        out.append(
            _line(
                lx,
                ly - 4,
                lx + 22,
                ly - 4,
                stroke=colour,
                stroke_width=2.0,
                stroke_dasharray=dash or None,
            )
        )
        out.append(text(lx + 28.0, ly, f"{SERIES_STYLE[key][0]}, {label}", font_size=11, fill=INK))
        if (key, label) in peak_of:
            t, v = peak_of[(key, label)]
            out.append(
                text(
                    lx + 28.0,
                    ly + 13.0,
                    f"peak {newtons(v)} at {t:.2f} s",
                    class_="peak-label",
                    data_series=f"{label}.{key}",
                    font_size=10,
                    fill=colour,
                )
            )
        ly += 34.0
    out.append("</g>")
    return "".join(out)


def motion_svg(motion_result: Mapping[str, Any], limits: Mapping[str, Any] | None = None) -> str:
    """The figure of a motion (the response of ``POST /v1/motions``), as an SVG document.

    Two charts over ``time_s``: L5/S1 and L4/L5 compression (static solid, dynamic
    dashed) against the action and maximum limits, and the vertical ground reaction.
    ``limits`` (``{action_n, maximum_n}``) defaults to the result's own ``limits`` if it
    has them, else NIOSH's.
    """
    limits = (
        limits
        or motion_result.get("limits")
        or {
            "action_n": K.NIOSH_LIMITS_N[0],
            "maximum_n": K.NIOSH_LIMITS_N[1],
        }
    )
    time_s = [float(t) for t in motion_result.get("time_s") or []]
    kinds = [
        (k, "" if k == "static" else "7 4") for k in ("static", "dynamic") if motion_result.get(k)
    ]

    def series_of(keys: tuple[str, ...]) -> list[tuple[str, str, str, Sequence[float]]]:
        return [
            (key, kind, dash, [float(v) for v in motion_result[kind]["series"][key]])
            for key in keys
            for kind, dash in kinds
            if key in (motion_result[kind].get("series") or {})
        ]

    def peaks_of(keys: tuple[str, ...]) -> list[tuple[str, str, float, float]]:
        found = []
        for key in keys:
            for kind, _ in kinds:
                peak = (motion_result[kind].get("peaks") or {}).get(key)
                if peak:
                    found.append((key, kind, float(peak["time_s"]), float(peak["value"])))
        return found

    compression = ("l5s1_compression_n", "l4l5_compression_n")
    ground = ("ground_vertical_n",)
    width = MARGIN * 2 + CHART_W
    verdict_lines = []
    for kind, _ in kinds:
        verdict = motion_result[kind].get("verdict") or {}
        bits = [
            f"{name} {words(verdict[key])}"
            for key, name in (("l5s1", "L5/S1"), ("l4l5", "L4/L5"))
            if verdict.get(key)
        ]
        if motion_result[kind].get("worst_balance"):
            bits.append(f"worst balance {words(motion_result[kind]['worst_balance'])}")
        if bits:
            verdict_lines.append((kind, f"{kind.capitalize()}: " + ", ".join(bits)))
    head_h = 30.0 + 16.0 * len(verdict_lines)
    top1 = MARGIN + head_h + PANEL_TITLE_H
    top2 = top1 + CHART_H + PANEL_TITLE_H + GAP
    height = top2 + CHART_H + MARGIN
    n = len(time_s)
    rate = motion_result.get("rate_hz")
    subtitle = f"{n} frames" + (f" at {float(rate):g} Hz" if rate else "")
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {num(width)} {num(height)}"'
        f' width="{num(width)}" height="{num(height)}" role="img"'
        f' aria-labelledby="motion-title motion-desc" font-family="{esc(FONT)}"'
        f' class="ssp-figure ssp-motion">',
        f'<title id="motion-title">Motion analysis: {esc(subtitle)}</title>',
        f'<desc id="motion-desc">Low-back compression at L5/S1 and L4/L5 and the vertical'
        f" ground reaction over time, static (solid) and dynamic (dashed), with the action"
        f" limit {esc(newtons(float(limits['action_n'])))} and the maximum permissible limit"
        f" {esc(newtons(float(limits['maximum_n'])))}. "
        + esc(" ".join(line + "." for _, line in verdict_lines))
        + "</desc>",
        el("rect", x=0, y=0, width=width, height=height, fill="#fafbfc", class_="background"),
        text(
            MARGIN,
            MARGIN + 14.0,
            f"Motion analysis — {subtitle}",
            class_="figure-title",
            font_size=16,
            font_weight="bold",
            fill=INK,
        ),
    ]
    y = MARGIN + 32.0
    out.append('<g id="verdicts">')
    for kind, line in verdict_lines:
        verdict = motion_result[kind].get("verdict") or {}
        lv = worst("good", *(level(v) for v in verdict.values()))
        out.append(
            text(
                MARGIN,
                y,
                line,
                class_=f"verdict verdict-{kind}",
                font_size=12,
                fill=STATUS_COLOURS[lv][0],
            )
        )
        y += 16.0
    out.append("</g>")
    out.append(
        _chart_svg(
            "chart-compression",
            "Low-back compression (N)",
            time_s,
            series_of(compression),
            [
                ("limit-action", float(limits["action_n"])),
                ("limit-maximum", float(limits["maximum_n"])),
            ],
            peaks_of(compression),
            MARGIN,
            top1,
        )
    )
    out.append(
        _chart_svg(
            "chart-ground",
            "Vertical ground reaction (N)",
            time_s,
            series_of(ground),
            [],
            peaks_of(ground),
            MARGIN,
            top2,
        )
    )
    out.append("</svg>")
    return "".join(out)
