"""Gaps in a motion's landmarks: short ones filled, the others named (docs/model.md §14).

Marker data has gaps: a marker hidden for a few frames. In a motion's JSON a missing
joint centre is ``null`` (or a point with a ``null`` coordinate); the CSV and C3D
readers (``ssp_core.interop.frames``) write their empty cells and missing markers that
way. Before the motion is validated, :func:`fill` looks at each landmark's series:

- a gap of at most ``max_gap_s`` (missing frames / rate_hz; 0.1 s by default) between
  frames that have the landmark is filled, coordinate by coordinate: each coordinate
  missing there by a cubic spline (``scipy.interpolate.CubicSpline``, not-a-knot)
  through every frame that has that coordinate, as motion-capture tools fill short gaps;
  a coordinate that is there is kept as it is. Each fill is reported (:class:`GapFilled`:
  the frames where any coordinate of the landmark was missing);
- a longer gap, or a gap at the start or the end (nothing to interpolate from on one
  side), is not guessed: it is a :class:`Gap` problem naming the landmark and frames.

:func:`fill` never changes a value that is there, and leaves anything it does not
understand (a frame that is not an object, a point that is not three numbers) to the
validation, which names it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.interpolate

from .data import constants as K
from .landmarks import LANDMARKS

__all__ = ["Filled", "Gap", "GapFilled", "fill", "gap_message"]


@dataclass(frozen=True, slots=True)
class GapFilled:
    """Frames ``first_frame``-``last_frame`` (0-based, inclusive) of ``landmark``, filled."""

    landmark: str
    first_frame: int
    last_frame: int
    duration_s: float  # missing frames / rate_hz

    def as_dict(self) -> dict[str, Any]:
        return {
            "landmark": self.landmark,
            "first_frame": self.first_frame,
            "last_frame": self.last_frame,
            "frames": self.last_frame - self.first_frame + 1,
            "duration_s": self.duration_s,
        }


@dataclass(frozen=True, slots=True)
class Gap:
    """A gap that is not filled: too long, or at an end of the motion."""

    landmark: str
    first_frame: int
    last_frame: int
    duration_s: float
    at_end: bool

    def words(self, max_gap_s: float) -> str:
        n = self.last_frame - self.first_frame + 1
        frames = (
            f"frame {self.first_frame}"
            if n == 1
            else f"frames {self.first_frame}-{self.last_frame}"
        )
        why = (
            "at the start of the motion"
            if self.at_end and self.first_frame == 0
            else "at the end of the motion"
            if self.at_end
            else f"{self.duration_s:.3g} s, over max_gap_s {max_gap_s:g} s"
        )
        return f"{self.landmark} is missing in {frames} ({why})"


@dataclass(frozen=True, slots=True)
class Filled:
    """The motion with its short gaps filled, what was filled, and the gaps left."""

    data: Any
    filled: tuple[GapFilled, ...]
    gaps: tuple[Gap, ...]


def _number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _point(v: Any) -> np.ndarray | bool:
    """A point as an array (NaN for each coordinate that is missing: all three for a
    ``null`` point), False where it is something else."""
    if v is None:
        return np.full(3, np.nan)
    if isinstance(v, list | tuple) and len(v) == 3 and all(c is None or _number(c) for c in v):
        return np.array([np.nan if c is None else c for c in v], dtype=float)
    return False


def _runs(missing: np.ndarray) -> list[tuple[int, int]]:
    """The runs of True in a boolean series, as (first, last) inclusive."""
    d = np.diff(np.concatenate(([0], missing.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def fill(data: Any, max_gap_s: float = K.MOTION_MAX_GAP_DEFAULT_S) -> Filled:
    """A motion's JSON (``POST /v1/motions``) with the short gaps of its landmarks filled.

    Works on landmark frames only (every frame an object with a ``landmarks`` object) and
    a usable ``rate_hz``; otherwise the data is returned as it is, for the validation to
    judge. The input is not modified.
    """
    unchanged = Filled(data, (), ())
    if not isinstance(data, Mapping):
        return unchanged
    frames, given_rate = data.get("frames"), data.get("rate_hz")
    if not isinstance(frames, list) or not frames or not _number(given_rate):
        return unchanged
    rate = float(given_rate)  # type: ignore[arg-type]
    if rate <= 0:
        return unchanged
    if not all(isinstance(f, Mapping) and isinstance(f.get("landmarks"), Mapping) for f in frames):
        return unchanged
    n = len(frames)
    new_points: dict[int, dict[str, list[float]]] = {}
    filled: list[GapFilled] = []
    gaps: list[Gap] = []
    for name in LANDMARKS:
        points = [_point(f["landmarks"].get(name, False)) for f in frames]
        if any(p is False for p in points):
            continue  # something only the validation can name
        xyz = np.stack(points)  # type: ignore[arg-type]  # (n, 3), NaN where missing
        lost = np.isnan(xyz)
        missing = lost.any(axis=1)
        if not missing.any():
            continue
        splines: dict[int, Any] = {}  # per coordinate, through the frames that have it
        for first, last in _runs(missing):
            duration_s = (last - first + 1) / rate
            at_end = first == 0 or last == n - 1
            if at_end or duration_s > max_gap_s * (1 + 1e-12):
                gaps.append(Gap(name, first, last, duration_s, at_end))
                continue
            run = xyz[first : last + 1].copy()
            for c in np.flatnonzero(lost[first : last + 1].any(axis=0)).tolist():
                if c not in splines:
                    have = np.flatnonzero(~lost[:, c])
                    splines[c] = scipy.interpolate.CubicSpline(have, xyz[have, c])
                rows = np.flatnonzero(lost[first : last + 1, c])
                run[rows, c] = splines[c](first + rows)  # only what is missing
            for k, v in zip(range(first, last + 1), run.tolist(), strict=True):
                new_points.setdefault(k, {})[name] = v
            filled.append(GapFilled(name, first, last, duration_s))
    if not new_points:
        return Filled(data, (), tuple(gaps))
    out = dict(data)
    out_frames = list(frames)
    for k, points_k in new_points.items():
        frame = dict(out_frames[k])
        frame["landmarks"] = {**frame["landmarks"], **points_k}
        out_frames[k] = frame
    out["frames"] = out_frames
    filled.sort(key=lambda g: (g.first_frame, LANDMARKS.index(g.landmark)))
    return Filled(out, tuple(filled), tuple(gaps))


def gap_message(gaps: tuple[Gap, ...], max_gap_s: float, most: int = 4) -> str:
    """The gaps that are not filled, in one short sentence (the first ``most`` named)."""
    ordered = sorted(gaps, key=lambda g: (g.first_frame, LANDMARKS.index(g.landmark)))
    words = [g.words(max_gap_s) for g in ordered[:most]]
    more = len(ordered) - most
    if more > 0:
        words.append(f"{more} more gap{'s' if more > 1 else ''}")
    return "; ".join(words)
