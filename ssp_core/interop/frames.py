"""Motion files -> a motion request (``POST /v1/motions``'s JSON): frames from JSON, CSV
or C3D.

- JSON: the request itself.
- CSV: one row per frame; either a column per landmark coordinate (``right_hand_x``,
  ``right_hand_y``, ``right_hand_z``, … for the 12 joint centres of docs/model.md §13) or a
  column per posture angle (``trunk_flexion_deg``, ``right_upper_arm_vertical_deg``, …:
  the posture's JSON path joined by ``_``); optional ``hand_loads.right.magnitude_n``-style
  dotted columns and ``held_mass_kg``.
- C3D (read with ezc3d): the points named in a marker map ``{joint centre: label or
  [labels]}`` (a list is the mean of its markers: a virtual joint centre between two
  markers), the file's point rate and units (mm or m).

A landmark the capture lost in a frame (an empty CSV cell, a C3D marker without data)
is ``null`` in the request: short gaps are filled and reported, others named, by
``ssp_core.gaps`` when the motion is validated.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import landmarks as lm
from ..errors import FormatError
from ..extras import require
from . import textfile
from .tables import unflatten

#: CSV columns of the landmark form, in LANDMARKS order, x y z each
LANDMARK_COLUMNS: tuple[str, ...] = tuple(f"{n}_{ax}" for n in lm.LANDMARKS for ax in "xyz")
#: CSV columns of the angle form, in landmarks.ANGLES order
ANGLE_COLUMNS: tuple[str, ...] = tuple(p.strip("/").replace("/", "_") for p in lm.ANGLES)


def request(
    frames: Sequence[Mapping[str, Any]],
    rate_hz: float,
    subject: Mapping[str, Any],
    landmark_frame: Mapping[str, str] | None = None,
    options: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """A motion request from its parts."""
    out: dict[str, Any] = {"subject": dict(subject), "rate_hz": rate_hz, "frames": list(frames)}
    if landmark_frame is not None:
        out["landmark_frame"] = dict(landmark_frame)
    if options:
        out["options"] = dict(options)
    return out


def csv_frames(text: str) -> tuple[list[dict[str, Any]], str]:
    """The frames of a motion CSV and its form ("landmarks" or "posture")."""
    rows = list(csv.DictReader(text.splitlines()))
    if not rows:
        raise FormatError("the CSV has no frames")
    names = set(rows[0])
    if set(LANDMARK_COLUMNS) <= names:
        form, cols = "landmarks", LANDMARK_COLUMNS
    elif set(ANGLE_COLUMNS) <= names:
        form, cols = "posture", ANGLE_COLUMNS
    else:
        missing = sorted(set(LANDMARK_COLUMNS) - names)[:3]
        raise FormatError(
            "the CSV needs a column per landmark coordinate (right_hand_x, …) or per "
            f"posture angle (trunk_flexion_deg, …); missing e.g. {', '.join(missing)}"
        )
    frames = []
    for k, r in enumerate(rows, start=2):
        values: list[float | None] = []
        for c in cols:
            cell = (r[c] or "").strip()
            if cell == "" and form == "landmarks":
                values.append(None)  # a marker the capture lost: a gap (ssp_core.gaps)
                continue
            try:
                values.append(float(cell))
            except ValueError:
                raise FormatError(
                    f"line {k}, column {c}: {cell[:20]!r} is not a number"
                    + (" (an empty cell is a gap)" if form == "landmarks" else "")
                ) from None
        if form == "landmarks":
            frame: dict[str, Any] = {
                "landmarks": {
                    n: None if None in values[3 * i : 3 * i + 3] else values[3 * i : 3 * i + 3]
                    for i, n in enumerate(lm.LANDMARKS)
                }
            }
        else:
            frame = {"posture": lm.posture_dict(np.array(values))}
        rest = {c: v for c, v in r.items() if c not in cols and c is not None}
        frame.update(unflatten(rest))
        frames.append(frame)
    return frames, form


def c3d_frames(
    path: str | Path, markers: Mapping[str, str | Sequence[str]]
) -> tuple[list[dict[str, Any]], float, str]:
    """The landmark frames of a C3D file (frames, point rate in Hz, units "m" or "mm")."""
    ezc3d = require("ezc3d", "c3d")

    try:
        c = ezc3d.c3d(str(path))
    except Exception as exc:  # ezc3d raises RuntimeError, IOError, … for a damaged file
        raise FormatError(f"not a readable C3D file ({exc})") from None
    point = c["parameters"].get("POINT", {})

    def param(name: str) -> list[Any]:
        value = list(point.get(name, {}).get("value", []))
        if not value:
            raise FormatError(f"the C3D file has no POINT:{name} parameter")
        return value

    labels = [str(s).strip() for s in param("LABELS")]
    rate = float(param("RATE")[0])
    unit = str(param("UNITS")[0]).strip().lower()
    # ezc3d reads a file cut short without a word (and adjusts its own header): the
    # frames it read against the count the file's header declares (words 4 and 5, the
    # first and last frame; Intel byte order, as the writers in use write it)
    read_n = int(np.asarray(c["data"]["points"]).shape[-1])
    with open(path, "rb") as f:
        head = f.read(10)
    first, last = int.from_bytes(head[6:8], "little"), int.from_bytes(head[8:10], "little")
    want_n = last - first + 1 if last < 0xFFFF else 0  # more frames: POINT:FRAMES, not checked
    if read_n < want_n:
        raise FormatError(
            f"the C3D file is cut short: it declares {want_n} frames and holds {read_n}"
        )
    if unit not in ("mm", "m"):
        raise FormatError(f"the C3D point units are {unit!r}; accepted: mm, m")
    missing = [name for name in lm.LANDMARKS if name not in markers]
    if missing:
        raise FormatError(f"the marker map names no marker for {', '.join(missing)}")
    points = np.asarray(c["data"]["points"], dtype=float)[:3]  # (3, markers, frames)
    centres = []
    for name in lm.LANDMARKS:
        wanted = markers[name]
        group = [wanted] if isinstance(wanted, str) else list(wanted)
        idx = []
        for label in group:
            if label not in labels:
                raise FormatError(f"{name}: no marker {label!r} in the file")
            idx.append(labels.index(label))
        centres.append(points[:, idx, :].mean(axis=1))  # (3, frames)
    xyz = np.stack(centres, axis=0).transpose(2, 0, 1)  # (frames, 12, 3)
    # a marker without data in a frame (ezc3d reads it as NaN) is a gap there
    lost = ~np.isfinite(xyz).all(axis=2)
    frames = [
        {
            "landmarks": {
                n: None if lost[f, i] else xyz[f, i].tolist() for i, n in enumerate(lm.LANDMARKS)
            }
        }
        for f in range(xyz.shape[0])
    ]
    return frames, rate, unit


def read(
    path: str | Path,
    *,
    rate_hz: float | None = None,
    markers: Mapping[str, Any] | None = None,
    subject: Mapping[str, Any] | None = None,
    up: str = "+z",
) -> dict[str, Any]:
    """A motion request from a JSON, CSV or C3D file (by extension)."""
    p = Path(path)
    suffix = p.suffix.lower()
    subj = dict(subject or {"sex": "male", "percentile": 50.0})
    if suffix == ".json":
        req: dict[str, Any] = textfile.read_json(p)
        if rate_hz is not None:
            req["rate_hz"] = rate_hz
        return req
    if rate_hz is None and suffix != ".c3d":
        raise FormatError("a CSV motion needs its frame rate (rate_hz)")
    if suffix == ".csv":
        frames, form = csv_frames(p.read_text(encoding=textfile.ENCODING))
        frame = {"up": up, "units": "m"} if form == "landmarks" else None
        return request(frames, float(rate_hz or 0.0), subj, frame)
    if suffix == ".c3d":
        if markers is None:
            raise FormatError("a C3D motion needs a marker map (--markers MAP.json)")
        frames, rate, unit = c3d_frames(p, markers)
        return request(frames, rate_hz or rate, subj, {"up": up, "units": unit})
    raise FormatError(f"{path}: not .json, .csv or .c3d")


def csv_request(
    text: str,
    rate_hz: float,
    subject: Mapping[str, Any],
    landmark_frame: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """A motion request from a CSV text (one row per frame, as :func:`csv_frames` reads
    it); landmark columns are in ``landmark_frame`` (default Z up, metres)."""
    frames, form = csv_frames(text)
    frame = dict(landmark_frame or {"up": "+z", "units": "m"}) if form == "landmarks" else None
    return request(frames, rate_hz, subject, frame)
