"""docs/model.md §9's plane geometry (ssp_core.balance) against brute-force definitions."""

from __future__ import annotations

import itertools
import math

from hypothesis import assume, given
from hypothesis import strategies as st

from ssp_core import balance as B

coord = st.floats(-1.0, 1.0, allow_nan=False).map(lambda v: round(v, 3))
points = st.lists(st.tuples(coord, coord), min_size=3, max_size=12)


def _segment_distance(p: B.Point, a: B.Point, b: B.Point) -> float:
    ex, ey = b[0] - a[0], b[1] - a[1]
    t = ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)
    t = min(1.0, max(0.0, t))
    return math.hypot(p[0] - a[0] - t * ex, p[1] - a[1] - t * ey)


def _turn(o: B.Point, a: B.Point, b: B.Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


@given(points)
def test_hull_is_convex_ccw_and_contains_every_point(pts: list[B.Point]) -> None:
    hull = B.convex_hull(pts)
    if len(hull) < 3:  # all points on a line
        assert all(abs(_turn(pts[0], p, q)) <= 1e-9 for p, q in itertools.combinations(pts, 2))
        return
    assert set(hull) <= set(pts)
    k = len(hull)
    for i in range(k):  # every corner turns left: convex, counter-clockwise, no collinear
        assert _turn(hull[i], hull[(i + 1) % k], hull[(i + 2) % k]) > 0
    for p in pts:
        assert B.signed_distance(hull, p) >= -1e-12


@given(points, st.tuples(coord, coord))
def test_signed_distance_is_the_distance_to_the_nearest_edge(
    pts: list[B.Point], p: B.Point
) -> None:
    hull = B.convex_hull(pts)
    assume(len(hull) >= 3)  # a point or a segment has no inside
    k = len(hull)
    nearest = min(_segment_distance(p, hull[i], hull[(i + 1) % k]) for i in range(k))
    inside = all(_turn(hull[i], hull[(i + 1) % k], p) >= 0 for i in range(k))
    d = B.signed_distance(hull, p)
    assert abs(abs(d) - nearest) <= 1e-12
    assert (d >= 0) == inside or nearest <= 1e-12


def test_two_feet_side_by_side_give_their_bounding_rectangle() -> None:
    both = B.assess({"right": (0.1, 0.0), "left": (-0.1, 0.0)}, ("right", "left"),
                    0.05, 0.2, 0.04, (0.0, 0.03), 1.75)  # fmt: skip
    assert sorted(both.support_polygon_m) == sorted(
        [(-0.14, -0.05), (0.14, -0.05), (0.14, 0.2), (-0.14, 0.2)]
    )
    assert both.status == "acceptable"
    assert math.isclose(both.margin_m, 0.08)  # the heel line is nearest
