"""docs/model.md §9: balance — support polygon, functional stability region, status.

Plane geometry on a handful of points per task, done in plain Python floats (faster
than numpy at this size). Polygons are counter-clockwise lists of (x, y) in metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from .data import constants as K

Point = tuple[float, float]

STATUSES = ("acceptable", "critical", "unacceptable")  # balance status codes, in order


def convex_hull(points: Sequence[Point], eps: float = 1e-12) -> list[Point]:
    """Counter-clockwise convex hull (Andrew's monotone chain), collinear points dropped."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return list(pts)

    def chain(seq: Sequence[Point]) -> list[Point]:
        out: list[Point] = []
        for p in seq:
            # pop while the last two and p do not turn left (the cross product, inlined)
            while len(out) >= 2:
                (ox, oy), (ax, ay) = out[-2], out[-1]
                if (ax - ox) * (p[1] - oy) - (ay - oy) * (p[0] - ox) > eps:
                    break
                out.pop()
            out.append(p)
        return out

    return chain(pts)[:-1] + chain(pts[::-1])[:-1]


def area_centroid(poly: Sequence[Point]) -> Point:
    """Centroid of the area of a simple polygon."""
    a = cx = cy = 0.0
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        w = p[0] * q[1] - q[0] * p[1]
        a += w
        cx += (p[0] + q[0]) * w
        cy += (p[1] + q[1]) * w
    a *= 0.5
    return (cx / (6.0 * a), cy / (6.0 * a))


def shrink(poly: Sequence[Point], factor: float) -> list[Point]:
    """Each vertex v becomes c + factor (v - c), c the area centroid."""
    c = area_centroid(poly)
    return [(c[0] + factor * (v[0] - c[0]), c[1] + factor * (v[1] - c[1])) for v in poly]


def signed_distance(poly: Sequence[Point], p: Point) -> float:
    """Distance from ``p`` to the boundary of the convex CCW polygon, positive inside."""
    best = math.inf
    inside = True
    x, y = p[0], p[1]
    ax, ay = poly[-1]
    for bx, by in poly:  # each edge (a, b), the closing one first
        ex, ey = bx - ax, by - ay
        px, py = x - ax, y - ay
        t = (px * ex + py * ey) / (ex * ex + ey * ey)
        t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        d = math.hypot(px - t * ex, py - t * ey)
        if d < best:
            best = d
        if ex * py - ey * px < 0.0:
            inside = False
        ax, ay = bx, by
    return best if inside else -best


def contains(poly: Sequence[Point], p: Point, tol: float) -> bool:
    """Whether ``p`` lies in the convex CCW polygon, boundary (within ``tol`` m) included."""
    return signed_distance(poly, p) >= -tol


class Balance(NamedTuple):
    status: str
    support_polygon_m: list[Point]
    stability_region_m: list[Point]
    margin_m: float


def assess(
    ankles: dict[str, Point],
    feet_down: Sequence[str],
    heel_m: float,
    toe_m: float,
    half_width_m: float,
    cop: Point,
    stature_m: float,
) -> Balance:
    """Balance of one task: the feet in ``feet_down`` stand on the floor; ``ankles`` are the
    ankles' floor projections; ``heel_m`` / ``toe_m`` the foot's extent behind / in front."""
    corners: list[Point] = []
    for side in feet_down:
        x, y = ankles[side]
        corners += [
            (x - half_width_m, y - heel_m),
            (x + half_width_m, y - heel_m),
            (x + half_width_m, y + toe_m),
            (x - half_width_m, y + toe_m),
        ]
    polygon = convex_hull(corners, eps=1e-12 * stature_m * stature_m)
    region = shrink(polygon, K.STABILITY_REGION_FACTOR)
    if not all(math.isfinite(c) for c in cop):
        return Balance("unacceptable", polygon, region, math.nan)
    margin = signed_distance(polygon, cop)
    tol = 1e-12 * stature_m  # the boundary is included, up to rounding
    if contains(region, cop, tol):
        status = "acceptable"
    elif margin >= -tol:
        status = "critical"
    else:
        status = "unacceptable"
    return Balance(status, polygon, region, margin)
